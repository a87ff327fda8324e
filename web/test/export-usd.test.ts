// The USD export read back by readers we did not write: Pixar's usd-core (its validators, the ones
// usdchecker runs, and its attribute reads) and Blender 4.5's USD importer (a Mesh Sequence Cache),
// on the real core's frames, for the default cape and a cape from the user's file. A structural
// read of the text itself needs no Python. Without usd-core or bpy those parts are skipped, and say
// so in their names.
import { execFile } from 'node:child_process';
import { existsSync } from 'node:fs';
import { mkdtemp, readdir, readFile, rm, writeFile } from 'node:fs/promises';
import { homedir, tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { promisify } from 'node:util';
import { afterAll, beforeAll, describe, expect, it, vi } from 'vitest';
import { Billow, defaultParams, loadCore } from '../src/core/billow.js';
import { bakeFrames } from '../src/export/bake-frames.js';
import { encodeBake, exportAnimation } from '../src/export/export-animation.js';
import { formatFloat32, usdIdentifier, usdString } from '../src/export/usda-writer.js';
import { ExportCancelledError, ExportInputError } from '../src/export/types.js';
import type { CapeSource } from '../src/export/types.js';
import { applyScene, capeSource } from '../src/import/apply-scene.js';
import type { ImportedMesh } from '../src/import/imported-mesh.js';
import { readMeshFile } from '../src/import/read-mesh-file.js';
import { maxDistance, syntheticSource } from './export-helpers.js';
import { makeFixtures } from './fixtures/make-fixtures.js';

vi.setConfig({ testTimeout: 180_000, hookTimeout: 180_000 });

const run = promisify(execFile);
const root = resolve(import.meta.dirname, '../..');
const tsx = join(root, 'node_modules', '.bin', 'tsx');

/** A Python with usd-core: BILLOW_USD_PYTHON, else the venv .ci/run makes. */
const USD_VENV = join(homedir(), '.cache', 'billow', 'usd-26.11', 'bin', 'python');
const USD_PYTHON = process.env.BILLOW_USD_PYTHON ?? (existsSync(USD_VENV) ? USD_VENV : undefined);
/** A Python with Blender's module: BILLOW_BPY_PYTHON, else the venv docs/export.md describes. */
const BPY_PYTHON = process.env.BILLOW_BPY_PYTHON ?? (existsSync('/tmp/bpyenv/bin/python') ? '/tmp/bpyenv/bin/python' : undefined);

let dir: string;
beforeAll(async () => {
  dir = await mkdtemp(join(tmpdir(), 'billow-usd-'));
  await loadCore();
});
afterAll(async () => {
  await rm(dir, { recursive: true, force: true });
});

/** A time-sampled attribute's samples, read from the text: time code → the flat numbers of its array. */
function timeSamples(text: string, declaration: string): Map<number, number[]> {
  const start = text.indexOf(`${declaration}.timeSamples = {\n`);
  expect(start, `${declaration} is time-sampled`).toBeGreaterThanOrEqual(0);
  const end = text.indexOf('\n        }\n', start);
  const out = new Map<number, number[]>();
  for (const line of text.slice(start, end).split('\n').slice(1)) {
    const m = /^\s*(\d+): \[(.*)\],$/.exec(line);
    expect(m, line.slice(0, 80)).not.toBeNull();
    out.set(Number(m![1]), numbers(m![2]));
  }
  return out;
}

/** The numbers of an array's text, in order. */
function numbers(text: string): number[] {
  return (text.match(/-?[\d.]+(?:e[+-]?\d+)?/g) ?? []).map(Number);
}

/** A uniform (not sampled) array attribute's numbers. */
function arrayValue(text: string, declaration: string): number[] {
  const m = new RegExp(`${declaration.replace(/[[\]]/g, '\\$&')} = \\[([^\\]]*)\\]`).exec(text);
  expect(m, declaration).not.toBeNull();
  return numbers(m![1]);
}

describe('USD text (read by the test itself)', () => {
  it('writes each float32 as the shortest text that reads back to it', () => {
    // A fixed-seed spread over the magnitudes a cape has (metres: micrometres to tens of metres).
    let state = 12345;
    const random = () => (state = (Math.imul(state, 1664525) + 1013904223) >>> 0) / 2 ** 32;
    for (let i = 0; i < 20_000; i++) {
      const f = Math.fround((random() - 0.5) * 10 ** Math.floor(random() * 8 - 6));
      const text = formatFloat32(f);
      expect(Math.fround(Number(text))).toBe(f);
      // Shortest: one significant digit fewer no longer reads back (9 always suffice for a float32).
      const digits = text
        .replace(/^-|e.*$/g, '')
        .replace('.', '')
        .replace(/^0+|0+$/g, '').length;
      expect(digits).toBeLessThanOrEqual(9);
      const shorterReadsBack = digits > 1 && Math.fround(Number(f.toPrecision(digits - 1))) === f;
      expect(shorterReadsBack, text).toBe(false);
    }
    expect([0.1, -0.5, 1, 100, 1e-7, 0, -0].map((x) => formatFloat32(x))).toEqual(['0.1', '-0.5', '1', '100', '0.0000001', '0', '-0']);
  });

  it('makes prim names valid identifiers and quotes strings', () => {
    expect(usdIdentifier('Hero Cape.001', 'Cape')).toBe('Hero_Cape_001');
    expect(usdIdentifier('3rd-cape', 'Cape')).toBe('_3rd_cape');
    expect(usdIdentifier('', 'Cape')).toBe('Cape');
    expect(usdIdentifier('Капа', 'Cape')).toBe('Cape');
    expect(usdString('a "b" \\ c\nd')).toBe('"a \\"b\\" \\\\ c\\nd"');
  });

  it('holds the stage metadata, one sample per frame, the loop closed, the triangles and the recipe', async () => {
    const source = syntheticSource(12, 9);
    const params = { frameRate: 24, note: 'a "quoted" recipe' };
    const r = await exportAnimation(source, { format: 'usd', frameCount: 10, fps: 24, loop: true, params, baseName: 'cape' });
    expect(r.files.map((f) => f.name)).toEqual(['cape.usda']);
    expect(r.error).toEqual({ rms: 0, max: 0 });
    const text = new TextDecoder().decode(r.files[0].bytes);
    expect(text.startsWith('#usda 1.0\n(\n')).toBe(true);
    for (const line of [
      'defaultPrim = "Billow"',
      'metersPerUnit = 1',
      'upAxis = "Y"',
      'timeCodesPerSecond = 24',
      'framesPerSecond = 24',
      'startTimeCode = 0',
      // 10 frames and the closing sample: time codes 0..10.
      'endTimeCode = 10',
      'uniform token orientation = "rightHanded"',
      'uniform token subdivisionScheme = "none"',
      'bool loop = 1',
    ]) {
      expect(text).toContain(line);
    }
    const points = timeSamples(text, 'point3f[] points');
    const normals = timeSamples(text, 'normal3f[] normals');
    const extent = timeSamples(text, 'float3[] extent');
    expect([...points.keys()]).toEqual([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10]);
    expect([...normals.keys()]).toEqual([...points.keys()]);
    expect([...extent.keys()]).toEqual([...points.keys()]);
    // The bake the file was written from, frame for frame: the text reads back as the same float32s.
    const bake = bakeFrames(syntheticSource(12, 9), { frameCount: 10, fps: 24, loop: true });
    const n3 = bake.vertexCount * 3;
    for (const [t, values] of points) {
      const j = t % 10;
      expect(Float32Array.from(values)).toEqual(bake.positions.subarray(j * n3, (j + 1) * n3));
      expect(Float32Array.from(normals.get(t)!)).toEqual(bake.normals.subarray(j * n3, (j + 1) * n3));
    }
    expect(points.get(10)).toEqual(points.get(0));
    expect(arrayValue(text, 'int[] faceVertexIndices')).toEqual([...bake.indices]);
    const counts = arrayValue(text, 'int[] faceVertexCounts');
    expect(counts.length).toBe(bake.indices.length / 3);
    expect(new Set(counts)).toEqual(new Set([3]));
    expect(Float32Array.from(arrayValue(text, 'texCoord2f[] primvars:st'))).toEqual(bake.uvs);
    const recipe = /string params = ("(?:[^"\\]|\\.)*")/.exec(text);
    expect(JSON.parse(JSON.parse(recipe![1]) as string)).toEqual(params);
  });

  it('without a loop ends on the last frame, and the mannequin is a second prim', async () => {
    const r = await exportAnimation(syntheticSource(6, 5), { format: 'usd', frameCount: 4, fps: 30, loop: false, avatar: true });
    const text = new TextDecoder().decode(r.files[0].bytes);
    expect(text).toContain('endTimeCode = 3');
    expect(text).toContain('bool loop = 0');
    expect([...timeSamples(text, 'point3f[] points').keys()]).toEqual([0, 1, 2, 3]);
    expect(text).toContain('def Mesh "Cape"');
    expect(text).toContain('def Mesh "Avatar"');
  });

  it("writes a user's cape under its name, made an identifier, with its transform", async () => {
    const source = syntheticSource(5, 4);
    const n = source.vertexCount;
    const world = [0.01, 0, 0, 0, 0, 0.01, 0, 0, 0, 0, 0.01, 0, 0.5, 0.25, -1, 1];
    const cape: CapeSource = {
      name: 'Hero Cape.001',
      worldMatrix: world,
      textureUvs: Float32Array.from({ length: 2 * n }, (_, i) => (i % 2 ? 0.25 : 0.75)),
      sourceVertex: Uint32Array.from({ length: n }, (_, i) => i),
      sourceVertexCount: n,
      filePositions: null,
      material: null,
    };
    const r = await exportAnimation(source, { format: 'usd', frameCount: 2, loop: false, source: cape });
    const text = new TextDecoder().decode(r.files[0].bytes);
    expect(text).toContain('def Mesh "Hero_Cape_001"');
    expect(text).toContain('string sourceName = "Hero Cape.001"');
    // glTF's column-major array, row by row, is USD's row-vector matrix.
    expect(text).toContain('matrix4d xformOp:transform = ((0.01, 0, 0, 0), (0, 0.01, 0, 0), (0, 0, 0.01, 0), (0.5, 0.25, -1, 1))');
    // The file's v (down) is USD's t (up): 1 − 0.25.
    expect(arrayValue(text, 'texCoord2f[] primvars:st').slice(0, 2)).toEqual([0.75, 0.75]);
  });

  it('refuses a bad request with a message and no file', async () => {
    const source = syntheticSource(4, 3);
    await expect(exportAnimation(source, { format: 'usd', frameCount: 0 })).rejects.toThrow(ExportInputError);
    await expect(exportAnimation(source, { format: 'usd', frameCount: 0 })).rejects.toThrow(
      /frames must be a whole number from 1 to 1048576/,
    );
    await expect(exportAnimation(source, { format: 'usd', frameCount: 4, fps: 0 })).rejects.toThrow(/fps must be a number from 1 to 1000/);
    const controller = new AbortController();
    controller.abort();
    await expect(exportAnimation(source, { format: 'usd', frameCount: 4, signal: controller.signal })).rejects.toThrow(
      ExportCancelledError,
    );
    const bake = bakeFrames(source, { frameCount: 3 });
    await expect(encodeBake(bake, { format: 'usd', signal: controller.signal })).rejects.toThrow(ExportCancelledError);
    // A bake with no frames (built by hand: bakeFrames refuses one) is refused too, not written empty.
    await expect(encodeBake({ ...bake, frameCount: 0, positions: new Float32Array(0) }, { format: 'usd' })).rejects.toThrow(
      /needs at least one baked frame/,
    );
  });

  it('the bake command refuses zero frames and writes nothing', async () => {
    const out = join(dir, 'refused');
    await run('mkdir', ['-p', out]);
    const failed = await run(
      tsx,
      ['scripts/bake.ts', 'http://localhost:5173/', '--format', 'usd', '--frames', '0', '-o', join(out, 'x.usda')],
      {
        cwd: root,
      },
    ).then(
      () => ({ code: 0, stderr: '' }),
      (e: { code: number; stderr: string }) => e,
    );
    expect(failed.code).toBe(1);
    expect(failed.stderr).toMatch(/bake: --frames must be a whole number from 1 to 1048576 \(got 0\)/);
    expect(await readdir(out)).toEqual([]);
  });
});

/** The default scene's frames, straight from the core (world space, metres). */
function coreFrames(frames: number[]): Map<number, { positions: Float32Array; normals: Float32Array }> {
  const billow = new Billow(defaultParams());
  const out = new Map<number, { positions: Float32Array; normals: Float32Array }>();
  try {
    for (const f of frames) {
      billow.seek(f);
      out.set(f, { positions: billow.positions().slice(), normals: billow.normals().slice() });
    }
  } finally {
    billow.dispose();
  }
  return out;
}

/** The fixture's cape mesh (the seam cape, 0.5 m along +x by its node), as the app's reader makes it. */
async function fixtureCape(): Promise<{ bytes: Uint8Array; mesh: ImportedMesh }> {
  const bytes = (await makeFixtures()).get('cape-and-avatar.glb')!;
  const read = await readMeshFile([{ name: 'cape-and-avatar.glb', bytes }]);
  return { bytes, mesh: read.meshes.find((m) => m.name === 'Cape')! };
}

describe.runIf(USD_PYTHON !== undefined)('usd-core (needs Python usd-core: BILLOW_USD_PYTHON or ~/.cache/billow/usd-26.11)', () => {
  interface CheckReport {
    errors: unknown[];
    findings: number;
    stage: Record<string, unknown> & { custom_layer_data: { billow: Record<string, unknown> } };
    prims: { path: string; type: string }[];
    cape: Record<string, unknown> & {
      compared: { time: number; points: number; normals?: number }[];
      st_difference: number;
      winding: { faces: number; agree: number };
      local_transform: number[];
    };
  }
  async function usdCheck(file: string, expected?: unknown): Promise<{ code: number; stdout: string; report: CheckReport }> {
    const args = ['scripts/usd-check.py', file];
    if (expected !== undefined) {
      const path = `${file}.expected.json`;
      await writeFile(path, JSON.stringify(expected));
      args.push('--expected', path);
    }
    const result = await run(USD_PYTHON!, args, { cwd: root, maxBuffer: 64 * 2 ** 20 }).then(
      ({ stdout }) => ({ code: 0, stdout }),
      (e: { code: number; stdout: string }) => ({ code: e.code, stdout: e.stdout }),
    );
    return { ...result, report: JSON.parse(result.stdout.trim().split('\n').at(-1)!) as CheckReport };
  }

  // A looping export of one second (24 frames: the dialog's and the bake's common case, kept short).
  const FRAMES = 24;
  let file: string;
  beforeAll(async () => {
    const billow = new Billow(defaultParams());
    try {
      const r = await exportAnimation(billow, { format: 'usd', frameCount: FRAMES, loop: true, avatar: true, params: billow.params });
      file = join(dir, 'default.usda');
      await writeFile(file, r.files[0].bytes);
    } finally {
      billow.dispose();
    }
  });

  it("the default scene passes every validator and reads back as the core's frames", async () => {
    const sampled = [0, 7, 16, FRAMES - 1];
    const core = coreFrames(sampled);
    const samples = [...sampled, FRAMES].map((t) => {
      const frame = core.get(t % FRAMES)!;
      return { time: t, points: [...frame.positions], normals: [...frame.normals] };
    });
    const billow = new Billow(defaultParams());
    const st = [...billow.uvs()];
    const params = billow.params;
    billow.dispose();
    const { code, stdout, report } = await usdCheck(file, { prim: '/Billow/Cape', samples, st });
    expect(code, stdout).toBe(0);
    expect(report.errors).toEqual([]);
    expect(report.stage).toMatchObject({
      default_prim: 'Billow',
      meters_per_unit: 1,
      up_axis: 'Y',
      time_codes_per_second: 30, // the recipe's frameRate
      frames_per_second: 30,
      start_time_code: 0,
      end_time_code: FRAMES, // the closing sample of the loop
    });
    expect(JSON.parse(report.stage.custom_layer_data.billow.params as string)).toEqual(params);
    expect(report.prims).toEqual([
      { path: '/Billow', type: 'Xform' },
      { path: '/Billow/Cape', type: 'Mesh' },
      { path: '/Billow/Avatar', type: 'Mesh' },
    ]);
    const times = Array.from({ length: FRAMES + 1 }, (_, t) => t);
    expect(report.cape).toMatchObject({
      orientation: 'rightHanded',
      subdivision_scheme: 'none',
      face_vertex_counts: [3],
      point_times: times,
      normal_times: times,
      extent_times: times,
      normals_interpolation: 'vertex',
      st: { type: 'texCoord2f[]', interpolation: 'vertex', count: st.length / 2 },
      loop: true,
      first_last_equal: true,
      // The authored extent is the float32 box of the points, as USD computes it.
      extent_error: 0,
    });
    // Exactly the core's float32s (shortest round-trip text), well inside the 1e-5 m asked for.
    for (const row of report.cape.compared) {
      expect(row.points, `time ${row.time}`).toBe(0);
      expect(row.normals, `time ${row.time}`).toBe(0);
    }
    expect(report.cape.st_difference).toBe(0);
    // Counter-clockwise seen from the normals' side, as rightHanded means: every face agrees.
    expect(report.cape.winding.agree).toBe(report.cape.winding.faces);
  });

  it('the validators do fail a stage without metersPerUnit (the check can fail)', async () => {
    const broken = join(dir, 'no-units.usda');
    const text = await readFile(file, 'utf8');
    expect(text).toContain('    metersPerUnit = 1\n');
    await writeFile(broken, text.replace('    metersPerUnit = 1\n', ''));
    const { code, report } = await usdCheck(broken);
    expect(code).toBe(1);
    expect(report.errors.length).toBeGreaterThan(0);
    expect(JSON.stringify(report.errors)).toMatch(/metersPerUnit/);
  });

  it("an imported cape: its name, its node's transform, positions in its space, its UVs and triangles", async () => {
    const { mesh } = await fixtureCape();
    const frames = 6;
    const billow = new Billow(defaultParams());
    let world: Float32Array;
    let bytes: Uint8Array;
    let coreIndices: Uint32Array;
    try {
      const applied = applyScene(billow, { cape: { mesh } });
      const source = capeSource(mesh, applied.cape ?? undefined);
      billow.seek(frames - 1);
      world = billow.positions().slice();
      coreIndices = billow.indices().slice();
      const r = await exportAnimation(billow, { format: 'usd', frameCount: frames, loop: false, source });
      bytes = r.files[0].bytes;
    } finally {
      billow.dispose();
    }
    const path = join(dir, 'imported.usda');
    await writeFile(path, bytes);
    // The node moves the cape 0.5 m along +x: in the node's space the points are the core's world
    // positions less that (float32 rounding of a subtraction: under a micrometre at these sizes).
    const local = world.map((x, i) => (i % 3 === 0 ? x - 0.5 : x));
    const st = Array.from({ length: mesh.uvs!.length }, (_, i) => mesh.uvs![i]);
    const { code, stdout, report } = await usdCheck(path, {
      prim: '/Billow/Cape',
      samples: [{ time: frames - 1, points: [...local] }],
      st,
    });
    expect(code, stdout).toBe(0);
    expect(report.errors).toEqual([]);
    expect(report.cape).toMatchObject({ name: 'Cape', points: mesh.positions.length / 3, xform_op_order: ['xformOp:transform'] });
    expect(report.cape.local_transform).toEqual([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0.5, 0, 0, 1]);
    expect(report.cape.compared[0].points).toBeLessThan(1e-6);
    // The file's texture coordinates (the reader's, v up as USD's t), within float32 rounding of 1 − v twice.
    expect(report.cape.st_difference).toBeLessThan(1e-6);
    expect(report.cape.winding.agree).toBe(report.cape.winding.faces);
    // The file's triangles: as many as the core has (the file's own order, which the core may have turned).
    expect(report.cape.faces).toBe(coreIndices.length / 3);
  });
});

describe.runIf(BPY_PYTHON !== undefined)('Blender 4.5 USD import (needs bpy: BILLOW_BPY_PYTHON or /tmp/bpyenv)', () => {
  interface UsdReport {
    usd: {
      cape: string;
      vertices: number;
      modifier: { type: string; object_path: string };
      frame_range: number[];
      positions: number[][];
    };
  }
  async function blenderCheck(...args: string[]): Promise<UsdReport> {
    const { stdout } = await run(BPY_PYTHON!, ['scripts/blender-check.py', ...args], { cwd: root, maxBuffer: 64 * 2 ** 20 });
    return JSON.parse(stdout.trim().split('\n').at(-1)!) as UsdReport;
  }
  async function bake(...args: string[]): Promise<void> {
    await run(tsx, ['scripts/bake.ts', ...args], { cwd: root });
  }
  // The script rounds coordinates to 6 decimals (0.5e-6 per axis) and Blender's y-up to z-up turn is
  // a float32 rotation (about 1e-7 m here): both far inside the 1e-5 m asked for.
  const TOLERANCE = 1e-5;

  it("imports the default scene's bake with a Mesh Sequence Cache whose frame is the core's", async () => {
    const file = join(dir, 'blender.usda');
    await bake('http://localhost:5173/', '--format', 'usd', '--frames', '12', '--no-loop', '-o', file);
    const report = await blenderCheck('--usd', file, '--frame', '5', '--fps', '30');
    const core = coreFrames([5]).get(5)!;
    expect(report.usd.modifier).toMatchObject({ type: 'MESH_SEQUENCE_CACHE', object_path: '/Billow/Cape' });
    expect(report.usd.vertices).toBe(core.positions.length / 3);
    expect(report.usd.frame_range).toEqual([0, 11]);
    expect(maxDistance(report.usd.positions.flat(), core.positions)).toBeLessThan(TOLERANCE);
  });

  it("imports an imported cape's bake in the user's scene: the node's transform puts it where the core had it", async () => {
    const { bytes, mesh } = await fixtureCape();
    const cape = join(dir, 'cape-and-avatar.glb');
    await writeFile(cape, bytes);
    const file = join(dir, 'blender-imported.usda');
    await bake('http://localhost:5173/', '--cape', cape, '--cape-mesh', 'Cape', '--format', 'usd', '--frames', '6', '-o', file);
    const report = await blenderCheck('--usd', file, '--frame', '3', '--fps', '30');
    const billow = new Billow(defaultParams());
    let world: Float32Array;
    try {
      applyScene(billow, { cape: { mesh } });
      billow.seek(3);
      world = billow.positions().slice();
    } finally {
      billow.dispose();
    }
    expect(report.usd.cape).toBe('Cape');
    expect(report.usd.modifier.type).toBe('MESH_SEQUENCE_CACHE');
    expect(report.usd.vertices).toBe(mesh.positions.length / 3);
    expect(maxDistance(report.usd.positions.flat(), world)).toBeLessThan(TOLERANCE);
  });
});
