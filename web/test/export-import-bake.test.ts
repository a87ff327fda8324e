// The bake command on the user's own cape and avatar, end to end against the real core: every
// format keeps the imported cape's vertex count and order, UVs, node name and material (read back by
// three.js and checked against the input file read by three.js too, an independent path), an avatar
// alone fits the default cape, a scene file bakes with its paints, and every bad file fails with the
// readers' message and writes nothing. Blender's own importers check the same when bpy is at hand.
import { existsSync } from 'node:fs';
import { execFile } from 'node:child_process';
import { copyFile, mkdir, mkdtemp, readdir, readFile, rm, writeFile } from 'node:fs/promises';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { promisify } from 'node:util';
import { zipSync } from 'fflate';
import { Mesh } from 'three';
import type { BufferGeometry, MeshStandardMaterial } from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { OBJLoader } from 'three/examples/jsm/loaders/OBJLoader.js';
import { afterAll, beforeAll, describe, expect, it, vi } from 'vitest';
import { Billow, defaultParams, loadCore } from '../src/core/billow.js';
import { applyScene } from '../src/import/apply-scene.js';
import type { SceneImports } from '../src/import/apply-scene.js';
import { readMeshFile } from '../src/import/read-mesh-file.js';
import { writeScene } from '../src/import/scene-file.js';
import { sha256Hex } from '../src/import/sha256.js';
import { linkTo } from '../src/links/link-v1.js';
import { type Bake, bake, blendedPositions, loadGlb, maxDistance, validateGlb } from './export-helpers.js';
import { writeFixtures } from './fixtures/make-fixtures.js';

// Each bake is a fresh process that loads the core: seconds each on a busy machine.
vi.setConfig({ testTimeout: 120_000, hookTimeout: 180_000 });

const run = promisify(execFile);
const root = resolve(import.meta.dirname, '../..');
// Enough frames for the cape to move away from rest; few, so the suite stays quick.
const FRAMES = 12;

let dir: string;
let fixtures: string;
const fixture = (name: string) => join(fixtures, name);

beforeAll(async () => {
  dir = await mkdtemp(join(tmpdir(), 'billow-import-bake-'));
  fixtures = join(dir, 'fixtures');
  await writeFixtures(fixtures);
  await loadCore();
});

afterAll(async () => {
  await rm(dir, { recursive: true, force: true });
});

/** The first mesh three's GLTFLoader makes of a glb (of the given name, when given). */
function gltfMesh(bytes: Uint8Array, name?: string): Promise<Mesh> {
  const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength) as ArrayBuffer;
  return new Promise((resolve, reject) => {
    new GLTFLoader().parse(
      buffer,
      '',
      (gltf) => {
        let mesh: Mesh | undefined;
        gltf.scene.traverse((o) => {
          if (o instanceof Mesh && !mesh && (name === undefined || o.name === name)) mesh = o;
        });
        if (mesh) resolve(mesh);
        else reject(new Error(`no mesh${name ? ` named ${name}` : ''} in the glb`));
      },
      reject,
    );
  });
}

/** The mesh three's OBJLoader makes of an OBJ's text: one position and uv per face corner. */
function objMesh(text: string): Mesh {
  let mesh: Mesh | undefined;
  new OBJLoader().parse(text).traverse((o) => {
    if (o instanceof Mesh && !mesh) mesh = o;
  });
  if (!mesh) throw new Error('no mesh in the OBJ');
  return mesh;
}

/** An OBJ's `v` lines in file order, as float32 (the file's vertex list). */
function objVertices(text: string): Float32Array {
  const out: number[] = [];
  for (const line of text.split('\n')) {
    const parts = line.trim().split(/\s+/);
    if (parts[0] === 'v') out.push(Number(parts[1]), Number(parts[2]), Number(parts[3]));
  }
  return Float32Array.from(out);
}

/** An OBJ's first `o` name. */
function objName(text: string): string | undefined {
  return /^o (.+)$/m.exec(text)?.[1].trim();
}

/** A PC2 file: its header and its frames of points. */
function readPc2(bytes: Uint8Array): { points: number; samples: number; frames: Float32Array[] } {
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  expect(new TextDecoder().decode(bytes.subarray(0, 11))).toBe('POINTCACHE2');
  const points = view.getInt32(16, true);
  const samples = view.getInt32(28, true);
  const data = new Float32Array(bytes.buffer.slice(bytes.byteOffset + 32, bytes.byteOffset + bytes.byteLength));
  return { points, samples, frames: Array.from({ length: samples }, (_, j) => data.subarray(3 * points * j, 3 * points * (j + 1))) };
}

/** The largest difference of two arrays' elements (of equal length: a length mismatch fails). */
function maxDifference(a: ArrayLike<number>, b: ArrayLike<number>): number {
  expect(a.length).toBe(b.length);
  let max = 0;
  for (let i = 0; i < a.length; i++) max = Math.max(max, Math.abs(a[i] - b[i]));
  return max;
}

/**
 * Each triangle of unrolled corners (3 positions and uvs per triangle), its corners in order, to a
 * micrometre (far below the capes' spacing of centimetres, far above float32 rounding of 1 − v).
 */
function triangleCorners(positions: Float32Array, uvs: Float32Array): string[] {
  const out: string[] = [];
  for (let t = 0; t < positions.length / 9; t++) {
    const corner = (c: number) =>
      [...positions.subarray(3 * c, 3 * c + 3), ...uvs.subarray(2 * c, 2 * c + 2)].map((x) => x.toFixed(6)).join(' ');
    out.push([corner(3 * t), corner(3 * t + 1), corner(3 * t + 2)].join(' | '));
  }
  return out;
}

function attribute(geometry: BufferGeometry, name: string): Float32Array {
  const a = geometry.getAttribute(name);
  const out = new Float32Array(a.count * a.itemSize);
  for (let i = 0; i < a.count; i++) for (let k = 0; k < a.itemSize; k++) out[i * a.itemSize + k] = a.getComponent(i, k);
  return out;
}

/** The file's positions and UVs as three.js reads them: a glb by vertex, an OBJ by face corner (its own order of triangles). */
interface Input {
  file: string;
  name: string;
  material: string;
  kind: 'glb' | 'obj';
}

const INPUTS: Input[] = [
  { file: 'cape-seams.glb', name: 'Cape', material: 'CapeCloth', kind: 'glb' },
  { file: 'cape-quads.obj', name: 'QuadCape', material: 'Wool', kind: 'obj' },
];

// Float32 positions written to 9 significant digits (the OBJ) or as floats (the glb) come back
// exactly; 1e-6 m is far below any misplaced or reordered vertex (the capes' vertices are centimetres apart).
const SAME_PLACE = 1e-6;

describe.each(INPUTS)('bake --cape $file', (input) => {
  describe.each(['glb', 'compact'] as const)('--format %s', (format) => {
    let out: Bake;
    let bytes: Uint8Array;
    let inputBytes: Uint8Array;

    beforeAll(async () => {
      const file = join(dir, `${input.file}.${format}.glb`);
      out = await bake('http://localhost:5173/', '--cape', fixture(input.file), '--format', format, '--frames', String(FRAMES), '-o', file);
      bytes = new Uint8Array(await readFile(file));
      inputBytes = new Uint8Array(await readFile(fixture(input.file)));
    });

    it('succeeds and passes the Khronos glTF-Validator with no errors', async () => {
      expect(out.code, out.stderr).toBe(0);
      const report = await validateGlb(bytes);
      expect(report.issues.messages.filter((m) => m.severity === 0)).toEqual([]);
      expect(report.issues.numErrors).toBe(0);
    });

    it("keeps the node's name and the material's", async () => {
      const cape = (await loadGlb(bytes)).cape;
      expect(cape.name).toBe(input.name);
      expect((cape.material as MeshStandardMaterial).name).toBe(input.material);
    });

    it.runIf(input.kind === 'glb')("has the input's vertices in the input's order, its triangles and its UVs", async () => {
      const cape = (await loadGlb(bytes)).cape;
      const original = await gltfMesh(inputBytes, input.name);
      expect(cape.geometry.getAttribute('position').count).toBe(original.geometry.getAttribute('position').count);
      expect(maxDistance(attribute(cape.geometry, 'position'), attribute(original.geometry, 'position'))).toBeLessThanOrEqual(SAME_PLACE);
      expect(maxDifference(attribute(cape.geometry, 'uv'), attribute(original.geometry, 'uv'))).toBeLessThanOrEqual(SAME_PLACE);
      expect(Array.from(cape.geometry.index!.array)).toEqual(Array.from(original.geometry.index!.array));
    });

    it.runIf(input.kind === 'obj')("has the input's face corners in the input's order, and its UVs", async () => {
      const cape = (await loadGlb(bytes)).cape;
      // OBJLoader gives one vertex per face corner, in the file's order of faces and corners
      // (quads split 0-1-2, 0-2-3, as the reader does): the export's triangles, unrolled, must be
      // the same corners, triangle by triangle, in the same turning order (exports write the
      // file's triangles, though the core turns a mirrored island's round: reversedIslands).
      const text = new TextDecoder().decode(inputBytes);
      const original = objMesh(text);
      const corners = cape.geometry.toNonIndexed();
      // The glb stores glTF's v (down); the OBJ's vt runs up.
      const flippedUv = attribute(original.geometry, 'uv').map((x, i) => (i % 2 === 1 ? 1 - x : x));
      expect(triangleCorners(attribute(corners, 'position'), attribute(corners, 'uv'))).toEqual(
        triangleCorners(attribute(original.geometry, 'position'), flippedUv),
      );
      // One glb vertex per `v` line of this file (each `v` has one `vt`).
      expect(cape.geometry.getAttribute('position').count).toBe(objVertices(text).length / 3);
    });
  });

  describe('--format pc2', () => {
    let out: Bake;
    let obj: string;
    let pc2: ReturnType<typeof readPc2>;
    let inputVertices: Float32Array;

    beforeAll(async () => {
      out = await bake(
        'http://localhost:5173/',
        '--cape',
        fixture(input.file),
        '--format',
        'pc2',
        '--frames',
        String(FRAMES),
        '-o',
        join(dir, `${input.file}.pc2`),
      );
      obj = await readFile(join(dir, `${input.file}.obj`), 'utf8');
      pc2 = readPc2(new Uint8Array(await readFile(join(dir, `${input.file}.pc2`))));
      const inputBytes = new Uint8Array(await readFile(fixture(input.file)));
      inputVertices =
        input.kind === 'glb'
          ? attribute((await gltfMesh(inputBytes, input.name)).geometry, 'position')
          : objVertices(new TextDecoder().decode(inputBytes));
    });

    it("writes the input's vertex list, in its order, and a point cache of as many points", () => {
      expect(out.code, out.stderr).toBe(0);
      const rest = objVertices(obj);
      expect(rest.length).toBe(inputVertices.length);
      expect(maxDistance(rest, inputVertices)).toBeLessThanOrEqual(SAME_PLACE);
      expect(pc2.points).toBe(inputVertices.length / 3);
      expect(pc2.samples).toBe(FRAMES);
    });

    it("keeps the node's name and the material's", () => {
      expect(objName(obj)).toBe(input.name);
      expect(obj).toMatch(new RegExp(`^usemtl ${input.material}$`, 'm'));
    });

    it('moves: the last frame is not the rest mesh', () => {
      // The default wind moves the cape by centimetres within a few frames; a millimetre is far
      // above rounding and far below that.
      expect(maxDistance(pc2.frames[FRAMES - 1], objVertices(obj))).toBeGreaterThan(1e-3);
    });
  });
});

/** The core's frames 0..count-1 of a scene (world space), copied, as the bake computes them. */
function coreFrames(scene: SceneImports, count: number): Float32Array[] {
  const billow = new Billow(defaultParams());
  try {
    applyScene(billow, scene);
    const frames: Float32Array[] = [];
    for (let j = 0; j < count; j++) {
      if (j === 0) billow.seek(0);
      else billow.step();
      frames.push(billow.positions().slice());
    }
    return frames;
  } finally {
    billow.dispose();
  }
}

async function readMesh(name: string, index = 0) {
  return (await readMeshFile([{ name, bytes: new Uint8Array(await readFile(fixture(name))) }])).meshes[index];
}

describe('bake --avatar alone', () => {
  it('bakes the default cape fitted to the avatar, colliding with it: the core frame for frame', async () => {
    const out = await bake(
      'http://localhost:5173/',
      '--avatar',
      fixture('avatar-skinned.glb'),
      '--format',
      'pc2',
      '--no-loop',
      '--frames',
      String(FRAMES),
      '-o',
      join(dir, 'avatar.pc2'),
    );
    expect(out.code, out.stderr).toBe(0);
    const pc2 = readPc2(new Uint8Array(await readFile(join(dir, 'avatar.pc2'))));
    const expected = coreFrames({ avatar: await readMesh('avatar-skinned.glb') }, FRAMES);
    const mannequin = coreFrames({}, 1);
    expect(pc2.points * 3).toBe(mannequin[0].length); // the default cape's vertices
    // PC2 stores the core's float32 positions unchanged (no source: no transform).
    for (const j of [0, FRAMES - 1]) expect(maxDistance(pc2.frames[j], expected[j]), `frame ${j}`).toBe(0);
    // The fit moves the cape onto the avatar's shoulders: the mannequin's cape is elsewhere by
    // more than a centimetre (the fixture's shoulders are not the mannequin's).
    expect(maxDistance(pc2.frames[0], mannequin[0])).toBeGreaterThan(0.01);
  });
});

describe('bake --avatar --format compact', () => {
  // Enough frames for the push-out to move vertices off their offset directions for a while.
  const COMPACT_FRAMES = 48;

  it('meets its bound, as reported and as three.js decodes the file, against the core frame for frame', async () => {
    const file = join(dir, 'avatar-compact.glb');
    const out = await bake(
      'http://localhost:5173/',
      '--avatar',
      fixture('avatar-skinned.glb'),
      '--format',
      'compact',
      '--no-loop',
      '--frames',
      String(COMPACT_FRAMES),
      '-o',
      file,
    );
    expect(out.code, out.stderr).toBe(0);
    const [, rms, bound] = /error RMS ([\d.]+) mm, max [\d.]+ mm \(bound ([\d.]+) mm\)/.exec(out.stdout)!.map(Number);
    // The printout rounds to 3 significant digits.
    expect(rms).toBeLessThanOrEqual(bound * 1.005);
    const loaded = await loadGlb(new Uint8Array(await readFile(file)));
    const expected = coreFrames({ avatar: await readMesh('avatar-skinned.glb') }, COMPACT_FRAMES);
    let sum = 0;
    let count = 0;
    for (let j = 0; j < COMPACT_FRAMES; j++) {
      const shown = blendedPositions(loaded, j / 30);
      for (let i = 0; i < shown.length; i += 3) {
        sum += (shown[i] - expected[j][i]) ** 2 + (shown[i + 1] - expected[j][i + 1]) ** 2 + (shown[i + 2] - expected[j][i + 2]) ** 2;
        count++;
      }
    }
    // Every key, decoded by three.js (targets × weights in float32): the RMS the bound is about,
    // re-measured from the file; 1e-6 m is float32 rounding of the blend.
    const measured = Math.sqrt(sum / count) * 1000;
    expect(measured).toBeLessThanOrEqual(bound * 1.005 + 1e-3);
    expect(Math.abs(measured - rms)).toBeLessThanOrEqual(0.01 * rms + 1e-3);
  });
});

describe('bake scene.billow.zip', () => {
  it("bakes the scene's cape with its UV scale and paints", async () => {
    const mesh = await readMesh('cape-seams.glb');
    const bytes = new Uint8Array(await readFile(fixture('cape-seams.glb')));
    const sha256 = await sha256Hex(bytes);
    const n = mesh.positions.length / 3;
    let top = -Infinity;
    for (let i = 0; i < n; i++) top = Math.max(top, mesh.positions[3 * i + 1]);
    // Pinned: the vertices within a centimetre of the top edge; the response halves the motion.
    const pins = Uint8Array.from({ length: n }, (_, i) => (mesh.positions[3 * i + 1] > top - 0.01 ? 1 : 0));
    const response = new Float32Array(n).fill(0.5);
    const probe = new Billow(defaultParams());
    const median = probe.setCape({ positions: mesh.positions, normals: mesh.normals, uvs: mesh.uvs!, indices: mesh.indices }).medianUvScale;
    probe.dispose();
    const uvScale = 1.25 * median; // away from the median, so a bake that ignored it would differ
    const link = linkTo('http://localhost:5173/', defaultParams(), { cape: { sha256, mesh: 0, name: 'cape-seams.glb' } }).split('#')[1];
    const zip = writeScene(link, [
      {
        sha256,
        fileName: 'cape-seams.glb',
        bytes,
        cape: { mesh: { index: 0, name: 'Cape' }, uvScale, rotation: 0, paint: { pins, response } },
        avatar: null,
      },
    ]);
    await writeFile(join(dir, 'scene.billow.zip'), zip);

    const out = await bake(
      join(dir, 'scene.billow.zip'),
      '--format',
      'pc2',
      '--no-loop',
      '--frames',
      String(FRAMES),
      '-o',
      join(dir, 'scene.pc2'),
    );
    expect(out.code, out.stderr).toBe(0);
    const pc2 = readPc2(new Uint8Array(await readFile(join(dir, 'scene.pc2'))));
    const expected = coreFrames({ cape: { mesh, uvScale, paint: { pins, response } } }, FRAMES);
    const unpainted = coreFrames({ cape: { mesh } }, FRAMES);
    // The glb's node is at the origin (identity): the file's space is the core's, bit for bit.
    expect(maxDistance(pc2.frames[FRAMES - 1], expected[FRAMES - 1])).toBe(0);
    // Half the response and another scale move the cape differently by far more than rounding.
    expect(maxDistance(pc2.frames[FRAMES - 1], unpainted[FRAMES - 1])).toBeGreaterThan(1e-4);
  });
});

describe('bake with a bad import', () => {
  const cases: [string, () => string[], RegExp][] = [
    ['a truncated glb', () => ['--cape', fixture('bad-truncated.glb')], /bad-truncated\.glb is truncated/],
    ['a file that is no mesh', () => ['--cape', fixture('bad-garbage.glb')], /is not a mesh file/],
    ['a cape with no UVs', () => ['--cape', fixture('bad-no-uvs.glb')], /has no UVs/],
    ['a NaN coordinate', () => ['--cape', fixture('bad-nan.obj')], /NaN or infinite coordinate/],
    ['zero-area UVs', () => ['--cape', fixture('bad-zero-area-uvs.obj')], /zero-area UVs/],
    ['more vertices than the cap', () => ['--cape', fixture('bad-too-many-vertices.glb')], /at most 1000000 are imported/],
    ['an OBJ with no faces', () => ['--cape', fixture('bad-no-mesh.obj')], /holds no faces/],
    ['Draco compression', () => ['--cape', fixture('bad-draco.gltf')], /Draco compression/],
    ['a .gltf without its .bin', () => ['--cape', join(dir, 'lonely', 'cape-external.gltf')], /needs its buffer file "cape-external\.bin"/],
    ['a wrong mesh name', () => ['--cape', fixture('cape-and-avatar.glb'), '--cape-mesh', 'Nope'], /has no mesh "Nope" \(it has 0: Cape/],
    ['several meshes and no choice', () => ['--cape', fixture('cape-and-avatar.glb')], /has 3 meshes; pick one/],
    ['a bad avatar file', () => ['--avatar', fixture('bad-garbage.glb')], /bad-garbage\.glb is not a mesh file/],
    ['a missing cape file', () => ['--cape', join(dir, 'no-such-cape.glb')], /cannot read the cape .*no-such-cape\.glb: no such file/],
  ];

  beforeAll(async () => {
    await mkdir(join(dir, 'lonely'), { recursive: true });
    await copyFile(fixture('cape-external.gltf'), join(dir, 'lonely', 'cape-external.gltf'));
    await mkdir(join(dir, 'out'), { recursive: true });
  });

  it.each(cases)('%s: the reader’s message, non-zero exit, no file', async (_, args, message) => {
    const out = await bake('http://localhost:5173/', ...args(), '--format', 'glb', '--frames', '4', '-o', join(dir, 'out', 'bad.glb'));
    expect(out.code).not.toBe(0);
    expect(out.stderr).toMatch(message);
    expect(out.stderr).not.toMatch(/\n\s+at /); // a message, not a stack trace
    expect(await readdir(join(dir, 'out'))).toEqual([]); // neither the file nor a temporary one
  });

  it('a link naming a cape given no --cape: names the file to give', async () => {
    const sha256 = 'ab'.repeat(32);
    const link = linkTo('http://localhost:5173/', defaultParams(), { cape: { sha256, mesh: 0, name: 'hero-cape.glb' } });
    const out = await bake(link, '--format', 'glb', '--frames', '4', '-o', join(dir, 'out', 'bad.glb'));
    expect(out.code).not.toBe(0);
    expect(out.stderr).toMatch(/names a cape \(hero-cape\.glb, SHA-256 abababababab…\); give its file with --cape FILE/);
    expect(await readdir(join(dir, 'out'))).toEqual([]);
  });

  it('a scene file that is not one: says why, writes nothing', async () => {
    await writeFile(join(dir, 'not-a-scene.billow.zip'), zipSync({ 'readme.txt': new TextEncoder().encode('hello') }));
    const out = await bake(join(dir, 'not-a-scene.billow.zip'), '--format', 'glb', '--frames', '4', '-o', join(dir, 'out', 'bad.glb'));
    expect(out.code).not.toBe(0);
    expect(out.stderr).toMatch(/This scene file cannot be opened: it has no scene\.json/);
    expect(await readdir(join(dir, 'out'))).toEqual([]);
  });
});

/** A Python with Blender's module: BILLOW_BPY_PYTHON, else the venv docs/export.md describes. */
const BPY_PYTHON = process.env.BILLOW_BPY_PYTHON ?? (existsSync('/tmp/bpyenv/bin/python') ? '/tmp/bpyenv/bin/python' : undefined);

describe.runIf(BPY_PYTHON !== undefined)('Blender 4.5 (needs bpy: BILLOW_BPY_PYTHON or /tmp/bpyenv)', () => {
  /** blender-check.py's JSON report (its last line). */
  async function blenderCheck(...args: string[]): Promise<Record<string, { original: Record<string, unknown> }>> {
    const { stdout } = await run(BPY_PYTHON!, ['scripts/blender-check.py', ...args], { cwd: root, maxBuffer: 16 * 2 ** 20 });
    return JSON.parse(stdout.trim().split('\n').at(-1)!) as Record<string, { original: Record<string, unknown> }>;
  }
  // The script rounds coordinates to 6 decimals: up to 0.5e-6 per axis on each side, so √3 · 1e-6.
  const ROUNDING = Math.sqrt(3) * 1e-6;

  it("imports the glb export of the seam cape with the original's vertices, in its order", async () => {
    const out = await bake(
      'http://localhost:5173/',
      '--cape',
      fixture('cape-seams.glb'),
      '--format',
      'glb',
      '--frames',
      '8',
      '-o',
      join(dir, 'blender.glb'),
    );
    expect(out.code, out.stderr).toBe(0);
    const report = await blenderCheck('--glb', join(dir, 'blender.glb'), '--original', fixture('cape-seams.glb'), '--frame', '3');
    const inputCount = (await readMesh('cape-seams.glb')).positions.length / 3;
    expect(report.glb.original).toMatchObject({ mesh: 'Cape', vertices: inputCount, same_count: true });
    expect(report.glb.original.max_rest_distance).toBeLessThanOrEqual(ROUNDING);
  });

  it("imports the compact glb of the default scene: its shape keys play the core's frame within the export's max error", async () => {
    const file = join(dir, 'blender-compact.glb');
    const out = await bake('http://localhost:5173/', '--format', 'compact', '--frames', '24', '-o', file);
    expect(out.code, out.stderr).toBe(0);
    const targets = Number(/, (\d+) morph targets/.exec(out.stdout)![1]);
    // The printed max error has three significant digits: allow its last one.
    const maxError = Number(/error RMS [\d.]+ mm, max ([\d.]+) mm/.exec(out.stdout)![1]) * 1.01e-3;
    // The vertex the wind moves most at frame 3 (a pinned one would pass whatever the shape keys do).
    const core = new Billow(defaultParams());
    core.seek(3);
    const offsets = core.offsets();
    let vertex = 0;
    for (let v = 1; v < offsets.length; v++) if (Math.abs(offsets[v]) > Math.abs(offsets[vertex])) vertex = v;
    const expected = Array.from(core.positions().slice(3 * vertex, 3 * vertex + 3));
    core.dispose();
    expect(Math.abs(offsets[vertex])).toBeGreaterThan(2 * maxError);
    const report = (await blenderCheck('--glb', file, '--frame', '3', '--vertex', String(vertex))) as unknown as {
      glb: { vertices: number; shape_keys: number; sample: { position: number[] } };
    };
    expect(report.glb.shape_keys).toBe(targets);
    expect(report.glb.vertices).toBe(offsets.length);
    // Blender's report rounds each coordinate to 1e-6 m.
    expect(maxDistance(report.glb.sample.position, expected)).toBeLessThanOrEqual(maxError + 1e-6);
  });

  it("imports the pc2 export of the quad cape (OBJ + Mesh Cache) with the original's vertices, in its order", async () => {
    const out = await bake(
      'http://localhost:5173/',
      '--cape',
      fixture('cape-quads.obj'),
      '--format',
      'pc2',
      '--frames',
      '8',
      '-o',
      join(dir, 'blender.pc2'),
    );
    expect(out.code, out.stderr).toBe(0);
    const report = await blenderCheck(
      '--obj',
      join(dir, 'blender.obj'),
      '--pc2',
      join(dir, 'blender.pc2'),
      '--original',
      fixture('cape-quads.obj'),
      '--frame',
      '3',
    );
    const inputCount = objVertices(await readFile(fixture('cape-quads.obj'), 'utf8')).length / 3;
    expect(report.pc2.original).toMatchObject({ mesh: 'QuadCape', vertices: inputCount, same_count: true });
    expect(report.pc2.original.max_rest_distance).toBeLessThanOrEqual(ROUNDING);
  });
});
