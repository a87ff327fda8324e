// Exports of a cape that rides the character's clip: the default cape walking, baked from the real
// wasm core, written as exact and compact glb with the avatar, read back with three.js's GLTFLoader
// and played with an AnimationMixer at the baked frames' times: the skinned and morphed cape
// against the core's positions, the avatar's capsules against the core's posed body, and the
// Khronos validator's report. A rig that does not fit together is refused with a clear message.
import { execFile } from 'node:child_process';
import { existsSync } from 'node:fs';
import { mkdtemp, rm, writeFile } from 'node:fs/promises';
import { homedir, tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { promisify } from 'node:util';
import { afterAll, beforeAll, describe, expect, it, vi } from 'vitest';
import { AnimationMixer, Mesh, Vector3 } from 'three';
import type { SkinnedMesh } from 'three';
import { Billow, defaultParams } from '../src/core/billow';
import { bakeFrames } from '../src/export/bake-frames.js';
import { capsuleMesh } from '../src/export/capsule-mesh.js';
import { encodeBake } from '../src/export/export-animation.js';
import { morphFrames } from '../src/export/cape-skin.js';
import { ExportInputError } from '../src/export/types.js';
import type { Bake, FrameSource } from '../src/export/types.js';
import { loadGlb, maxDistance, validateGlb } from './export-helpers.js';
import type { LoadedGlb } from './export-helpers.js';
import { loadTestCore } from './load-core';

vi.setConfig({ testTimeout: 120_000 });

const FRAMES = 12;
/** Capsule mesh vertices per capsule (capsule-mesh.ts's defaults: 2 poles + 2 × 8 rings × 24). */
const PER_CAPSULE = 2 + 2 * 8 * 24;

let bake: Bake;
let posed: Float32Array[];
/** Per frame, each vertex's place before skinning as the core has it. */
let unposed: Float32Array[];

beforeAll(() => {
  loadTestCore();
  const billow = new Billow({ ...defaultParams(), clip: 'Walk', resolution: 1500 });
  try {
    bake = bakeFrames(billow, { frameCount: FRAMES, params: billow.params });
    posed = [];
    unposed = [];
    billow.seek(0);
    for (let j = 0; j < FRAMES; j++) {
      if (j > 0) billow.step();
      posed.push(billow.posedCapsules().slice());
      unposed.push(billow.unposedPositions());
    }
  } finally {
    billow.dispose();
  }
});

/** The cape's positions three.js shows at `time`: the mixer's pose and weights, then skinning + morphs on the CPU. */
function played(loaded: LoadedGlb, time: number): { cape: Float32Array; capsules: Float32Array } {
  const mixer = new AnimationMixer(loaded.scene);
  mixer.clipAction(loaded.animations[0]).play();
  mixer.setTime(time);
  loaded.scene.updateMatrixWorld(true);
  const mesh = loaded.cape as SkinnedMesh;
  expect(mesh.isSkinnedMesh).toBe(true);
  mesh.skeleton.update();
  const count = mesh.geometry.getAttribute('position').count;
  const cape = new Float32Array(count * 3);
  const p = new Vector3();
  for (let i = 0; i < count; i++) {
    mesh.getVertexPosition(i, p);
    p.applyMatrix4(mesh.matrixWorld);
    cape.set([p.x, p.y, p.z], i * 3);
  }
  // Each capsule's ends a and b, from its mesh's two poles (a − r·u, b + r·u), in the core's order.
  const rig = bake.rig!;
  const capsules = new Float32Array(bake.bodyCapsules.length);
  rig.joints.forEach((joint, j) => {
    const mesh = loaded.scene.getObjectByName(`Avatar_${joint.name}`);
    const mine = [...rig.capsuleJoints].flatMap((owner, c) => (owner === j ? [c] : []));
    if (mine.length === 0) return;
    expect(mesh).toBeInstanceOf(Mesh);
    const position = (mesh as Mesh).geometry.getAttribute('position');
    mine.forEach((c, k) => {
      const r = bake.bodyCapsules[7 * c + 6];
      const p0 = new Vector3().fromBufferAttribute(position, k * PER_CAPSULE).applyMatrix4(mesh!.matrixWorld);
      const p1 = new Vector3().fromBufferAttribute(position, (k + 1) * PER_CAPSULE - 1).applyMatrix4(mesh!.matrixWorld);
      const u = p1.clone().sub(p0).normalize();
      capsules.set([...p0.clone().addScaledVector(u, r).toArray(), ...p1.clone().addScaledVector(u, -r).toArray(), r], 7 * c);
    });
  });
  mixer.stopAllAction();
  return { cape, capsules };
}

function capeError(loaded: LoadedGlb): number {
  const n3 = bake.vertexCount * 3;
  let worst = 0;
  for (let j = 0; j < FRAMES; j++) {
    const { cape } = played(loaded, j / bake.fps);
    const core = bake.positions.subarray(j * n3, (j + 1) * n3);
    for (let i = 0; i < n3; i += 3)
      worst = Math.max(worst, Math.hypot(cape[i] - core[i], cape[i + 1] - core[i + 1], cape[i + 2] - core[i + 2]));
  }
  return worst;
}

function capsuleError(loaded: LoadedGlb): number {
  let worst = 0;
  for (let j = 0; j < FRAMES; j++) {
    const capsules = played(loaded, j / bake.fps).capsules;
    for (let i = 0; i < capsules.length; i += 7) {
      for (const e of [i, i + 3]) {
        worst = Math.max(
          worst,
          Math.hypot(capsules[e] - posed[j][e], capsules[e + 1] - posed[j][e + 1], capsules[e + 2] - posed[j][e + 2]),
        );
      }
    }
  }
  return worst;
}

describe('a cape riding the walk', () => {
  it('bakes the rig and its pose at every frame', () => {
    const rig = bake.rig!;
    expect(rig).toBeDefined();
    expect(rig.joints.length).toBe(19);
    expect(rig.jointLocals.length).toBe(FRAMES * 10 * 19);
    expect(rig.posedCapsules.length).toBe(FRAMES * bake.bodyCapsules.length);
  });

  it('pulls every frame back to bind space: the core’s place before skinning, but for the push-out', () => {
    // B = M⁻¹·Y differs from U only where the push-out moved a vertex (and by rounding elsewhere).
    const bind = morphFrames(bake).positions;
    const n3 = bake.vertexCount * 3;
    let moved = 0;
    let largest = 0;
    for (let j = 0; j < FRAMES; j++) {
      for (let i = 0; i < n3; i += 3) {
        const o = j * n3 + i;
        const d = Math.hypot(bind[o] - unposed[j][i], bind[o + 1] - unposed[j][i + 1], bind[o + 2] - unposed[j][i + 2]);
        largest = Math.max(largest, d);
        if (d > 1e-5) moved++;
      }
    }
    console.log(
      `bind space vs the core's unposed positions: ${moved} of ${FRAMES * bake.vertexCount} vertex-frames moved > 1e-5 m, largest ${largest.toExponential(2)} m`,
    );
    expect(moved).toBeLessThan(0.05 * FRAMES * bake.vertexCount);
  });

  it('exact glb (float morphs): three.js plays the core’s positions and the posed body within 1e-4 m', async () => {
    const result = await encodeBake(bake, { format: 'glb', avatar: true, quantize: false });
    const report = await validateGlb(result.files[0].bytes);
    expect(report.issues.numErrors, JSON.stringify(report.issues.messages)).toBe(0);
    const loaded = await loadGlb(result.files[0].bytes);
    const cape = capeError(loaded);
    const capsules = capsuleError(loaded);
    console.log(
      `exact glb (floats): cape ${cape.toExponential(2)} m (reported max ${result.error.max.toExponential(2)}), capsules ${capsules.toExponential(2)} m`,
    );
    expect(cape).toBeLessThan(1e-4);
    expect(capsules).toBeLessThan(1e-4);
    expect(result.error.max).toBeLessThan(1e-4);
  });

  it('compact glb: three.js plays the core’s positions within its reported error, the posed body within 1e-4 m', async () => {
    const result = await encodeBake(bake, { format: 'compact', avatar: true });
    const report = await validateGlb(result.files[0].bytes);
    expect(report.issues.numErrors, JSON.stringify(report.issues.messages)).toBe(0);
    const loaded = await loadGlb(result.files[0].bytes);
    const cape = capeError(loaded);
    const capsules = capsuleError(loaded);
    console.log(
      `compact glb: K ${result.components}, cape max ${cape.toExponential(2)} m (reported RMS ${result.error.rms.toExponential(2)}, ` +
        `max ${result.error.max.toExponential(2)}, bound ${result.error.bound!.toExponential(2)}), capsules ${capsules.toExponential(2)} m`,
    );
    expect(result.error.rms).toBeLessThanOrEqual(result.error.bound!);
    // The reported max is measured in doubles; three.js adds float32 rounding of the targets it reads.
    expect(cape).toBeLessThan(result.error.max + 1e-6);
    expect(capsules).toBeLessThan(1e-4);
  });

  it('exact glb (quantised, the default): within 1e-4 m', async () => {
    const result = await encodeBake(bake, { format: 'glb', avatar: true });
    expect(result.quantized).toBe(true);
    const loaded = await loadGlb(result.files[0].bytes);
    const cape = capeError(loaded);
    console.log(`exact glb (16-bit): cape ${cape.toExponential(2)} m (reported max ${result.error.max.toExponential(2)})`);
    expect(cape).toBeLessThan(1e-4);
  });
});

describe('a rig that does not fit together', () => {
  /** The walking core with one of its rig's answers replaced. */
  function walking(override: Partial<FrameSource>): { source: FrameSource; dispose: () => void } {
    const billow = new Billow({ ...defaultParams(), clip: 'Walk', resolution: 1500 });
    const source: FrameSource = {
      vertexCount: billow.vertexCount,
      triangleCount: billow.triangleCount,
      seek: (f) => billow.seek(f),
      step: () => billow.step(),
      positions: () => billow.positions(),
      normals: () => billow.normals(),
      offsets: () => billow.offsets(),
      restPositions: () => billow.restPositions(),
      restNormals: () => billow.restNormals(),
      uvs: () => billow.uvs(),
      indices: () => billow.indices(),
      bodyCapsules: () => billow.bodyCapsules(),
      rig: () => billow.rig(),
      capeSkinJoints: () => billow.capeSkinJoints(),
      capeSkinWeights: () => billow.capeSkinWeights(),
      jointLocals: () => billow.jointLocals(),
      posedCapsules: () => billow.posedCapsules(),
      ...override,
    };
    return { source, dispose: () => billow.dispose() };
  }

  const cases: [string, (b: Billow) => Partial<FrameSource>, RegExp][] = [
    ['no rig', () => ({ rig: () => undefined }), /no rig/],
    [
      'a cycle of parents',
      (b) => ({
        rig: () => {
          const rig = b.rig()!;
          rig.joints[0].parent = rig.joints.length - 1;
          return rig;
        },
      }),
      /cycle/,
    ],
    ['a skin of the wrong length', (b) => ({ capeSkinWeights: () => b.capeSkinWeights().subarray(4) }), /skin has/],
    [
      'a NaN inverse bind matrix',
      (b) => ({ rig: () => ({ ...b.rig()!, inverseBinds: b.rig()!.inverseBinds.map((x, i) => (i === 5 ? NaN : x)) }) }),
      /inverse bind/,
    ],
    ['a pose of the wrong length', (b) => ({ jointLocals: () => b.jointLocals().subarray(10) }), /pose is/],
    [
      'a capsule on no joint',
      (b) => ({ rig: () => ({ ...b.rig()!, capsuleJoints: [99, ...b.rig()!.capsuleJoints.slice(1)] }) }),
      /capsule joints/,
    ],
  ];
  for (const [what, override, message] of cases) {
    it(`refuses ${what} with an ExportInputError`, () => {
      const billow = new Billow({ ...defaultParams(), clip: 'Walk', resolution: 1500 });
      const { source, dispose } = walking(override(billow));
      try {
        expect(() => bakeFrames(source, { frameCount: 2 })).toThrow(ExportInputError);
        expect(() => bakeFrames(source, { frameCount: 2 })).toThrow(message);
      } finally {
        dispose();
        billow.dispose();
      }
    });
  }
});

/** A Python with usd-core: BILLOW_USD_PYTHON, else the venv .ci/run makes. */
const USD_VENV = join(homedir(), '.cache', 'billow', 'usd-26.11', 'bin', 'python');
const USD_PYTHON = process.env.BILLOW_USD_PYTHON ?? (existsSync(USD_VENV) ? USD_VENV : undefined);
/** A Python with Blender's module: BILLOW_BPY_PYTHON, else the venv docs/export.md describes. */
const BPY_PYTHON = process.env.BILLOW_BPY_PYTHON ?? (existsSync('/tmp/bpyenv/bin/python') ? '/tmp/bpyenv/bin/python' : undefined);
const run = promisify(execFile);
const root = resolve(import.meta.dirname, '../..');

describe.runIf(USD_PYTHON !== undefined)('USD of the walk (needs usd-core: BILLOW_USD_PYTHON or ~/.cache/billow/usd-26.11)', () => {
  let dir: string;
  let file: string;
  beforeAll(async () => {
    dir = await mkdtemp(join(tmpdir(), 'billow-rig-usd-'));
    file = join(dir, 'walk.usda');
    const result = await encodeBake(bake, { format: 'usd', avatar: true });
    await writeFile(file, result.files[0].bytes);
  });
  afterAll(() => rm(dir, { recursive: true, force: true }));

  interface UsdReport {
    errors: unknown[];
    cape: { compared: { time: number; points: number }[]; point_times: number[]; extent_error: number };
  }
  async function usdCheck(expected: unknown): Promise<UsdReport> {
    const path = `${file}.${Math.random().toString(36).slice(2)}.json`;
    await writeFile(path, JSON.stringify(expected));
    const { stdout } = await run(USD_PYTHON!, ['scripts/usd-check.py', file, '--expected', path], { cwd: root, maxBuffer: 64 * 2 ** 20 });
    return JSON.parse(stdout.trim().split('\n').at(-1)!) as UsdReport;
  }

  it('passes the validators; the cape’s points are the core’s and the avatar’s follow the posed body at every time code', async () => {
    const times = [0, 5, FRAMES - 1];
    const n3 = bake.vertexCount * 3;
    const cape = await usdCheck({
      prim: '/Billow/Cape',
      samples: times.map((t) => ({ time: t, points: [...bake.positions.subarray(t * n3, (t + 1) * n3)] })),
    });
    expect(cape.errors).toEqual([]);
    for (const row of cape.cape.compared) expect(row.points).toBe(0);
    const avatar = await usdCheck({
      prim: '/Billow/Avatar',
      samples: times.map((t) => ({ time: t, points: [...capsuleMesh(posed[t]).positions] })),
    });
    expect(avatar.errors).toEqual([]);
    expect(avatar.cape.point_times).toEqual(Array.from({ length: FRAMES }, (_, t) => t));
    expect(avatar.cape.extent_error).toBe(0);
    for (const row of avatar.cape.compared) expect(row.points).toBe(0);
    // The avatar moves: its first and a later sample differ by centimetres.
    expect(maxDistance(capsuleMesh(posed[0]).positions, capsuleMesh(posed[6]).positions)).toBeGreaterThan(0.01);
  });
});

describe.runIf(BPY_PYTHON !== undefined)('Blender 4.5 opens the walking glb (needs bpy: BILLOW_BPY_PYTHON or /tmp/bpyenv)', () => {
  it('brings in the armature with its action, and plays the cape where the core has it', async () => {
    const dir = await mkdtemp(join(tmpdir(), 'billow-rig-blender-'));
    try {
      const file = join(dir, 'walk.glb');
      const result = await encodeBake(bake, { format: 'glb', avatar: true });
      await writeFile(file, result.files[0].bytes);
      const frame = 7;
      const vertex = bake.vertexCount - 1;
      const { stdout } = await run(
        BPY_PYTHON!,
        ['scripts/blender-check.py', '--glb', file, '--frame', String(frame), '--vertex', String(vertex), '--fps', String(bake.fps)],
        {
          cwd: root,
          maxBuffer: 16 * 2 ** 20,
        },
      );
      const report = JSON.parse(stdout.trim().split('\n').at(-1)!) as {
        glb: {
          armatures: { bones: number; action: string | null; frame_range: number[] | null }[];
          shape_keys: number;
          action: string | null;
          sample: { position: number[] };
        };
      };
      const glb = report.glb;
      console.log(
        `Blender: ${JSON.stringify(glb.armatures)}, ${glb.shape_keys} shape keys, action ${glb.action}, vertex ${vertex} at frame ${frame}: ${JSON.stringify(glb.sample.position)}`,
      );
      expect(glb.armatures.length).toBe(1);
      expect(glb.armatures[0].bones).toBe(19);
      expect(glb.armatures[0].action).not.toBeNull();
      expect(glb.armatures[0].frame_range).toEqual([0, FRAMES - 1]);
      expect(glb.shape_keys).toBe(FRAMES);
      const core = bake.positions.subarray((frame * bake.vertexCount + vertex) * 3, (frame * bake.vertexCount + vertex) * 3 + 3);
      const error = Math.hypot(...glb.sample.position.map((x, c) => x - core[c]));
      console.log(`Blender vs core at frame ${frame}, vertex ${vertex}: ${error.toExponential(2)} m`);
      expect(error).toBeLessThan(1e-4);
    } finally {
      await rm(dir, { recursive: true, force: true });
    }
  });
});
