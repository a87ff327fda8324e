// A skinned mesh's rig from a glTF document: its skeleton, the file's animations as clips on it,
// and the mesh's skin weights, as plain arrays the core's RigHandle takes (core-rs/wasm/API.md,
// docs/model.md §20). The result is structured-clone-able, so it crosses the import worker.
//
// The rig's joints are the skin's joints, in the skin's order (the order JOINTS_0 indexes), then
// every ancestor node of theirs that is not a joint (Blender's "Armature", often scaled 0.01 and
// rotated; a node between two joints), appended as joints with identity inverse bind matrices. So
// each joint's parent is its node's parent, and the globals the core composes are the nodes' world
// matrices as three.js computes them (a scene at the root has the identity). Channels on those
// ancestors are kept too (three.js plays them); channels on other nodes, and `weights` channels,
// are left out and said so in `notes`.
import type { Accessor, Animation, AnimationChannel, Document, Node, Primitive, Skin } from '@gltf-transform/core';
import { ImportError } from './imported-mesh';

/** The most joints a rig may have: the core's limit (billow-core's skeleton::MAX_JOINTS). */
export const MAX_RIG_JOINTS = 256;

/** Which property of a joint a channel animates (glTF's target path). */
export type RigPath = 'translation' | 'rotation' | 'scale';

/** How a channel's value runs between keys (glTF's sampler interpolation). */
export type RigInterpolation = 'LINEAR' | 'STEP' | 'CUBICSPLINE';

/** One channel of a clip: a joint's translation, rotation or scale over time. */
export interface RigChannel {
  /** The joint, an index into ImportedRig.names. */
  joint: number;
  path: RigPath;
  interpolation: RigInterpolation;
  /** Key times, seconds. */
  times: Float32Array;
  /** 3 (translation, scale) or 4 (rotation, xyzw) values per key; CUBICSPLINE three times as many (in-tangent, value, out-tangent). */
  values: Float32Array;
}

/** One of the file's animations, restricted to the channels that target the rig's joints. */
export interface RigClip {
  /** The animation's name in the file, or "animation i" when it has none. */
  name: string;
  /** Its last key's time over the kept channels, seconds (what the core's clipDuration gives). */
  duration: number;
  channels: RigChannel[];
}

/** A skinned mesh's rig: skeleton, clips and skin, as flat arrays (see the file's head). */
export interface ImportedRig {
  /** Each joint's node name ("" when it has none). */
  names: string[];
  /** Each joint's parent joint, −1 for a root. */
  parents: Int32Array;
  /** Rest translations, xyz per joint (the node's, in its parent's units). */
  translations: Float32Array;
  /** Rest rotations, xyzw per joint. */
  rotations: Float32Array;
  /** Rest scales, xyz per joint. */
  scales: Float32Array;
  /** Inverse bind matrices, 16 column-major per joint (identity where the file has none, and for the ancestors). */
  inverseBinds: Float32Array;
  /** How many of the joints are the skin's own (the first ones); the rest are their ancestors. */
  skinJointCount: number;
  clips: RigClip[];
  /** JOINTS_0 per vertex of the mesh (4 each), in the mesh's vertex order. */
  skinJoints: Uint32Array;
  /** WEIGHTS_0 per vertex (4 each), dequantised, each vertex's summing to 1. */
  skinWeights: Float32Array;
  /** What was left out or assumed, for people (ignored channels, extra influences). */
  notes: string[];
}

/** An accessor's elements as floats (normalized components decoded). */
function accessorFloats(accessor: Accessor): Float32Array {
  const count = accessor.getCount();
  const size = accessor.getElementSize();
  const array = accessor.getArray();
  if (array instanceof Float32Array && array.length === count * size) return array.slice();
  const out = new Float32Array(count * size);
  const element: number[] = [];
  for (let i = 0; i < count; i++) {
    accessor.getElement(i, element);
    for (let c = 0; c < size; c++) out[i * size + c] = element[c] ?? 0;
  }
  return out;
}

/** `joint 7 ("LeftArm")`, or `joint 7` for an unnamed one. */
function jointLabel(k: number, node: Node): string {
  const name = node.getName();
  return name === '' ? `joint ${k}` : `joint ${k} (${JSON.stringify(name)})`;
}

/**
 * The rig of `primitive` (of mesh node `meshNode`, skinned by `skin`) in `document`. Throws
 * ImportError naming the file part when the skin, an animation or the weights cannot be a rig.
 */
/** What a rig holds that comes from its skin alone (every field but the mesh's own weights). */
export type RigSkeleton = Omit<ImportedRig, 'skinJoints' | 'skinWeights'>;

/**
 * The rig of a skinned mesh: its skin's skeleton and clips, and the primitive's weights. A file's
 * meshes of one skin share its skeleton: pass the same `skeletons` map for all of them and it is
 * read once (a refusal too), its arrays shared by their rigs.
 */
export function readRig(
  document: Document,
  meshNode: Node,
  skin: Skin,
  primitive: Primitive,
  fileName: string,
  skeletons: Map<Skin, RigSkeleton | ImportError> = new Map(),
): ImportedRig {
  let skeleton = skeletons.get(skin);
  if (skeleton === undefined) {
    try {
      skeleton = readSkeleton(document, skin, fileName);
    } catch (error) {
      if (!(error instanceof ImportError)) throw error;
      skeleton = error;
    }
    skeletons.set(skin, skeleton);
  }
  if (skeleton instanceof ImportError) throw skeleton;
  const notes = [...skeleton.notes];
  const weights = readWeights(primitive, meshNode, skeleton.skinJointCount, fileName, notes);
  return { ...skeleton, skinJoints: weights.joints, skinWeights: weights.weights, notes };
}

/** A skin's joints (with their ancestors that are not joints) and the file's clips on them. */
function readSkeleton(document: Document, skin: Skin, fileName: string): RigSkeleton {
  const root = document.getRoot();
  const skinName = `${fileName}: skin ${root.listSkins().indexOf(skin)}`;
  const skinJoints = skin.listJoints();
  if (skinJoints.length === 0) throw new ImportError(`${skinName} has no joints.`);
  const notes: string[] = [];

  // The joints, then their ancestors that are not joints (a cycle in the node parents is refused).
  const nodes: Node[] = [...skinJoints];
  const index = new Map<Node, number>();
  skinJoints.forEach((node, k) => {
    if (index.has(node)) throw new ImportError(`${skinName} lists the node ${jointLabel(k, node)} twice.`);
    index.set(node, k);
  });
  for (let k = 0; k < skinJoints.length; k++) {
    const seen = new Set<Node>([skinJoints[k]]);
    for (let up = skinJoints[k].getParentNode(); up !== null && !index.has(up); up = up.getParentNode()) {
      if (seen.has(up)) break;
      seen.add(up);
      index.set(up, nodes.length);
      nodes.push(up);
    }
  }
  if (nodes.length > MAX_RIG_JOINTS) {
    throw new ImportError(
      `${skinName} has ${nodes.length} joints with their ancestors (${skinJoints.length} its own); at most ${MAX_RIG_JOINTS} are animated.`,
    );
  }
  const n = nodes.length;
  const parents = new Int32Array(n);
  nodes.forEach((node, k) => {
    const parent = node.getParentNode();
    parents[k] = parent === null ? -1 : (index.get(parent) ?? -1);
  });
  // A cycle: following parents from any joint must reach a root within n steps.
  for (let k = 0; k < n; k++) {
    let at = k;
    for (let steps = 0; at !== -1; steps++) {
      if (steps > n) {
        throw new ImportError(`${skinName}'s ${jointLabel(k, nodes[k])} is its own ancestor: the node parents form a cycle.`);
      }
      at = parents[at];
    }
  }

  const translations = new Float32Array(3 * n);
  const rotations = new Float32Array(4 * n);
  const scales = new Float32Array(3 * n);
  nodes.forEach((node, k) => {
    translations.set(node.getTranslation(), 3 * k);
    rotations.set(node.getRotation(), 4 * k);
    scales.set(node.getScale(), 3 * k);
    for (const [what, values] of [
      ['translation', node.getTranslation()],
      ['rotation', node.getRotation()],
      ['scale', node.getScale()],
    ] as const) {
      if (!values.every(Number.isFinite)) throw new ImportError(`${skinName}'s ${jointLabel(k, node)} has a NaN or infinite ${what}.`);
    }
  });

  const inverseBinds = new Float32Array(16 * n);
  for (let k = 0; k < n; k++) inverseBinds.set([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1], 16 * k);
  const ibm = skin.getInverseBindMatrices();
  if (ibm !== null) {
    if (ibm.getType() !== 'MAT4' || ibm.getCount() < skinJoints.length) {
      throw new ImportError(
        `${skinName}'s inverse bind matrices are ${ibm.getCount()} of type ${ibm.getType()}, not a MAT4 for each of its ${skinJoints.length} joints.`,
      );
    }
    const matrices = accessorFloats(ibm).subarray(0, 16 * skinJoints.length);
    for (let k = 0; k < skinJoints.length; k++) {
      const m = matrices.subarray(16 * k, 16 * k + 16);
      if (!m.every(Number.isFinite)) {
        throw new ImportError(`${skinName}'s inverse bind matrix ${k} (of ${jointLabel(k, skinJoints[k])}) has a NaN or infinite entry.`);
      }
    }
    inverseBinds.set(matrices);
  }

  const clips = root.listAnimations().map((animation, a) => readClip(animation, a, index, nodes, fileName, notes));
  return {
    names: nodes.map((node) => node.getName()),
    parents,
    translations,
    rotations,
    scales,
    inverseBinds,
    skinJointCount: skinJoints.length,
    clips,
    notes,
  };
}

const COMPONENTS: Record<RigPath, number> = { translation: 3, rotation: 4, scale: 3 };

function readClip(
  animation: Animation,
  a: number,
  index: ReadonlyMap<Node, number>,
  nodes: readonly Node[],
  fileName: string,
  notes: string[],
): RigClip {
  const name = animation.getName() || `animation ${a}`;
  const label = `${fileName}: animation ${a} (${JSON.stringify(name)})`;
  const channels: RigChannel[] = [];
  let weights = 0;
  let elsewhere = 0;
  let duration = 0;
  const taken = new Set<string>();
  animation.listChannels().forEach((channel: AnimationChannel, c) => {
    const target = channel.getTargetNode();
    const path = channel.getTargetPath();
    if (path === 'weights') {
      weights++;
      return;
    }
    const joint = target === null ? undefined : index.get(target);
    if (joint === undefined || path === null) {
      elsewhere++;
      return;
    }
    const what = `${label} channel ${c} (${jointLabel(joint, nodes[joint])} ${path})`;
    const key = `${joint}/${path}`;
    if (taken.has(key)) throw new ImportError(`${what} animates what an earlier channel of the animation does.`);
    taken.add(key);
    const sampler = channel.getSampler();
    const input = sampler?.getInput() ?? null;
    const output = sampler?.getOutput() ?? null;
    if (sampler === null || input === null || output === null) throw new ImportError(`${what} has no sampler with times and values.`);
    const interpolation = sampler.getInterpolation();
    const times = accessorFloats(input);
    const values = accessorFloats(output);
    const size = COMPONENTS[path];
    const perKey = size * (interpolation === 'CUBICSPLINE' ? 3 : 1);
    if (input.getElementSize() !== 1 || output.getElementSize() !== size) {
      throw new ImportError(`${what}: its times must be scalars and its values ${size}-component vectors.`);
    }
    if (times.length === 0) throw new ImportError(`${what} has no keys.`);
    if (values.length !== times.length * perKey) {
      throw new ImportError(
        `${what} has ${times.length} times but ${values.length / size} values (${interpolation}: ${perKey / size} per time).`,
      );
    }
    for (let k = 0; k < times.length; k++) {
      if (!(Number.isFinite(times[k]) && times[k] >= 0)) throw new ImportError(`${what}: key ${k}'s time is NaN, infinite or negative.`);
      if (k > 0 && !(times[k] > times[k - 1])) throw new ImportError(`${what}: key ${k}'s time is not after key ${k - 1}'s.`);
    }
    const bad = values.findIndex((v) => !Number.isFinite(v));
    if (bad >= 0) throw new ImportError(`${what}: key ${Math.floor(bad / perKey)}'s value is NaN or infinite.`);
    duration = Math.max(duration, times[times.length - 1]);
    channels.push({ joint, path, interpolation, times, values });
  });
  if (weights > 0) notes.push(`${label}: ${weights} morph-target (weights) channel(s) left out: the rig animates joints only.`);
  if (elsewhere > 0) notes.push(`${label}: ${elsewhere} channel(s) on nodes that are not joints of the skin left out.`);
  return { name, duration, channels };
}

/** JOINTS_0 / WEIGHTS_0 of the mesh, checked and normalised (each vertex's weights sum to 1). */
function readWeights(
  primitive: Primitive,
  meshNode: Node,
  jointCount: number,
  fileName: string,
  notes: string[],
): { joints: Uint32Array; weights: Float32Array } {
  const label = `${fileName}: the skin weights of ${JSON.stringify(meshNode.getName())}`;
  const jointsAccessor = primitive.getAttribute('JOINTS_0');
  const weightsAccessor = primitive.getAttribute('WEIGHTS_0');
  const position = primitive.getAttribute('POSITION');
  const n = position?.getCount() ?? 0;
  if (jointsAccessor === null || weightsAccessor === null) throw new ImportError(`${label}: JOINTS_0 or WEIGHTS_0 is missing.`);
  if (jointsAccessor.getElementSize() !== 4 || weightsAccessor.getElementSize() !== 4) {
    throw new ImportError(`${label}: JOINTS_0 and WEIGHTS_0 must be VEC4s.`);
  }
  if (jointsAccessor.getCount() !== n || weightsAccessor.getCount() !== n) {
    throw new ImportError(
      `${label}: JOINTS_0 has ${jointsAccessor.getCount()} and WEIGHTS_0 ${weightsAccessor.getCount()} elements for ${n} vertices.`,
    );
  }
  if (primitive.getAttribute('JOINTS_1') !== null || primitive.getAttribute('WEIGHTS_1') !== null) {
    notes.push(`${label}: only the first four influences (JOINTS_0 / WEIGHTS_0) are used, as three.js does.`);
  }
  const joints = Uint32Array.from(accessorFloats(jointsAccessor));
  const weights = accessorFloats(weightsAccessor);
  for (let v = 0; v < n; v++) {
    let sum = 0;
    for (let i = 4 * v; i < 4 * v + 4; i++) {
      const w = weights[i];
      if (!(Number.isFinite(w) && w >= 0)) throw new ImportError(`${label}: vertex ${v} has a weight ${w} (NaN, infinite or negative).`);
      if (w > 0 && joints[i] >= jointCount) {
        throw new ImportError(`${label}: vertex ${v} names joint ${joints[i]}, but the skin has ${jointCount}.`);
      }
      if (w === 0) joints[i] = 0;
      sum += w;
    }
    if (sum === 0) throw new ImportError(`${label}: vertex ${v}'s weights sum to 0, no joint carries it.`);
    for (let i = 4 * v; i < 4 * v + 4; i++) weights[i] /= sum;
  }
  return { joints, weights };
}
