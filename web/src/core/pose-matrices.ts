// The skinning matrices of a pose from the core's joint locals (Billow.jointLocals: t xyz, r xyzw,
// s xyz per joint) and its rig at rest (Billow.rig: parents, inverse bind matrices): globals
// composed parent first in f64, G_j = G_π(j) · L_j, then S_j = G_j · IBM_j rounded to f32, as the
// core and three.js compute them (docs/model.md §20). The worker sends them with the frame so the
// page can skin an imported avatar's mesh with the pose the cape was computed against.
import type { RigInfo } from './billow';

/** Floats per joint in Billow.jointLocals. */
export const LOCAL_STRIDE = 10;

/** What composing a pose needs of a rig: each joint's parent, its inverse bind matrix, and an order with parents first. */
export interface PoseRig {
  parents: Int32Array;
  /** 16 column-major per joint. */
  inverseBinds: Float64Array;
  /** The joints, each after its parent. */
  order: Uint32Array;
  /** Scratch: 16 per joint, the globals. */
  globals: Float64Array;
  /** Scratch: a local and a product, 16 each. */
  scratch: Float64Array;
}

/** The rig's parents and inverse binds in the form poses compose with; undefined without a rig. */
export function poseRigOf(rig: RigInfo | undefined): PoseRig | undefined {
  if (!rig || rig.joints.length === 0) return undefined;
  const parents = Int32Array.from(rig.joints, (j) => j.parent);
  return {
    parents,
    inverseBinds: Float64Array.from(rig.inverseBinds),
    order: parentsFirst(parents),
    globals: new Float64Array(16 * parents.length),
    scratch: new Float64Array(32),
  };
}

/** The joints ordered so that each comes after its parent (parents may be listed after their children; the core refuses cycles). */
export function parentsFirst(parents: Int32Array): Uint32Array {
  const n = parents.length;
  const order = new Uint32Array(n);
  const placed = new Uint8Array(n);
  let count = 0;
  const place = (j: number): void => {
    // Walk up to the first placed ancestor, then place the chain top down.
    const chain: number[] = [];
    for (let k = j; k >= 0 && k < n && !placed[k] && chain.length <= n; k = parents[k]) chain.push(k);
    for (let i = chain.length - 1; i >= 0; i--) {
      placed[chain[i]] = 1;
      order[count++] = chain[i];
    }
  };
  for (let j = 0; j < n; j++) if (!placed[j]) place(j);
  return order;
}

/**
 * Writes each joint's skinning matrix (16 column-major f32) for the pose `locals` into `out`;
 * false (out untouched) when the locals are not one pose of this rig.
 */
export function skinningMatrices(locals: Float64Array, rig: PoseRig, out: Float32Array): boolean {
  const n = rig.parents.length;
  if (locals.length !== LOCAL_STRIDE * n || out.length !== 16 * n) return false;
  const g = rig.globals;
  const local = rig.scratch.subarray(0, 16);
  const product = rig.scratch.subarray(16, 32);
  for (let i = 0; i < n; i++) {
    const j = rig.order[i];
    composeTrs(locals, LOCAL_STRIDE * j, local);
    const p = rig.parents[j];
    if (p < 0) g.set(local, 16 * j);
    else multiply(g, 16 * p, local, 0, g, 16 * j);
  }
  for (let j = 0; j < n; j++) {
    multiply(g, 16 * j, rig.inverseBinds, 16 * j, product, 0);
    for (let k = 0; k < 16; k++) out[16 * j + k] = product[k];
  }
  return true;
}

/** T · R · S of one joint's local (t xyz, r xyzw, s xyz at `at`), column-major, as glam's from_scale_rotation_translation. */
function composeTrs(v: Float64Array, at: number, m: Float64Array): void {
  const [tx, ty, tz, x, y, z, w, sx, sy, sz] = [
    v[at],
    v[at + 1],
    v[at + 2],
    v[at + 3],
    v[at + 4],
    v[at + 5],
    v[at + 6],
    v[at + 7],
    v[at + 8],
    v[at + 9],
  ];
  const x2 = x + x;
  const y2 = y + y;
  const z2 = z + z;
  const xx = x * x2;
  const xy = x * y2;
  const xz = x * z2;
  const yy = y * y2;
  const yz = y * z2;
  const zz = z * z2;
  const wx = w * x2;
  const wy = w * y2;
  const wz = w * z2;
  m[0] = (1 - (yy + zz)) * sx;
  m[1] = (xy + wz) * sx;
  m[2] = (xz - wy) * sx;
  m[3] = 0;
  m[4] = (xy - wz) * sy;
  m[5] = (1 - (xx + zz)) * sy;
  m[6] = (yz + wx) * sy;
  m[7] = 0;
  m[8] = (xz + wy) * sz;
  m[9] = (yz - wx) * sz;
  m[10] = (1 - (xx + yy)) * sz;
  m[11] = 0;
  m[12] = tx;
  m[13] = ty;
  m[14] = tz;
  m[15] = 1;
}

/** out[o..o+16] = a[ia..] · b[ib..] (column-major 4×4); `out` may be `a` at another offset, never the same slots. */
function multiply(a: Float64Array, ia: number, b: Float64Array, ib: number, out: Float64Array, o: number): void {
  for (let c = 0; c < 4; c++) {
    const b0 = b[ib + 4 * c];
    const b1 = b[ib + 4 * c + 1];
    const b2 = b[ib + 4 * c + 2];
    const b3 = b[ib + 4 * c + 3];
    for (let r = 0; r < 4; r++) {
      out[o + 4 * c + r] = a[ia + r] * b0 + a[ia + 4 + r] * b1 + a[ia + 8 + r] * b2 + a[ia + 12 + r] * b3;
    }
  }
}
