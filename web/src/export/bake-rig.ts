import { Matrix4, Quaternion, Vector3 } from 'three';
import { ExportInputError } from './types.js';
import type { BakeRig, FrameSource, RigJointDescription } from './types.js';

/** Numbers a joint's local transform takes in a frame's locals: translation xyz, rotation xyzw, scale xyz. */
export const LOCAL_STRIDE = 10;

/** Most joints a rig may have (the core's limit, and what 8-bit JOINTS_0 indices reach). */
const MAX_JOINTS = 256;

/** The rig without its per-frame pose: what the bake reads once, before the first frame. */
export type RigAtRest = Omit<BakeRig, 'jointLocals' | 'posedCapsules'>;

/**
 * The rig of a source whose scene plays a clip at the frame shown (its joints' locals are not
 * empty), checked to fit together with the cape of `vertexCount` vertices and the body of
 * `capsuleCount` capsules; undefined while the character stands. A rig that does not fit is an
 * {@link ExportInputError} naming what is wrong.
 */
export function readRigAtRest(source: FrameSource, vertexCount: number, capsuleCount: number): RigAtRest | undefined {
  const locals = source.jointLocals?.() ?? new Float64Array(0);
  if (locals.length === 0) return undefined;
  const rig = source.rig?.();
  if (!rig) throw rigError('the scene plays a clip, but the body has no rig');
  const joints = rig.joints;
  const J = Array.isArray(joints) ? joints.length : 0;
  if (J < 1 || J > MAX_JOINTS) throw rigError(`it has ${J} joints (1 to ${MAX_JOINTS})`);
  joints.forEach((joint, j) => checkJoint(joint, j, J));
  parentsFirst(joints);
  const inverseBinds = Float64Array.from(rig.inverseBinds ?? []);
  if (inverseBinds.length !== 16 * J || !inverseBinds.every(Number.isFinite)) {
    throw rigError(`its inverse bind matrices are ${inverseBinds.length} numbers, not 16 finite ones for each of ${J} joints`);
  }
  const capsuleJoints = Uint16Array.from(rig.capsuleJoints ?? [], (j) => (Number.isInteger(j) && j >= 0 && j < J ? j : MAX_JOINTS));
  if (capsuleJoints.length !== capsuleCount || capsuleJoints.some((j) => j >= J)) {
    throw rigError(`its ${capsuleJoints.length} capsule joints do not name a joint for each of the body's ${capsuleCount} capsules`);
  }
  const skinJoints = source.capeSkinJoints?.() ?? new Uint16Array(0);
  const skinWeights = source.capeSkinWeights?.() ?? new Float32Array(0);
  if (skinJoints.length !== 4 * vertexCount || skinWeights.length !== 4 * vertexCount) {
    throw rigError(`the cape's skin has ${skinJoints.length / 4} vertices, the cape ${vertexCount}`);
  }
  for (let v = 0; v < vertexCount; v++) {
    let sum = 0;
    for (let i = 4 * v; i < 4 * v + 4; i++) {
      const w = skinWeights[i];
      if (!(w >= 0) || !Number.isFinite(w) || skinJoints[i] >= J)
        throw rigError(`the cape's skin at vertex ${v} is not four weights ≥ 0 on its joints`);
      sum += w;
    }
    if (Math.abs(sum - 1) > 1e-3) throw rigError(`the cape's skin weights at vertex ${v} sum to ${sum}, not 1`);
  }
  return {
    joints: joints.map((j) => ({ ...j, translation: [...j.translation], rotation: [...j.rotation], scale: [...j.scale] })),
    inverseBinds,
    capsuleJoints,
    skinJoints: skinJoints.slice(),
    skinWeights: skinWeights.slice(),
  };
}

/**
 * Checks a frame's pose against the rig (`locals`: 10 a joint, `posed`: the body's capsules);
 * `frame` names the bake's frame in the message.
 */
export function checkPose(rig: RigAtRest, locals: Float64Array, posed: Float32Array, capsuleCount: number, frame: number): void {
  const J = rig.joints.length;
  if (locals.length !== LOCAL_STRIDE * J || !locals.every(Number.isFinite)) {
    throw rigError(`at frame ${frame} its pose is ${locals.length} numbers, not ${LOCAL_STRIDE} finite ones for each of ${J} joints`);
  }
  if (posed.length !== 7 * capsuleCount || !posed.every(Number.isFinite)) {
    throw rigError(`at frame ${frame} the posed body has ${posed.length / 7} capsules, the body ${capsuleCount}`);
  }
}

function checkJoint(joint: RigJointDescription, j: number, J: number): void {
  const finite = (a: unknown, length: number) => Array.isArray(a) && a.length === length && a.every((x) => Number.isFinite(x));
  if (typeof joint?.name !== 'string') throw rigError(`joint ${j} has no name`);
  if (!Number.isInteger(joint.parent) || joint.parent < -1 || joint.parent >= J || joint.parent === j) {
    throw rigError(`joint ${j} (${joint.name}) has parent ${joint.parent}, not a joint of the ${J}`);
  }
  if (!finite(joint.translation, 3) || !finite(joint.rotation, 4) || !finite(joint.scale, 3)) {
    throw rigError(`joint ${j} (${joint.name}) has no finite rest translation, rotation and scale`);
  }
}

function rigError(what: string): ExportInputError {
  return new ExportInputError(`the character's rig cannot be exported: ${what}`);
}

/** The joints' indices with every parent before its children; a cycle is an {@link ExportInputError}. */
export function parentsFirst(joints: readonly RigJointDescription[]): number[] {
  const J = joints.length;
  const depth = new Int32Array(J).fill(-1);
  const depthOf = (j: number): number => {
    let steps = 0;
    let k = j;
    while (k >= 0 && depth[k] < 0) {
      if (++steps > J) throw rigError(`its joints' parents make a cycle through joint ${j} (${joints[j].name})`);
      k = joints[k].parent;
    }
    return (k < 0 ? -1 : depth[k]) + steps;
  };
  for (let j = 0; j < J; j++) {
    const d = depthOf(j);
    // Fill in the chain from j up to the first joint of known depth.
    for (let k = j, e = d; k >= 0 && depth[k] < 0; k = joints[k].parent, e--) depth[k] = e;
  }
  return Array.from({ length: J }, (_, j) => j).sort((a, b) => depth[a] - depth[b] || a - b);
}

/** The rest locals of the joints in the layout of a frame's locals (10 a joint). */
export function restLocals(joints: readonly RigJointDescription[]): Float64Array {
  const out = new Float64Array(LOCAL_STRIDE * joints.length);
  joints.forEach((j, i) => out.set([...j.translation, ...j.rotation, ...j.scale], i * LOCAL_STRIDE));
  return out;
}

/**
 * The joints' global matrices for one set of locals (10 a joint), composed as three.js composes a
 * node's: G_j = G_parent · T·R·S in doubles, roots under the identity. `order` is {@link parentsFirst}'s.
 */
export function jointGlobals(joints: readonly RigJointDescription[], order: readonly number[], locals: ArrayLike<number>): Matrix4[] {
  const out = joints.map(() => new Matrix4());
  const t = new Vector3();
  const r = new Quaternion();
  const s = new Vector3();
  for (const j of order) {
    const o = j * LOCAL_STRIDE;
    t.set(locals[o], locals[o + 1], locals[o + 2]);
    r.set(locals[o + 3], locals[o + 4], locals[o + 5], locals[o + 6]);
    s.set(locals[o + 7], locals[o + 8], locals[o + 9]);
    out[j].compose(t, r, s);
    const parent = joints[j].parent;
    if (parent >= 0) out[j].premultiply(out[parent]);
  }
  return out;
}
