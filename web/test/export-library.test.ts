// Unit tests of the export library on synthetic data (no wasm needed): the factorisation, the file
// layouts, loop closing, the recipe reader and the worker-facing pieces.
import { describe, expect, it, vi } from 'vitest';
import { bakeFrames } from '../src/export/bake-frames.js';
import { capsuleMesh } from '../src/export/capsule-mesh.js';
import { estimateExportSize } from '../src/export/estimate-export-size.js';
import { encodeBake, exportAnimation } from '../src/export/export-animation.js';
import { factorOffsets } from '../src/export/factor-offsets.js';
import { readRecipe, recipeLink, RecipeError } from '../src/export/read-recipe.js';
import { loopsByDefault, recipeTiming } from '../src/export/recipe-timing.js';
import { symmetricEigen } from '../src/export/symmetric-eigen.js';
import { ExportCancelledError, ExportInputError } from '../src/export/types.js';
import { writeObj } from '../src/export/write-obj.js';
import { writePc2 } from '../src/export/write-pc2.js';
import { blendedPositions, loadGlb, maxDistance, syntheticSource, validateGlb } from './export-helpers.js';

// The encoders' tests take a second or two each; several times that on a busy machine.
vi.setConfig({ testTimeout: 60_000 });

/** A seeded generator (mulberry32) so the random matrices are the same on every run. */
function random(seed: number): () => number {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

describe('symmetricEigen', () => {
  it('finds A v = λ v with orthonormal vectors, largest first', () => {
    const rnd = random(7);
    const n = 12;
    const a = new Float64Array(n * n);
    for (let i = 0; i < n; i++) for (let j = 0; j <= i; j++) a[i * n + j] = a[j * n + i] = rnd() - 0.5;
    const { values, vectors } = symmetricEigen(a, n);
    expect([...values]).toEqual([...values].sort((x, y) => y - x));
    for (let k = 0; k < n; k++) {
      for (let i = 0; i < n; i++) {
        let av = 0;
        for (let j = 0; j < n; j++) av += a[i * n + j] * vectors[j * n + k];
        // Double precision on a 12 × 12 matrix of O(1) entries: residuals near 1e-15.
        expect(Math.abs(av - values[k] * vectors[i * n + k])).toBeLessThan(1e-12);
      }
      for (let l = 0; l < n; l++) {
        let dot = 0;
        for (let i = 0; i < n; i++) dot += vectors[i * n + k] * vectors[i * n + l];
        expect(dot).toBeCloseTo(k === l ? 1 : 0, 12);
      }
    }
  });
});

describe('factorOffsets', () => {
  it('keeps exactly the rank of a low-rank bake, with (almost) zero error', () => {
    const rnd = random(3);
    const n = 200;
    const F = 40;
    const rank = 3;
    const offsets = new Float32Array(n * F);
    const u = Array.from({ length: rank }, () => Array.from({ length: n }, () => rnd() - 0.5));
    const w = Array.from({ length: rank }, () => Array.from({ length: F }, () => rnd() - 0.5));
    for (let j = 0; j < F; j++) for (let v = 0; v < n; v++) for (let r = 0; r < rank; r++) offsets[j * n + v] += 0.05 * u[r][v] * w[r][j];
    const f = factorOffsets(offsets, n, F, { relativeError: 1e-4 });
    expect(f.components).toBe(rank);
    // float32 input: the residual is rounding noise, far below the 1e-4 relative bound.
    expect(f.rms).toBeLessThan(1e-4 * f.largestOffset);
  });

  it('chooses the smallest K meeting the bound: K − 1 components would miss it', () => {
    const rnd = random(11);
    const n = 150;
    const F = 30;
    const offsets = Float32Array.from({ length: n * F }, () => 0.02 * (rnd() - 0.5));
    const bound = 0.2;
    const f = factorOffsets(offsets, n, F, { relativeError: bound });
    const rmsWith = (k: number) => Math.sqrt(Array.from(f.singularValues.slice(k), (s) => s * s).reduce((a, b) => a + b, 0) / (n * F));
    expect(rmsWith(f.components)).toBeLessThanOrEqual(f.bound);
    expect(rmsWith(f.components - 1)).toBeGreaterThan(f.bound);
    expect(f.rms).toBeCloseTo(rmsWith(f.components), 12);
  });
});

describe('bakeFrames', () => {
  it('copies each frame out of the source and rejects zero frames', () => {
    const source = syntheticSource(6, 5);
    const bake = bakeFrames(source, { startFrame: 3, frameCount: 4, fps: 24, loop: false });
    source.seek(5);
    expect(Array.from(bake.positions.subarray(2 * 90, 3 * 90))).toEqual(Array.from(source.positions()));
    expect(() => bakeFrames(source, { frameCount: 0 })).toThrow(ExportInputError);
    expect(() => bakeFrames(source, { frameCount: 0 })).toThrow(/frames must be a whole number from 1 to 1048576/);
    expect(() => bakeFrames(source, { fps: 0 })).toThrow(/fps/);
  });

  it('stops with ExportCancelledError when its signal is aborted', () => {
    const controller = new AbortController();
    controller.abort();
    expect(() => bakeFrames(syntheticSource(), { frameCount: 10, signal: controller.signal })).toThrow(ExportCancelledError);
  });
});

describe('writePc2 and writeObj', () => {
  it('writes the PC2 header, every frame, and a closing frame when looping', () => {
    const bake = bakeFrames(syntheticSource(5, 4), { frameCount: 6, loop: true });
    const bytes = writePc2(bake);
    const view = new DataView(bytes.buffer);
    expect(new TextDecoder().decode(bytes.subarray(0, 12))).toBe('POINTCACHE2\0');
    expect(view.getInt32(12, true)).toBe(1); // version
    expect(view.getInt32(16, true)).toBe(20); // points
    expect(view.getFloat32(24, true)).toBe(1); // one sample per frame
    expect(view.getInt32(28, true)).toBe(7); // 6 frames + the closing copy of frame 0
    expect(bytes.length).toBe(32 + 7 * 20 * 12);
    const at = (sample: number, v: number) => view.getFloat32(32 + (sample * 20 + v) * 12 + 8, true);
    expect(at(3, 7)).toBe(bake.positions[3 * 60 + 7 * 3 + 2]);
    expect(at(6, 7)).toBe(at(0, 7));
  });

  it('writes an OBJ with one v/vt/vn per vertex in the core order', () => {
    const bake = bakeFrames(syntheticSource(5, 4), { frameCount: 1 });
    const text = new TextDecoder().decode(writeObj(bake));
    const lines = text.split('\n');
    expect(lines.filter((l) => l.startsWith('v ')).length).toBe(20);
    expect(lines.filter((l) => l.startsWith('vt ')).length).toBe(20);
    expect(lines.filter((l) => l.startsWith('f ')).length).toBe(bake.indices.length / 3);
    const v7 = lines
      .filter((l) => l.startsWith('v '))[7]
      .split(' ')
      .slice(1)
      .map(Number);
    // 9 significant digits read back to the same float32.
    expect(v7.map(Math.fround)).toEqual(Array.from(bake.restPositions.subarray(21, 24)));
  });
});

describe('glb on synthetic frames', () => {
  it('closes the loop: the clip ends on frame 0 and extras say loop', async () => {
    const F = 12;
    const result = await exportAnimation(syntheticSource(), { format: 'glb', frameCount: F, fps: 24, loop: true });
    const loaded = await loadGlb(result.files[0].bytes);
    expect(loaded.animations[0].duration).toBeCloseTo(F / 24, 6);
    expect(loaded.animations[0].userData.loop).toBe(true);
    expect((loaded.userData.billow as { loop: boolean; frameCount: number }).loop).toBe(true);
    expect(glbJson(result.files[0].bytes).animations[0].extras).toEqual({ loop: true, fps: 24 });
    const bake = bakeFrames(syntheticSource(), { frameCount: 1 });
    // Just before the end the clip shows frame 0 again (loop closed), within the 16-bit rounding.
    expect(maxDistance(blendedPositions(loaded, F / 24 - 1e-7), bake.positions)).toBeLessThan(1e-4);
  });

  it('compact stays within its bound on a smooth field, with few targets', async () => {
    const source = syntheticSource();
    const bake = bakeFrames(source, { frameCount: 48 });
    const result = await encodeBake(bake, { format: 'compact', relativeError: 0.005 });
    // The synthetic field is a travelling cosine: rank 2 exactly; plus the bias target.
    expect(result.components).toBe(2);
    expect(result.morphTargets).toBe(3);
    expect(result.error.rms).toBeLessThanOrEqual(result.error.bound!);
    const report = await validateGlb(result.files[0].bytes);
    expect(report.issues.numErrors).toBe(0);
    expect(report.issues.numWarnings).toBe(0);
  });

  it('keeps every compact weight in [0, 1] (Blender clamps shape keys to their 0..1 sliders)', async () => {
    const result = await exportAnimation(syntheticSource(), { format: 'compact', frameCount: 48, relativeError: 1e-4 });
    const loaded = await loadGlb(result.files[0].bytes);
    const values = loaded.animations[0].tracks[0].values;
    expect(Math.min(...values)).toBeGreaterThanOrEqual(0);
    expect(Math.max(...values)).toBeLessThanOrEqual(1);
    // And the clip still reproduces the frames: the bias target carries the weights' offsets.
    const bake = bakeFrames(syntheticSource(), { frameCount: 48 });
    expect(maxDistance(blendedPositions(loaded, 30 / 30), bake.positions.subarray(30 * 1800, 31 * 1800))).toBeLessThanOrEqual(
      result.error.max + 1e-6,
    );
    expect(glbJson(result.files[0].bytes).meshes[0].extras?.targetNames?.[0]).toBe('bias');
    // A tight bound: quantisation must not push the measured error over it.
    expect(result.error.rms).toBeLessThanOrEqual(result.error.bound!);
  });

  it('includes a valid avatar mesh when asked', async () => {
    const result = await exportAnimation(syntheticSource(), { format: 'glb', frameCount: 4, avatar: true });
    const report = await validateGlb(result.files[0].bytes);
    expect(report.issues.numErrors + report.issues.numWarnings).toBe(0);
    const loaded = await loadGlb(result.files[0].bytes);
    expect(loaded.scene.getObjectByName('Avatar')).toBeDefined();
  });
});

/** The parts of a glb's JSON these tests read. */
interface GlbJson {
  animations: { extras?: Record<string, unknown> }[];
  meshes: { extras?: { targetNames?: string[] } }[];
}

function glbJson(bytes: Uint8Array): GlbJson {
  // The glb's JSON chunk starts at byte 20 (12-byte header, 8-byte chunk header).
  const length = new DataView(bytes.buffer, bytes.byteOffset).getUint32(12, true);
  return JSON.parse(new TextDecoder().decode(bytes.subarray(20, 20 + length))) as GlbJson;
}

describe('morph-target limits', () => {
  it('refuses an exact glb over 240 morph targets, naming the count, the limit and the advice', async () => {
    // 241 frames: one more target than MORPH_TARGET_LIMIT (three.js on mobile GPUs stops at 241).
    const message =
      /241 frames would be 241 morph targets, over the limit of 240 .*use --format compact or --format vat, or export at most 240 frames/;
    await expect(exportAnimation(syntheticSource(6, 5), { format: 'glb', frameCount: 241 })).rejects.toThrow(ExportInputError);
    await expect(exportAnimation(syntheticSource(6, 5), { format: 'glb', frameCount: 241 })).rejects.toThrow(message);
    const bake = bakeFrames(syntheticSource(6, 5), { frameCount: 241 });
    await expect(encodeBake(bake, { format: 'glb' })).rejects.toThrow(message);
    // 240 frames is at the limit and exports.
    const ok = await exportAnimation(syntheticSource(6, 5), { format: 'glb', frameCount: 240 });
    expect(ok.morphTargets).toBe(240);
  });

  it('refuses a compact glb whose bound needs more than 239 basis shapes (+1 bias target)', async () => {
    // Noise does not compress: 260 frames of independent random offsets on 400 vertices have 260
    // singular values of similar size, so a 0.01% bound needs nearly all 260 components.
    const rnd = random(5);
    const bake = bakeFrames(syntheticSource(20, 20), { frameCount: 260 });
    const n = bake.vertexCount;
    for (let j = 0; j < 260; j++) {
      for (let v = 0; v < n; v++) {
        const s = 0.05 * (rnd() - 0.5);
        bake.offsets[j * n + v] = s;
        for (let c = 0; c < 3; c++) bake.positions[(j * n + v) * 3 + c] = bake.restPositions[v * 3 + c] + s * bake.restNormals[v * 3 + c];
      }
    }
    const refusal = encodeBake(bake, { format: 'compact', relativeError: 1e-4 });
    await expect(refusal).rejects.toThrow(ExportInputError);
    await expect(refusal).rejects.toThrow(
      /more than 239 basis shapes .*240 morph targets with the bias target, the limit .*Raise the error bound, export fewer frames, or use --format vat/,
    );
  }, 120_000); // a 260 × 260 eigenproblem: seconds on a busy machine
});

describe('capsuleMesh', () => {
  it('builds closed, outward-facing capsules', () => {
    const mesh = capsuleMesh(Float32Array.from([0, 0, 0, 0, 1, 0, 0.2, 2, 0, 0, 2, 0, 0, 0.5]));
    // Signed volume by the divergence theorem: positive iff the surface is closed and faces out.
    let volume = 0;
    const p = mesh.positions;
    for (let t = 0; t < mesh.indices.length; t += 3) {
      const [a, b, c] = [mesh.indices[t] * 3, mesh.indices[t + 1] * 3, mesh.indices[t + 2] * 3];
      volume +=
        (p[a] * (p[b + 1] * p[c + 2] - p[b + 2] * p[c + 1]) -
          p[a + 1] * (p[b] * p[c + 2] - p[b + 2] * p[c]) +
          p[a + 2] * (p[b] * p[c + 1] - p[b + 1] * p[c])) /
        6;
    }
    const exact = Math.PI * 0.2 ** 2 * 1 + (4 / 3) * Math.PI * 0.2 ** 3 + (4 / 3) * Math.PI * 0.5 ** 3;
    // 24 segments × 8 rings under-estimate round shapes by a few percent.
    expect(volume / exact).toBeGreaterThan(0.95);
    expect(volume / exact).toBeLessThan(1);
  });
});

describe('readRecipe', () => {
  const defaults = { seed: 1, resolution: 6000, emitters: [{ speed: 0.01 }] };

  it('reads a link without a hash as the default scene', () => {
    expect(readRecipe('http://localhost:5173/', { defaults })).toEqual(defaults);
    expect(readRecipe('http://localhost:5173/#', { defaults })).toEqual(defaults);
  });

  it('reads #p= links and JSON text, filling missing fields from the defaults', () => {
    const link = recipeLink('http://localhost:5173/', { seed: 42, note: 'é' });
    expect(readRecipe(link, { defaults })).toEqual({ ...defaults, seed: 42, note: 'é' });
    expect(readRecipe('{"resolution": 2000}', { defaults })).toEqual({ ...defaults, resolution: 2000 });
  });

  it('reads share links (#v=1) as the app writes them', () => {
    const shared = { ...defaults, seed: 42 };
    expect(readRecipe('http://localhost:5173/#v=1&seed=42', { defaults })).toEqual(shared);
    expect(() => readRecipe('http://localhost:5173/#v=1&seed=x', { defaults })).toThrow(/link is broken: seed/);
  });

  it('names what is wrong with a broken link', () => {
    expect(() => readRecipe('http://localhost:5173/#p=eyJzZWVk', { defaults })).toThrow(RecipeError);
    expect(() => readRecipe('http://localhost:5173/#p=eyJzZWVk', { defaults })).toThrow(/cut short/);
    expect(() => readRecipe('http://localhost:5173/#p=%%%', { defaults })).toThrow(/base64url/);
    expect(() => readRecipe('http://localhost:5173/#view=3', { defaults })).toThrow(/not a Billow recipe/);
    expect(() => readRecipe('[1, 2]', { defaults })).toThrow(RecipeError);
  });
});

describe('estimateExportSize', () => {
  it('predicts the exact glb and PC2 sizes closely', async () => {
    const source = syntheticSource(40, 30);
    const bake = bakeFrames(source, { frameCount: 30 });
    for (const format of ['glb', 'pc2'] as const) {
      const result = await encodeBake(bake, { format });
      const estimate = estimateExportSize({ format, vertexCount: 1200, triangleCount: source.triangleCount, frameCount: 30 });
      // Within 5%: the estimate leaves out only JSON details and the OBJ's number formatting.
      expect(Math.abs(estimate.bytes - result.byteLength) / result.byteLength).toBeLessThan(0.05);
    }
  });
});

describe('recipeTiming and loopsByDefault', () => {
  it('takes the loop from the scene: loopFrames, closed only over whole loops', () => {
    const looping = recipeTiming({ frameRate: 24, loopFrames: 120 });
    expect(looping).toEqual({ fps: 24, loopFrames: 120 });
    expect(loopsByDefault(looping, 120)).toBe(true);
    expect(loopsByDefault(looping, 240)).toBe(true);
    // 100 frames of a 120-frame loop: frame 100 is not frame 0, so closing would add a jump.
    expect(loopsByDefault(looping, 100)).toBe(false);
    const still = recipeTiming({ frameRate: 30, loopFrames: 0 });
    expect(loopsByDefault(still, 240)).toBe(false);
    // Odd recipes give the defaults rather than a loop.
    expect(recipeTiming({ frameRate: -1, loopFrames: 2.5 })).toEqual({ fps: 30, loopFrames: 0 });
    expect(recipeTiming(undefined)).toEqual({ fps: 30, loopFrames: 0 });
  });
});
