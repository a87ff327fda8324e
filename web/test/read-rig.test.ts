// The rig reader (read-rig.ts) and the core's Rig on the test avatar (fixtures/make-rig.ts),
// measured against three.js's GLTFLoader and AnimationMixer playing the same glb: the reader we did
// not write. Then hostile files, each refused naming what is wrong.
import { beforeAll, describe, expect, it } from 'vitest';
import { AnimationMixer, LoopOnce, LoopRepeat, Matrix4, type Object3D, SkinnedMesh, Vector3 } from 'three';
import type { AnimationClip } from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { BillowError, Rig } from '../src/core/billow';
import { ImportError, type ImportedMesh } from '../src/import/imported-mesh';
import { readGltf, readGltfDocument } from '../src/import/read-gltf';
import { type ImportedRig, readRig } from '../src/import/read-rig';
import { validateGlb } from './export-helpers';
import { IDLE_DURATION, makeRigDocument, makeRigGlb, RIG_JOINTS, WALK_DURATION, writeGlb } from './fixtures/make-rig';
import { loadTestCore } from './load-core';

/** Within this of three.js: f32 skinning matrices and vertices against three's f64 (docs/model.md §20). */
const TOLERANCE = 1e-5;

function rigOf(rig: ImportedRig, looping: (name: string) => boolean = () => true): Rig {
  return new Rig(
    rig,
    rig.clips.map((c) => ({ name: c.name, channels: c.channels, looping: looping(c.name) })),
    { joints: rig.skinJoints, weights: rig.skinWeights },
  );
}

function meshNamed(meshes: ImportedMesh[], name: string): ImportedMesh {
  const mesh = meshes.find((m) => m.name === name);
  if (!mesh) throw new Error(`no mesh ${name}`);
  return mesh;
}

interface ThreeScene {
  scene: Object3D;
  animations: AnimationClip[];
  body: SkinnedMesh;
}

function loadThree(bytes: Uint8Array): Promise<ThreeScene> {
  const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength) as ArrayBuffer;
  return new Promise((resolve, reject) => {
    new GLTFLoader().parse(
      buffer,
      '',
      (gltf) => {
        const body: Object3D | undefined = gltf.scene.getObjectByName('Body');
        if (!(body instanceof SkinnedMesh)) return reject(new Error('three.js made no SkinnedMesh "Body"'));
        resolve({ scene: gltf.scene, animations: gltf.animations, body: body as SkinnedMesh });
      },
      reject,
    );
  });
}

let bytes: Uint8Array;
let meshes: ImportedMesh[];
let three: ThreeScene;

beforeAll(async () => {
  loadTestCore();
  bytes = await makeRigGlb();
  meshes = await readGltf(bytes, 'rig.glb');
  three = await loadThree(bytes);
});

describe('the rig fixture', () => {
  it('passes the Khronos glTF-Validator with no errors', async () => {
    const report = await validateGlb(bytes);
    expect(report.issues.messages.filter((m) => m.severity === 0)).toEqual([]);
  });
});

describe('readRig on the fixture', () => {
  it('reads the skin joints in order with their parents, then the Armature as an extra root', () => {
    const rig = meshNamed(meshes, 'Body').rig!;
    expect(rig.names).toEqual([...RIG_JOINTS.map((j) => j.name), 'Armature']);
    expect(rig.skinJointCount).toBe(RIG_JOINTS.length);
    const armature = RIG_JOINTS.length;
    const expected = RIG_JOINTS.map((j) => (j.parent === '' ? armature : RIG_JOINTS.findIndex((p) => p.name === j.parent)));
    expect(Array.from(rig.parents)).toEqual([...expected, -1]);
    // The Armature's identity inverse bind matrix, its 0.01 scale kept in its rest scale.
    expect(Array.from(rig.inverseBinds.subarray(16 * armature))).toEqual([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]);
    expect(Array.from(rig.scales.subarray(3 * armature))).toEqual([0.01, 0.01, 0.01].map(Math.fround));
  });

  it('reads both clips with their durations, the joint channels only, and says what it left out', () => {
    const rig = meshNamed(meshes, 'Body').rig!;
    expect(rig.clips.map((c) => [c.name, c.duration])).toEqual([
      ['Walk', WALK_DURATION],
      ['Idle', IDLE_DURATION],
    ]);
    const walk = rig.clips[0];
    // 8 channels in the file, one on "Cape (still)", not a joint.
    expect(walk.channels.map((c) => c.interpolation).sort()).toEqual([
      'CUBICSPLINE',
      'LINEAR',
      'LINEAR',
      'LINEAR',
      'LINEAR',
      'LINEAR',
      'STEP',
    ]);
    expect(rig.notes).toEqual([expect.stringMatching(/animation 0 \("Walk"\): 1 channel\(s\) on nodes that are not joints/)]);
    const rigs = new Rig(rig, rig.clips);
    expect([rigs.clipCount, rigs.clipName(0), rigs.clipDuration(0), rigs.clipName(1), rigs.clipDuration(1)]).toEqual([
      2,
      'Walk',
      WALK_DURATION,
      'Idle',
      IDLE_DURATION,
    ]);
    rigs.dispose();
  });

  it('reads each skin vertex with at most four influences whose weights sum to 1 (float and quantised)', () => {
    for (const name of ['Body', 'Cape']) {
      const mesh = meshNamed(meshes, name);
      const rig = mesh.rig!;
      const n = mesh.positions.length / 3;
      expect(rig.skinWeights.length).toBe(4 * n);
      for (let v = 0; v < n; v++) {
        const w = rig.skinWeights.subarray(4 * v, 4 * v + 4);
        // f32 weights divided by their sum: within a few ulps of 1.
        expect(Math.abs(w.reduce((a, b) => a + b, 0) - 1)).toBeLessThan(1e-6);
      }
    }
    const still = meshNamed(meshes, 'Cape (still)');
    expect([still.skinned, still.rig, still.rigProblem]).toEqual([false, undefined, undefined]);
  });

  it('reads a skin shared by two meshes once: their rigs share its skeleton and clips, each has its own weights', () => {
    const body = meshNamed(meshes, 'Body').rig!;
    const cape = meshNamed(meshes, 'Cape').rig!;
    expect(cape.clips).toBe(body.clips);
    expect(cape.inverseBinds).toBe(body.inverseBinds);
    expect(cape.skinWeights).not.toBe(body.skinWeights);
    expect(cape.skinWeights.length).toBe((4 * meshNamed(meshes, 'Cape').positions.length) / 3);
  });

  it('survives the import worker: the rig is structured-clone-able', () => {
    const rig = meshNamed(meshes, 'Body').rig!;
    expect(structuredClone(rig)).toEqual(rig);
  });
});

/** The three.js pose of `clip` at `time`: a fresh action each time, so each sample stands alone. */
function poseThree(mixer: AnimationMixer, clip: AnimationClip, time: number, looping: boolean): void {
  mixer.stopAllAction();
  const action = mixer.clipAction(clip);
  action.reset();
  action.setLoop(looping ? LoopRepeat : LoopOnce, Infinity);
  action.clampWhenFinished = true;
  action.play();
  mixer.setTime(time);
  three.scene.updateMatrixWorld(true);
}

const SAMPLES: Record<string, { looping: boolean; times: number[] }> = {
  // 0, between keys, at keys, the duration, and past it (looping).
  Walk: { looping: true, times: [0, 0.1, 0.25, 0.33, 0.5, 0.62, 0.75, 0.9, 1, 1.37, 2.25, 3.1] },
  // Not looping: past the duration holds the last keys (three's LoopOnce, clamped).
  Idle: { looping: false, times: [0, 0.2, 0.35, 0.7, 1, 1.2, 1.5, 1.9, 2, 2.5, 3, 7] },
};

describe('the core against three.js', () => {
  it('gives every joint the skinning matrix and global three.js gives, and the body its vertices', () => {
    const mesh = meshNamed(meshes, 'Body');
    const rig = mesh.rig!;
    const core = rigOf(rig, (name) => SAMPLES[name].looping);
    const mixer = new AnimationMixer(three.scene);
    const bones = three.body.skeleton.bones;
    const armature = three.scene.getObjectByName('Armature')!;
    const worst = { matrix: 0, global: 0, vertex: 0 };
    const m = new Matrix4();
    const v = new Vector3();
    rig.clips.forEach((clip, c) => {
      const threeClip = three.animations.find((a) => a.name === clip.name)!;
      expect(threeClip.duration).toBe(clip.duration);
      for (const t of SAMPLES[clip.name].times) {
        poseThree(mixer, threeClip, t, SAMPLES[clip.name].looping);
        const skinning = core.skinningMatrices(c, t);
        const globals = core.globals(c, t);
        bones.forEach((bone, j) => {
          m.multiplyMatrices(bone.matrixWorld, three.body.skeleton.boneInverses[j]);
          m.elements.forEach((e, k) => (worst.matrix = Math.max(worst.matrix, Math.abs(e - skinning[16 * j + k]))));
          bone.matrixWorld.elements.forEach((e, k) => (worst.global = Math.max(worst.global, Math.abs(e - globals[16 * j + k]))));
        });
        const a = rig.skinJointCount;
        armature.matrixWorld.elements.forEach((e, k) => (worst.global = Math.max(worst.global, Math.abs(e - globals[16 * a + k]))));
        const skinned = core.skin(c, t, mesh.positions, mesh.normals!);
        for (let i = 0; i < mesh.positions.length / 3; i++) {
          three.body.getVertexPosition(i, v);
          worst.vertex = Math.max(worst.vertex, Math.abs(v.x - skinned.positions[3 * i]), Math.abs(v.y - skinned.positions[3 * i + 1]));
          worst.vertex = Math.max(worst.vertex, Math.abs(v.z - skinned.positions[3 * i + 2]));
        }
      }
    });
    core.dispose();
    console.info(
      `rig vs three.js: skinning matrices ${worst.matrix.toExponential(2)}, globals ${worst.global.toExponential(2)}, vertices ${worst.vertex.toExponential(2)} m`,
    );
    expect(worst.matrix).toBeLessThan(TOLERANCE);
    expect(worst.global).toBeLessThan(TOLERANCE);
    expect(worst.vertex).toBeLessThan(TOLERANCE);
  });

  it('moves the body: the walk is not the rest pose (the comparison above measures motion)', () => {
    const mesh = meshNamed(meshes, 'Body');
    const core = rigOf(mesh.rig!);
    const rest = core.skin(-1, 0, mesh.positions).positions;
    const walking = core.skin(0, 0.62, mesh.positions).positions;
    core.dispose();
    let moved = 0;
    for (let i = 0; i < rest.length; i++) moved = Math.max(moved, Math.abs(rest[i] - walking[i]));
    // The hips alone go 0.25 m forward by 0.62 s.
    expect(moved).toBeGreaterThan(0.2);
    // At rest every skinning matrix is the identity: skinning gives back the mesh (f32 products).
    for (let i = 0; i < rest.length; i++) expect(Math.abs(rest[i] - mesh.positions[i])).toBeLessThan(1e-5);
  });

  it('loops the walk: the pose at t and t + duration is the same, bit for bit', () => {
    const core = rigOf(meshNamed(meshes, 'Body').rig!);
    for (const t of [0, 0.1, 0.37, 0.8].map(Math.fround)) {
      expect(core.skinningMatrices(0, t + WALK_DURATION)).toEqual(core.skinningMatrices(0, t));
      expect(core.globals(0, t + 3 * WALK_DURATION)).toEqual(core.globals(0, t));
    }
    core.dispose();
  });
});

/** The fixture's glb with `edit` applied to its document first. */
async function broken(edit: (doc: ReturnType<typeof makeRigDocument>) => void): Promise<Uint8Array> {
  const doc = makeRigDocument();
  edit(doc);
  return writeGlb(doc);
}

/** The Body's rig as readRig reads it from `glb` (throwing what it throws). */
async function readBodyRig(glb: Uint8Array): Promise<ImportedRig> {
  const doc = await readGltfDocument(glb, 'bad.glb');
  const node = doc
    .getRoot()
    .listNodes()
    .find((n) => n.getName() === 'Body')!;
  return readRig(doc, node, node.getSkin()!, node.getMesh()!.listPrimitives()[0], 'bad.glb');
}

/** What `call` threw (it must throw). */
function thrown(call: () => unknown): unknown {
  try {
    call();
  } catch (error) {
    return error;
  }
  throw new Error('it did not throw');
}

describe('hostile files', () => {
  const node = (doc: ReturnType<typeof makeRigDocument>, name: string) =>
    doc
      .getRoot()
      .listNodes()
      .find((n) => n.getName() === name)!;
  const cases: { what: string; edit: (doc: ReturnType<typeof makeRigDocument>) => void; message: RegExp }[] = [
    {
      what: 'a joint cycle',
      edit: (doc) => node(doc, 'Spine').addChild(node(doc, 'Hips')),
      message: /bad\.glb: skin 0's joint 0 \("Hips"\) is its own ancestor: the node parents form a cycle/,
    },
    {
      what: 'NaN in an inverse bind matrix',
      edit: (doc) => {
        doc.getRoot().listSkins()[0].getInverseBindMatrices()!.getArray()![16 * 6 + 5] = Number.NaN;
      },
      message: /bad\.glb: skin 0's inverse bind matrix 6 \(of joint 6 \("LeftArm"\)\) has a NaN or infinite entry/,
    },
    {
      what: "a channel whose output count does not match its input's",
      edit: (doc) => {
        const output = doc.getRoot().listAnimations()[0].listChannels()[0].getSampler()!.getOutput()!;
        output.setArray(output.getArray()!.slice(0, 12));
      },
      message:
        /bad\.glb: animation 0 \("Walk"\) channel 0 \(joint 0 \("Hips"\) translation\) has 5 times but 4 values \(LINEAR: 1 per time\)/,
    },
    {
      what: 'more joints than the core takes',
      edit: (doc) => {
        const skin = doc.getRoot().listSkins()[0];
        const hips = node(doc, 'Hips');
        for (let k = 0; k < 250; k++) {
          const extra = doc.createNode(`Extra${k}`);
          hips.addChild(extra);
          skin.addJoint(extra);
        }
        const ibm = skin.getInverseBindMatrices()!;
        const more = new Float32Array(16 * skin.listJoints().length);
        more.set(ibm.getArray()!);
        for (let k = RIG_JOINTS.length; k < skin.listJoints().length; k++)
          more.set([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1], 16 * k);
        ibm.setArray(more);
      },
      message: /bad\.glb: skin 0 has 266 joints with their ancestors \(265 its own\); at most 256 are animated/,
    },
    {
      what: 'a negative weight',
      edit: (doc) => {
        const weights = node(doc, 'Body').getMesh()!.listPrimitives()[0].getAttribute('WEIGHTS_0')!;
        weights.getArray()![4 * 3 + 1] = -0.25;
      },
      message: /bad\.glb: the skin weights of "Body": vertex 3 has a weight -0\.25 \(NaN, infinite or negative\)/,
    },
  ];

  for (const { what, edit, message } of cases) {
    it(`refuses ${what} with an ImportError naming it, and the mesh still imports without a rig`, async () => {
      const glb = await broken(edit);
      const error = await readBodyRig(glb).then(
        () => null,
        (e: unknown) => e,
      );
      expect(error).toBeInstanceOf(ImportError);
      expect((error as ImportError).message).toMatch(message);
      const body = meshNamed(await readGltf(glb, 'bad.glb'), 'Body');
      expect([body.skinned, body.rig, body.rigProblem]).toEqual([true, undefined, (error as ImportError).message]);
    });
  }

  // The same faults handed to the core directly (past the reader): each a BillowError naming it.
  const rig = (): ImportedRig => structuredClone(meshNamed(meshes, 'Body').rig!);
  const coreCases: { what: string; make: () => ConstructorParameters<typeof Rig>; field: string; message: RegExp }[] = [
    {
      what: 'a joint cycle',
      make: () => {
        const r = rig();
        r.parents[0] = 1; // Hips under Spine, Spine under Hips
        return [r, []];
      },
      field: 'skeleton',
      message: /^joint 0 \("Hips"\): it is its own ancestor/,
    },
    {
      what: 'NaN in an inverse bind matrix',
      make: () => {
        const r = rig();
        r.inverseBinds[16 * 6 + 5] = Number.NaN;
        return [r, []];
      },
      field: 'skeleton',
      message: /^inverse bind matrix 6 is NaN or infinite/,
    },
    {
      what: 'a channel whose values do not match its keys',
      make: () => {
        const r = rig();
        const channel = r.clips[0].channels[0];
        return [r, [{ name: 'Walk', channels: [{ ...channel, values: channel.values.slice(0, 12) }] }]];
      },
      field: 'clips[0]',
      message: /^clips\[0\] \("Walk"\): channel values: length 12, expected 15/,
    },
    {
      what: 'more joints than the core takes',
      make: () => {
        const n = 300;
        return [
          {
            names: Array.from({ length: n }, (_, k) => `j${k}`),
            parents: Int32Array.from({ length: n }, (_, k) => k - 1),
            translations: new Float32Array(3 * n),
            rotations: Float32Array.from({ length: 4 * n }, (_, k) => (k % 4 === 3 ? 1 : 0)),
            scales: new Float32Array(3 * n).fill(1),
            inverseBinds: new Float32Array(0),
          },
          [],
        ];
      },
      field: 'skeleton',
      message: /^skeleton: 300 joints, more than the 256 allowed/,
    },
    {
      what: 'a negative weight',
      make: () => {
        const r = rig();
        r.skinWeights[4 * 3 + 1] = -0.25;
        return [r, [], { joints: r.skinJoints, weights: r.skinWeights }];
      },
      field: 'skin',
      message: /^skin vertex 3: a weight is NaN, infinite or negative/,
    },
  ];
  for (const { what, make, field, message } of coreCases) {
    it(`the core refuses ${what} with a BillowError (field ${field})`, () => {
      const args = make();
      const error = thrown(() => new Rig(...args));
      expect(error).toBeInstanceOf(BillowError);
      expect([(error as BillowError).field, (error as BillowError).message]).toEqual([field, expect.stringMatching(message)]);
    });
  }

  it('refuses a clip index the rig does not have, naming how many it has', () => {
    const core = rigOf(meshNamed(meshes, 'Body').rig!);
    const error = thrown(() => core.skinningMatrices(5, 0));
    core.dispose();
    expect(error).toBeInstanceOf(BillowError);
    expect((error as BillowError).message).toBe('clip 5: the rig has 2 clips (−1 for the rest pose)');
  });
});
