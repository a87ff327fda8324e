import { Matrix3, Matrix4 } from 'three';
import { jointGlobals, LOCAL_STRIDE, parentsFirst } from './bake-rig.js';
import { ExportInputError } from './types.js';
import type { Bake, BakeRig } from './types.js';

/**
 * The inverse bind matrices a glb writes for the cape's skin (16 a joint, column-major, float32):
 * the rig's, times the cape node's world matrix for the user's cape, whose vertices are in its
 * node's space. A skinned mesh's own node transform is ignored by glTF (and three.js would apply
 * it before skinning), so the skinned cape sits at the root untransformed and its skin carries it.
 */
export function capeInverseBinds(bake: Bake, rig: BakeRig): Float32Array {
  const J = rig.joints.length;
  const out = new Float32Array(16 * J);
  const world = nodeMatrix(bake);
  const m = new Matrix4();
  for (let j = 0; j < J; j++) {
    m.fromArray(rig.inverseBinds, 16 * j);
    if (world) m.multiply(world);
    out.set(m.elements, 16 * j);
  }
  return out;
}

/** The cape node's world matrix, or undefined for Billow's cape (the avatar's space). */
function nodeMatrix(bake: Bake): Matrix4 | undefined {
  return bake.source ? new Matrix4().fromArray(bake.source.worldMatrix) : undefined;
}

/**
 * The cape's skinning as a player applies it at each baked frame, in the bake's space: per frame
 * and joint the affine 3×4 matrix P_j = W⁻¹ · G_j · IBM′_j (row-major, 12 doubles), with G_j
 * composed from the float32 locals the file's animation stores and IBM′ the float32 inverse
 * binds it stores ({@link capeInverseBinds}), W the node's world matrix (identity for Billow's
 * cape). The player shows the avatar's-space point G·IBM′·p, which is W times the bake's point.
 */
export interface CapePose {
  frameCount: number;
  jointCount: number;
  /** frameCount × jointCount × 12. */
  matrices: Float64Array;
  skinJoints: Uint16Array;
  skinWeights: Float32Array;
}

export function capePose(bake: Bake, rig: BakeRig): CapePose {
  const J = rig.joints.length;
  const F = bake.frameCount;
  const order = parentsFirst(rig.joints);
  const inverseBinds = capeInverseBinds(bake, rig);
  const toBake = nodeMatrix(bake)?.invert();
  const matrices = new Float64Array(F * J * 12);
  const ibm = new Matrix4();
  const p = new Matrix4();
  for (let f = 0; f < F; f++) {
    const locals = Float64Array.from(rig.jointLocals.subarray(f * J * LOCAL_STRIDE, (f + 1) * J * LOCAL_STRIDE), Math.fround);
    const globals = jointGlobals(rig.joints, order, locals);
    for (let j = 0; j < J; j++) {
      p.multiplyMatrices(globals[j], ibm.fromArray(inverseBinds, 16 * j));
      if (toBake) p.premultiply(toBake);
      const e = p.elements;
      // Column-major 4×4 to row-major 3×4.
      matrices.set([e[0], e[4], e[8], e[12], e[1], e[5], e[9], e[13], e[2], e[6], e[10], e[14]], (f * J + j) * 12);
    }
  }
  return { frameCount: F, jointCount: J, matrices, skinJoints: rig.skinJoints, skinWeights: rig.skinWeights };
}

/** Vertex v's blend matrix at frame f, M = Σ w_i P_{j_i} (row-major 3×4), into `out`. */
export function blendMatrix(pose: CapePose, frame: number, v: number, out: Float64Array): Float64Array {
  out.fill(0);
  for (let i = 4 * v; i < 4 * v + 4; i++) {
    const w = pose.skinWeights[i];
    if (w === 0) continue;
    const o = (frame * pose.jointCount + pose.skinJoints[i]) * 12;
    for (let k = 0; k < 12; k++) out[k] += w * pose.matrices[o + k];
  }
  return out;
}

/** p ← M · p for the point at `a[i..i+3]` (M row-major 3×4). */
export function applyBlend(m: Float64Array, a: { [k: number]: number }, i: number): void {
  const [x, y, z] = [a[i], a[i + 1], a[i + 2]];
  a[i] = m[0] * x + m[1] * y + m[2] * z + m[3];
  a[i + 1] = m[4] * x + m[5] * y + m[6] * z + m[7];
  a[i + 2] = m[8] * x + m[9] * y + m[10] * z + m[11];
}

/** Skins a frame's 3n bind-space positions in place, as a player does: p ← M_v · p for every vertex. */
export function skinFrame(pose: CapePose, frame: number, positions: Float64Array): void {
  const m = new Float64Array(12);
  for (let v = 0; v < positions.length / 3; v++) applyBlend(blendMatrix(pose, frame, v, m), positions, 3 * v);
}

/**
 * The cape's frames as its morph targets hold them. Standing, the bake's own positions and normals.
 * On a moving rig, bind space: the glb skins the cape, and a player applies morph targets before
 * skinning, so each frame's position Y is pulled back through its vertex's blend matrix,
 * B = M⁻¹·Y, and skin(B) shows Y (the core's position, push-out included) up to rounding. Normals
 * the same way through the blend's 3×3 (which is what three.js skins normals with), normalised:
 * the player's M₃·n then points along the frame's normal.
 */
export interface MorphFrames {
  /** frameCount × 3n, frame-major. */
  positions: Float32Array;
  normals: Float32Array;
  /** The skinning that plays them, on a moving rig. */
  pose?: CapePose;
}

export function morphFrames(bake: Bake): MorphFrames {
  const rig = bake.rig;
  if (!rig) return { positions: bake.positions, normals: bake.normals };
  const pose = capePose(bake, rig);
  const n = bake.vertexCount;
  const n3 = 3 * n;
  const positions = new Float32Array(bake.frameCount * n3);
  const normals = new Float32Array(bake.frameCount * n3);
  const normalToPose = normalToPoseSpace(bake);
  const m = new Float64Array(12);
  const inv = new Float64Array(9);
  for (let f = 0; f < bake.frameCount; f++) {
    for (let v = 0; v < n; v++) {
      blendMatrix(pose, f, v, m);
      if (!invert3(m, inv))
        throw new ExportInputError(`the character's pose collapses the cape's vertex ${v} at frame ${f}: it cannot be skinned`);
      const i = f * n3 + 3 * v;
      const [x, y, z] = [bake.positions[i] - m[3], bake.positions[i + 1] - m[7], bake.positions[i + 2] - m[11]];
      positions[i] = inv[0] * x + inv[1] * y + inv[2] * z;
      positions[i + 1] = inv[3] * x + inv[4] * y + inv[5] * z;
      positions[i + 2] = inv[6] * x + inv[7] * y + inv[8] * z;
      let [a, b, c] = [bake.normals[i], bake.normals[i + 1], bake.normals[i + 2]];
      if (normalToPose) {
        const e = normalToPose.elements;
        [a, b, c] = [e[0] * a + e[3] * b + e[6] * c, e[1] * a + e[4] * b + e[7] * c, e[2] * a + e[5] * b + e[8] * c];
      }
      const nx = inv[0] * a + inv[1] * b + inv[2] * c;
      const ny = inv[3] * a + inv[4] * b + inv[5] * c;
      const nz = inv[6] * a + inv[7] * b + inv[8] * c;
      const length = Math.hypot(nx, ny, nz) || 1;
      normals[i] = nx / length;
      normals[i + 1] = ny / length;
      normals[i + 2] = nz / length;
    }
  }
  return { positions, normals, pose };
}

/**
 * What a bake-space normal is multiplied by before P's inverse 3×3: into the avatar's space by W's
 * inverse transpose, then back by W⁻¹, which P = W⁻¹·S undoes (the player skins with S's 3×3).
 * Undefined for Billow's cape; for a rotation and uniform scale a multiple of the identity.
 */
function normalToPoseSpace(bake: Bake): Matrix3 | undefined {
  const world = nodeMatrix(bake);
  if (!world) return undefined;
  const inverse = new Matrix3().setFromMatrix4(world.invert());
  return inverse.clone().multiply(inverse.clone().transpose());
}

/** The inverse of the 3×3 part of a row-major 3×4 matrix into `out` (row-major 3×3); false when singular. */
function invert3(m: Float64Array, out: Float64Array): boolean {
  const [a, b, c, d, e, f, g, h, k] = [m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]];
  const A = e * k - f * h;
  const B = f * g - d * k;
  const C = d * h - e * g;
  const det = a * A + b * B + c * C;
  if (!(Math.abs(det) > 1e-12)) return false;
  const r = 1 / det;
  out[0] = A * r;
  out[1] = (c * h - b * k) * r;
  out[2] = (b * f - c * e) * r;
  out[3] = B * r;
  out[4] = (a * k - c * g) * r;
  out[5] = (c * d - a * f) * r;
  out[6] = C * r;
  out[7] = (b * g - a * h) * r;
  out[8] = (a * e - b * d) * r;
  return true;
}
