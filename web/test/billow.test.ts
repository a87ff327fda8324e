// The wasm core through the TypeScript wrapper, in Node: the same frames as the native build, the
// buffer layout the app relies on, and errors a user can read.
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { beforeAll, describe, expect, it } from 'vitest';
import { Billow, BillowError, defaultParams, paramLimits, presets, validateParams } from '../src/core/billow';
import type { Params } from '../src/core/billow';
import { PEAK_STRIDE } from '../src/core/core-readout';
import { loadTestCore } from './load-core';

const GOLDEN_PATH = fileURLToPath(new URL('../../core-rs/tests/golden/default_120.hash', import.meta.url));

beforeAll(() => loadTestCore());

/** FNV-1a 64 over the little-endian bytes of the f32 positions: the core's frameHash definition. */
function fnv1a64(hash: bigint, bytes: Uint8Array): bigint {
  let h = hash;
  for (const byte of bytes) {
    h ^= BigInt(byte);
    h = (h * 0x100000001b3n) & 0xffffffffffffffffn;
  }
  return h;
}

function withEmitter(p: Params, patch: Partial<Params['emitters'][number]>): Params {
  const next = structuredClone(p);
  next.emitters[0] = { ...next.emitters[0], ...patch };
  return next;
}

describe('golden frames', () => {
  it('hashes 120 default frames to the native golden value (bit-identical wasm and native)', () => {
    const golden = readFileSync(GOLDEN_PATH, 'utf8').trim();
    expect(golden).toMatch(/^[0-9a-f]{16}$/);
    const billow = new Billow(defaultParams());
    expect(billow.frameHash(120)).toBe(golden);
    billow.dispose();
  });

  it('reads the same frames through the positions() view as frameHash sees', () => {
    // Recomputing the hash from the views proves they point at the current frame's positions.
    const billow = new Billow(defaultParams());
    let hash = 0xcbf29ce484222325n;
    for (let f = 0; f < 120; f++) {
      if (f > 0) billow.step();
      const view = billow.positions();
      hash = fnv1a64(hash, new Uint8Array(view.buffer, view.byteOffset, view.byteLength));
    }
    expect(billow.frame).toBe(119);
    expect(hash.toString(16).padStart(16, '0')).toBe(billow.frameHash(120));
    expect(billow.frame).toBe(119); // frameHash restores the current frame
    billow.dispose();
  });

  it('gives the same frame by seeking as by playing (scrubbing shows what playback shows)', () => {
    const played = new Billow(defaultParams());
    for (let i = 0; i < 45; i++) played.step();
    const sought = new Billow(defaultParams());
    sought.seek(45);
    expect(sought.frame).toBe(45);
    expect(Array.from(sought.positions())).toEqual(Array.from(played.positions()));
    played.dispose();
    sought.dispose();
  });
});

describe('buffers', () => {
  it('has the sizes the wrapper contract promises', () => {
    const billow = new Billow(defaultParams());
    const n = billow.vertexCount;
    const t = billow.triangleCount;
    // The default asks for ~6000 vertices; anything near the minimum resolution (100) is a wrong mesh.
    expect(n).toBeGreaterThan(1000);
    expect(t).toBeGreaterThan(1000);
    expect(billow.positions().length).toBe(3 * n);
    expect(billow.normals().length).toBe(3 * n);
    expect(billow.offsets().length).toBe(n);
    expect(billow.restPositions().length).toBe(3 * n);
    expect(billow.restNormals().length).toBe(3 * n);
    expect(billow.uvs().length).toBe(2 * n);
    expect(billow.deformability().length).toBe(n);
    const indices = billow.indices();
    expect(indices.length).toBe(3 * t);
    expect(Math.max(...indices)).toBeLessThan(n);
    const peaks = billow.peaks();
    expect(peaks.length % PEAK_STRIDE).toBe(0);
    expect(peaks.length).toBeGreaterThan(0);
    // The default scene's crests are round: each ridge vector is a unit vector.
    for (let i = 0; i < peaks.length; i += PEAK_STRIDE) expect(Math.hypot(peaks[i + 5], peaks[i + 6])).toBeCloseTo(1, 5);
    expect(billow.cellEdges().length % 4).toBe(0);
    expect(billow.valleys().length % 4).toBe(0);
    const capsules = billow.bodyCapsules();
    expect(capsules.length % 7).toBe(0);
    expect(capsules.length).toBeGreaterThan(0);
    const [minU, minV, maxU, maxV] = billow.patternBounds();
    expect(maxU).toBeGreaterThan(minU);
    expect(maxV).toBeGreaterThan(minV);
    const loops = billow.boundary();
    expect(loops.length).toBeGreaterThan(0);
    for (const loop of loops) expect(loop.length % 2).toBe(0);
    billow.dispose();
  });

  it('pins the cape: some vertices cannot move and deformability stays in [0, 1]', () => {
    const billow = new Billow(defaultParams());
    const k = billow.deformability();
    expect(Math.min(...k)).toBe(0);
    expect(Math.max(...k)).toBeLessThanOrEqual(1);
    for (let i = 0; i < 30; i++) billow.step();
    const offsets = billow.offsets();
    const pinned = Array.from(offsets).filter((_, i) => k[i] === 0);
    expect(pinned.length).toBeGreaterThan(0);
    expect(pinned.map(Math.abs).filter((o) => o !== 0)).toEqual([]); // -0 is fine
    expect(offsets.some((o) => o !== 0)).toBe(true); // and the rest of the cape does move
    billow.dispose();
  });

  it('keeps every value finite while playing', () => {
    const billow = new Billow(defaultParams());
    for (let i = 0; i < 60; i++) billow.step();
    expect(billow.positions().every(Number.isFinite)).toBe(true);
    expect(billow.normals().every(Number.isFinite)).toBe(true);
    billow.dispose();
  });

  it('reuses the same view objects frame after frame (no allocation on the per-frame path)', () => {
    const billow = new Billow(defaultParams());
    const positions = billow.positions();
    const normals = billow.normals();
    billow.step();
    expect(billow.positions()).toBe(positions);
    expect(billow.normals()).toBe(normals);
    billow.dispose();
  });

  it('hands out views that follow a template rebuild (never a stale buffer)', () => {
    const billow = new Billow(defaultParams());
    const before = billow.vertexCount;
    billow.setParams({ ...billow.params, resolution: 2000 });
    expect(billow.vertexCount).not.toBe(before);
    expect(billow.positions().length).toBe(3 * billow.vertexCount);
    expect(billow.normals().length).toBe(3 * billow.vertexCount);
    // A larger template grows wasm memory, which detaches every older view.
    billow.setParams({ ...billow.params, resolution: 40000 });
    const view = billow.positions();
    expect(view.length).toBe(3 * billow.vertexCount);
    expect(view.byteLength).toBeGreaterThan(0);
    expect(view.every(Number.isFinite)).toBe(true);
    billow.dispose();
  });
});

describe('parameters', () => {
  it('round-trips the defaults and reports them valid', () => {
    const p = defaultParams();
    expect(validateParams(p)).toBeUndefined();
    const billow = new Billow(p);
    expect(billow.params).toEqual(p);
    billow.dispose();
  });

  it('offers named presets that are all valid and all different', () => {
    const list = presets();
    expect(list.length).toBeGreaterThanOrEqual(4); // at least four distinct winds to start from
    const hashes = new Set<string>();
    for (const preset of list) {
      expect(preset.name.length).toBeGreaterThan(0);
      expect(validateParams(preset.params), preset.name).toBeUndefined();
      const billow = new Billow(preset.params);
      hashes.add(billow.frameHash(10));
      billow.dispose();
    }
    expect(hashes.size).toBe(list.length);
  });

  it('describes a limit for every numeric top-level field', () => {
    const limits = paramLimits().fields;
    const p = defaultParams();
    const numeric = (fields: object): string[] =>
      Object.entries(fields).flatMap(([key, value]) => (typeof value === 'number' ? [key] : []));
    expect(numeric(p).filter((key) => !(key in limits))).toEqual([]);
    expect(numeric(p.emitters[0]).filter((key) => !(`emitters[].${key}` in limits))).toEqual([]);
    expect(numeric(p).length).toBeGreaterThan(10); // the check saw the scene's numbers
  });

  it('rejects bad parameters with a BillowError naming the field', () => {
    const bad = withEmitter(defaultParams(), { spacing: -1 });
    expect(validateParams(bad)).toEqual({ field: 'emitters[0].spacing', message: 'emitters[0].spacing: -1 is outside [0.02, 5]' });
    expect(() => new Billow(bad)).toThrow(BillowError);
    expect(() => new Billow(bad)).toThrow(/emitters\[0\]\.spacing/);
    expect(() => new Billow({ ...defaultParams(), emitters: [] })).toThrow(/emitters/);
    expect(() => new Billow({ ...defaultParams(), pinRadius: -2 })).toThrow(/pinRadius/);
  });

  /** What `call` threw, as the wrapper hands it on. */
  function thrown(call: () => unknown): BillowError {
    try {
      call();
    } catch (error) {
      if (error instanceof BillowError) return error;
      throw new Error(`threw something other than a BillowError: ${String(error)}`, { cause: error });
    }
    throw new Error('did not throw');
  }

  it('carries the field to blame as data on every error', () => {
    const p = defaultParams();
    expect(thrown(() => new Billow({ ...p, pinRadius: -2 })).field).toBe('pinRadius');
    expect(thrown(() => new Billow(withEmitter(p, { weight: [-1, 0.2] }))).field).toBe('emitters[0].weight[0]');
    expect(thrown(() => new Billow({ ...p, emitters: [] })).field).toBe('emitters');
    // JSON the core cannot read as parameters: the path serde stopped at.
    expect(thrown(() => new Billow({ ...p, seed: 0.5 })).field).toBe('seed');
    expect(thrown(() => new Billow({ ...p, profile: 'wavy' } as unknown as Params)).field).toBe('profile');
    const billow = new Billow(p);
    expect(thrown(() => billow.setParams({ ...p, frameRate: 0 })).field).toBe('frameRate');
    expect(thrown(() => billow.seek(-1))).toMatchObject({
      field: 'frame',
      message: 'seek: -1 is not a frame number (a whole number from 0)',
    });
    expect(thrown(() => billow.frameHash(1.5)).field).toBe('frame');
    billow.dispose();
    // The wrapper's own errors blame no field.
    expect(thrown(() => billow.step()).field).toBeNull();
  });

  it('describes the whole-number fields, the choices and the emitter limit', () => {
    const limits = paramLimits();
    const whole = Object.values(limits.fields)
      .filter((l) => l.integer)
      .map((l) => l.path);
    expect(whole.sort()).toEqual(['loopFrames', 'prerollFrames', 'resolution', 'seed']);
    expect(limits.choices.profile.options).toEqual(['smooth', 'paper']);
    expect(limits.choices.collision.options).toEqual([true, false]);
    expect(limits.maxEmitters).toBe(8); // billow_core::params::MAX_EMITTERS
    const p = defaultParams();
    const most = Array.from({ length: limits.maxEmitters }, (_, i) => ({ ...p.emitters[0], origin: [0.1 * i, 1.2] as [number, number] }));
    expect(validateParams({ ...p, emitters: most })).toBeUndefined();
    expect(validateParams({ ...p, emitters: [...most, p.emitters[0]] })?.field).toBe('emitters');
  });

  it('keeps the previous state when setParams fails', () => {
    const billow = new Billow(defaultParams());
    for (let i = 0; i < 20; i++) billow.step();
    const params = billow.params;
    const positions = Array.from(billow.positions());
    expect(() => billow.setParams(withEmitter(params, { spacing: -1 }))).toThrow(BillowError);
    expect(() => billow.setParams({ ...params, resolution: 50 })).toThrow(/resolution/);
    expect(billow.params).toEqual(params);
    expect(billow.frame).toBe(20);
    expect(Array.from(billow.positions())).toEqual(positions);
    billow.step(); // and it still plays
    expect(billow.frame).toBe(21);
    billow.dispose();
  });

  it('applies a change to the running animation and keeps the frame number', () => {
    const billow = new Billow(defaultParams());
    for (let i = 0; i < 30; i++) billow.step();
    const before = Array.from(billow.positions());
    billow.setParams(withEmitter(billow.params, { height: [0.08, 0.1] }));
    expect(billow.frame).toBe(30);
    expect(Array.from(billow.positions())).not.toEqual(before);
    billow.dispose();
  });

  it('rejects seeking to a frame that is not a whole number >= 0', () => {
    const billow = new Billow(defaultParams());
    expect(() => billow.seek(-1)).toThrow(BillowError);
    expect(() => billow.seek(1.5)).toThrow(BillowError);
    expect(billow.frame).toBe(0);
    billow.dispose();
  });

  it('refuses calls after dispose with a readable error', () => {
    const billow = new Billow(defaultParams());
    billow.dispose();
    billow.dispose();
    expect(() => billow.step()).toThrow(/disposed/);
  });
});
