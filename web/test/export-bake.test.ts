// The bake command end to end on the default scene, against the real core: every format validates
// (Khronos glTF-Validator: 0 errors, 0 warnings), reads back in three.js to the core's frames, and bad
// input fails clearly without leaving a file behind.
import { mkdtemp, readdir, readFile, rm, writeFile } from 'node:fs/promises';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it, vi } from 'vitest';
import { Billow, defaultParams, loadCore, presets } from '../src/core/billow.js';
import { exportAnimation } from '../src/export/export-animation.js';
import { recipeLink } from '../src/export/read-recipe.js';
import type { ExportResult } from '../src/export/types.js';
import { linkTo } from '../src/links/link-v1.js';
import { type Bake, bake, blendedPositions, loadGlb, maxDistance, validateGlb } from './export-helpers.js';

// Each bake is a fresh process that loads the core: seconds each on a busy machine.
vi.setConfig({ testTimeout: 120_000, hookTimeout: 600_000 });

// Modest so the suite stays quick; long enough to cover several wave periods of the default scene.
const FRAMES = 48;
const FPS = 30;

let dir: string;
let core: Billow;
/** The core's positions for frames 0..FRAMES-1, copied. */
let frames: Float32Array[];

beforeAll(async () => {
  dir = await mkdtemp(join(tmpdir(), 'billow-export-'));
  await loadCore();
  core = new Billow(defaultParams());
  frames = [];
  for (let j = 0; j < FRAMES; j++) {
    if (j === 0) core.seek(0);
    else core.step();
    frames.push(core.positions().slice());
  }
});

afterAll(async () => {
  core?.dispose();
  await rm(dir, { recursive: true, force: true });
});

/** The core's frame at a fractional index, linearly blended: what a LINEAR track should show. */
function coreAt(frame: number): Float32Array {
  const j = Math.floor(frame);
  const t = frame - j;
  if (t === 0) return frames[j];
  const a = frames[j];
  const b = frames[j + 1];
  return Float32Array.from(a, (x, i) => x + t * (b[i] - x));
}

/** Sampled times in frames: the ends, a middle frame and two times between frames. */
const SAMPLES = [0, 1, 17, 23.5, 40.25, FRAMES - 1];

describe.each(['glb', 'compact'] as const)('bake --format %s on the default scene', (format) => {
  let out: Bake;
  let bytes: Uint8Array;

  beforeAll(async () => {
    out = await bake(
      'http://localhost:5173/',
      '--format',
      format,
      '--frames',
      String(FRAMES),
      '--fps',
      String(FPS),
      '-o',
      join(dir, `${format}.glb`),
    );
    bytes = new Uint8Array(await readFile(join(dir, `${format}.glb`)));
  });

  it('prints what it wrote', () => {
    expect(out.code).toBe(0);
    expect(out.stdout).toContain(`${core.vertexCount} vertices, ${FRAMES} frames at ${FPS} fps`);
    expect(out.stdout).toContain(`${bytes.length} bytes`);
    expect(out.stdout).toMatch(/error RMS [\d.]+ mm, max [\d.]+ mm/);
  });

  it('passes the Khronos glTF-Validator with 0 errors and 0 warnings', async () => {
    const report = await validateGlb(bytes);
    expect(report.issues.messages.filter((m) => m.severity <= 1)).toEqual([]);
    expect(report.issues.numErrors).toBe(0);
    expect(report.issues.numWarnings).toBe(0);
  });

  it("plays back in three.js as the core's frames, also between frames", async () => {
    const loaded = await loadGlb(bytes);
    expect(loaded.cape.geometry.getAttribute('position').count).toBe(core.vertexCount);
    expect(loaded.animations[0].duration).toBeCloseTo((FRAMES - 1) / FPS, 5);
    // Exact: 16-bit deltas round by at most 2.6e-5 m; 1e-4 m leaves room for three.js's
    // float32 blend over that (docs/export.md promises 0.03 mm). Compact: the max
    // error the bake reported (blending two keys cannot exceed the worse of the two) plus float32
    // rounding of the blend (1e-6 m at these magnitudes).
    const reported = Number(/max ([\d.]+) mm/.exec(out.stdout)![1]) / 1000;
    const tolerance = format === 'glb' ? 1e-4 : reported * 1.01 + 1e-6;
    for (const frame of SAMPLES) {
      const shown = blendedPositions(loaded, frame / FPS);
      expect(maxDistance(shown, coreAt(frame)), `at frame ${frame}`).toBeLessThanOrEqual(tolerance);
    }
  });
});

describe('bake of a filled cape (the wind swinging it away from the body)', () => {
  it("validates, and plays back in three.js as the core's frames, with their swing", async () => {
    const params = { ...defaultParams(), fill: 1 };
    const link = linkTo('http://localhost:5173/', params);
    const out = await bake(link, '--format', 'glb', '--frames', '24', '--fps', String(FPS), '-o', join(dir, 'filled.glb'));
    expect(out.code, out.stderr).toBe(0);
    const bytes = new Uint8Array(await readFile(join(dir, 'filled.glb')));
    const report = await validateGlb(bytes);
    expect(report.issues.numErrors).toBe(0);
    expect(report.issues.numWarnings).toBe(0);
    const filled = new Billow(params);
    const hanging = new Billow(defaultParams());
    try {
      const loaded = await loadGlb(bytes);
      // (Not the clip's last key: at its exact end a looping action wraps to the first.)
      for (const frame of [0, 11, 22]) {
        filled.seek(frame);
        hanging.seek(frame);
        const shown = blendedPositions(loaded, frame / FPS);
        expect(maxDistance(shown, filled.positions()), `frame ${frame}`).toBeLessThanOrEqual(1e-4);
        // The swing is in the file: the hem is tens of centimetres from where it hangs.
        expect(maxDistance(shown, hanging.positions()), `frame ${frame}`).toBeGreaterThan(0.2);
      }
    } finally {
      filled.dispose();
      hanging.dispose();
    }
  });
});

describe('bake --format compact', () => {
  it('meets the default bound: RMS at most 0.5% of the largest offset', async () => {
    const out = await bake('http://localhost:5173/', '--format', 'compact', '--frames', '24', '-o', join(dir, 'c24.glb'));
    expect(out.code).toBe(0);
    const [, rms, max, bound] = /error RMS ([\d.]+) mm, max ([\d.]+) mm \(bound ([\d.]+) mm\)/.exec(out.stdout)!.map(Number);
    // The printout rounds to 3 significant digits.
    expect(rms).toBeLessThanOrEqual(bound * 1.005);
    expect(max).toBeGreaterThanOrEqual(rms);
    core.seek(0);
    let largest = 0;
    for (let j = 0; j < 24; j++, core.step()) for (const x of core.offsets()) largest = Math.max(largest, Math.abs(x));
    expect(bound / 1000).toBeCloseTo(0.005 * largest, 5);
  });
});

describe('compact on the default 240-frame scene', () => {
  // The full default clip: what bench:export measures (BENCHMARKS.md §4).
  const LONG = 240;
  let exact: ExportResult;
  let compact: ExportResult;
  let long: Float32Array[];
  let largest = 0;

  beforeAll(async () => {
    const billow = new Billow(defaultParams());
    exact = await exportAnimation(billow, { format: 'glb', frameCount: LONG, fps: FPS, params: defaultParams() });
    compact = await exportAnimation(billow, { format: 'compact', frameCount: LONG, fps: FPS, params: defaultParams() });
    long = [];
    billow.seek(0);
    for (let j = 0; j < LONG; j++, billow.step()) {
      long.push(billow.positions().slice());
      for (const x of billow.offsets()) largest = Math.max(largest, Math.abs(x));
    }
    billow.dispose();
  }, 600_000);

  it('is at most a tenth of the quantised exact glb, at RMS within 0.5% of the largest offset', () => {
    expect(exact.quantized).toBe(true);
    // The size target: a tenth of the exact glb (one 16-bit target per frame).
    expect(compact.byteLength).toBeLessThanOrEqual(0.1 * exact.byteLength);
    expect(compact.error.bound!).toBeCloseTo(0.005 * largest, 9);
    expect(compact.error.rms).toBeLessThanOrEqual(compact.error.bound!);
    // Under the morph-target limit with the bias target.
    expect(compact.morphTargets!).toBeLessThanOrEqual(240);
    expect(compact.morphTargets).toBe(compact.components! + 1);
    // The normal targets meet the default normal bound (2° RMS, predicted from the residual, which
    // overestimates the angle), measured as a player shows them.
    expect(compact.normalError!.rms).toBeLessThanOrEqual(2);
  });

  it('passes the Khronos glTF-Validator and plays back in three.js within the reported error', async () => {
    const bytes = compact.files[0].bytes;
    const report = await validateGlb(bytes);
    expect(report.issues.messages.filter((m) => m.severity <= 1)).toEqual([]);
    expect(report.issues.numErrors).toBe(0);
    expect(report.issues.numWarnings).toBe(0);
    const loaded = await loadGlb(bytes);
    // Every 8th key: three.js's decoded targets × weights against the core's frames. The RMS over
    // them and the max may differ from the reported (all keys, float64 sums) by float32 rounding.
    let sum = 0;
    let count = 0;
    for (let j = 0; j < LONG; j += 8) {
      const shown = blendedPositions(loaded, j / FPS);
      expect(maxDistance(shown, long[j]), `key ${j}`).toBeLessThanOrEqual(compact.error.max + 1e-6);
      for (let i = 0; i < shown.length; i += 3) {
        sum += (shown[i] - long[j][i]) ** 2 + (shown[i + 1] - long[j][i + 1]) ** 2 + (shown[i + 2] - long[j][i + 2]) ** 2;
        count++;
      }
    }
    // A sample of 30 keys of 240: within 25% of the RMS over all keys (the error is spread over the clip).
    expect(Math.sqrt(sum / count)).toBeLessThanOrEqual(1.25 * compact.error.rms);
  });
});

describe('bake --format pc2 on the default scene', () => {
  it('writes the point cache and the OBJ rest mesh beside it', async () => {
    const out = await bake(
      recipeLink('http://localhost:5173/', defaultParams()),
      '--format',
      'pc2',
      '--frames',
      String(FRAMES),
      '-o',
      join(dir, 'cape.pc2'),
    );
    expect(out.code).toBe(0);
    expect(out.stdout).toContain(`${core.vertexCount} vertices, ${FRAMES} frames`);
    const pc2 = new Uint8Array(await readFile(join(dir, 'cape.pc2')));
    const view = new DataView(pc2.buffer, pc2.byteOffset);
    expect(new TextDecoder().decode(pc2.subarray(0, 12))).toBe('POINTCACHE2\0');
    expect(view.getInt32(12, true)).toBe(1);
    expect(view.getInt32(16, true)).toBe(core.vertexCount);
    expect(view.getFloat32(24, true)).toBe(1);
    expect(view.getInt32(28, true)).toBe(FRAMES);
    expect(pc2.length).toBe(32 + FRAMES * core.vertexCount * 12);
    const n = core.vertexCount;
    for (const j of [0, 17, FRAMES - 1]) {
      for (const v of [0, Math.floor(n / 2), n - 1]) {
        for (let c = 0; c < 3; c++) {
          // PC2 stores the core's float32 positions unchanged: bit-equal.
          expect(view.getFloat32(32 + ((j * n + v) * 3 + c) * 4, true)).toBe(frames[j][v * 3 + c]);
        }
      }
    }
    const obj = await readFile(join(dir, 'cape.obj'), 'utf8');
    expect(obj.split('\n').filter((l) => l.startsWith('v ')).length).toBe(n);
    expect(obj.split('\n').filter((l) => l.startsWith('f ')).length).toBe(core.triangleCount);
  });
});

describe('bake recipes', () => {
  it('bakes a share link (#v=1) to exactly the frames the app shows for it', async () => {
    // A preset with a small mesh: different from the default scene in every emitter, quick to bake.
    const gale = presets().find((p) => p.name === 'Gale') ?? presets()[1];
    const params = { ...gale.params, resolution: 1500 };
    const out = await bake(linkTo('http://localhost:5173/', params), '--format', 'pc2', '--frames', '3', '-o', join(dir, 'link.pc2'));
    expect(out.code, out.stderr).toBe(0);
    const pc2 = new Uint8Array(await readFile(join(dir, 'link.pc2')));
    const expected = new Billow(params);
    const n = expected.vertexCount;
    for (let j = 0; j < 3; j++, expected.step()) {
      const stored = new Float32Array(pc2.slice(32 + j * n * 12, 32 + (j + 1) * n * 12).buffer);
      expect(stored).toEqual(expected.positions());
    }
    expected.dispose();
    await rm(join(dir, 'link.pc2'));
    await rm(join(dir, 'link.obj'));
  });

  it('reads a params JSON file holding only some fields, and --resolution overrides it', async () => {
    const file = join(dir, 'params.json');
    await writeFile(file, JSON.stringify({ seed: 7, resolution: 1500 }));
    const out = await bake(file, '--format', 'pc2', '--frames', '2', '--resolution', '2000', '-o', join(dir, 'small.pc2'));
    expect(out.code).toBe(0);
    const expected = new Billow({ ...defaultParams(), seed: 7, resolution: 2000 });
    expect(out.stdout).toContain(`${expected.vertexCount} vertices, 2 frames`);
    expect(expected.vertexCount).not.toBe(core.vertexCount);
    expected.dispose();
    await rm(join(dir, 'small.pc2'));
    await rm(join(dir, 'small.obj'));
    await rm(file);
  });
});

describe('bake with bad input', () => {
  const cases: [string, string[], RegExp][] = [
    ['a broken link', ['http://localhost:5173/#p=eyJzZWVkIjo', '--format', 'glb', '--frames', '4'], /link is broken|cut short/],
    ['an unknown format', ['http://localhost:5173/', '--format', 'fbx', '--frames', '4'], /unknown format "fbx"/],
    ['zero frames', ['http://localhost:5173/', '--format', 'glb', '--frames', '0'], /--frames must be a whole number from 1 to 1048576/],
    [
      'an exact glb over the morph-target limit',
      ['http://localhost:5173/', '--format', 'glb', '--frames', '241'],
      /241 frames would be 241 morph targets, over the limit of 240 .*use --format compact or --format vat/,
    ],
    [
      'a missing params file',
      ['no-such-params.json', '--format', 'glb', '--frames', '4'],
      /cannot read params file no-such-params.json: no such file/,
    ],
    ['invalid params', [recipeLink('http://localhost:5173/', { pinRadius: -1 }), '--format', 'glb', '--frames', '4'], /pinRadius/],
    [
      'a share link with a bad field',
      ['http://localhost:5173/#v=1&pin=abc', '--format', 'glb', '--frames', '4'],
      /link is broken: pinRadius/,
    ],
  ];
  it('a missing output folder: says so before baking', async () => {
    const out = await bake('http://localhost:5173/', '--format', 'glb', '--frames', '4', '-o', join(dir, 'no-such-folder', 'x.glb'));
    expect(out.code).not.toBe(0);
    expect(out.stderr).toMatch(/the output folder .*no-such-folder does not exist/);
  });

  it.each(cases)('%s: clear message, non-zero exit, no file', async (_, args, message) => {
    const before = await readdir(dir);
    const file = join(dir, 'bad.glb');
    const out = await bake(...args, '-o', file);
    expect(out.code).not.toBe(0);
    expect(out.stderr).toMatch(message);
    expect(out.stderr).not.toMatch(/\n\s+at /); // a message, not a stack trace
    expect(await readdir(dir)).toEqual(before); // neither the file nor a temporary one
  });
});
