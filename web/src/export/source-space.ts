import { Matrix3, Matrix4, Vector3 } from 'three';
import type { Bake } from './types.js';

/**
 * Moves a bake of the user's own cape from the core's world space into its node's space, so that a
 * file written from it, with the node's transform, puts the cape back where the user's scene had
 * it: positions by the inverse world matrix, normals by the transpose of its linear part (the
 * inverse of the inverse transpose), and the offsets' directions by the inverse linear part, which
 * keeps rest + offset × direction exact under any affine transform. The texture coordinates, the
 * triangles and the way the normals face become the file's own. Works in place (a bake is large;
 * the world-space copy is not needed after this) and returns the same bake. Without a source, or
 * with an identity transform, the positions keep the core's bits.
 */
export function toSourceSpace(bake: Bake): Bake {
  const source = bake.source;
  if (!source) return bake;
  const n = bake.vertexCount;
  if (source.textureUvs.length !== 2 * n || source.sourceVertex.length !== n) {
    throw new RangeError(`the cape's source has ${source.sourceVertex.length} vertices, the bake ${n}`);
  }
  bake.uvs = source.textureUvs;
  if (source.indices) {
    if (source.indices.length !== bake.indices.length) {
      throw new RangeError(`the cape's source has ${source.indices.length / 3} triangles, the bake ${bake.indices.length / 3}`);
    }
    bake.indices = source.indices;
  }
  const world = new Matrix4().fromArray(source.worldMatrix);
  if (world.equals(new Matrix4())) {
    if (source.normalsFlipped) {
      // The offsets run along the core's normals, whichever way the file's face.
      bake.offsetDirections = bake.restNormals.slice();
      negate(bake.restNormals);
      negate(bake.normals);
    }
    return bake;
  }
  const toLocal = world.clone().invert();
  const normalToLocal = new Matrix3().setFromMatrix4(world).transpose();
  const directionToLocal = new Matrix3().setFromMatrix4(toLocal);
  const v = new Vector3();
  const points = (array: Float32Array) => {
    for (let i = 0; i < array.length; i += 3) {
      v.fromArray(array, i).applyMatrix4(toLocal).toArray(array, i);
    }
  };
  const normals = (array: Float32Array) => {
    for (let i = 0; i < array.length; i += 3) {
      v.fromArray(array, i).applyMatrix3(normalToLocal).normalize().toArray(array, i);
    }
  };
  const directions = new Float32Array(bake.restNormals.length);
  for (let i = 0; i < directions.length; i += 3) {
    v.fromArray(bake.restNormals, i).applyMatrix3(directionToLocal).toArray(directions, i);
  }
  bake.offsetDirections = directions;
  points(bake.restPositions);
  points(bake.positions);
  normals(bake.restNormals);
  normals(bake.normals);
  if (source.normalsFlipped) {
    negate(bake.restNormals);
    negate(bake.normals);
  }
  return bake;
}

function negate(array: Float32Array): void {
  for (let i = 0; i < array.length; i++) array[i] = -array[i];
}

/**
 * For each vertex of the user's file, one core vertex standing for it (the first whose source it is),
 * or −1 for a file vertex no triangle uses. Welded core vertices share their position bit for bit, so
 * any of them would do.
 */
export function sourceRepresentatives(bake: Bake): Int32Array {
  const source = bake.source;
  if (!source) return Int32Array.from({ length: bake.vertexCount }, (_, i) => i);
  const first = new Int32Array(source.sourceVertexCount).fill(-1);
  for (let v = 0; v < bake.vertexCount; v++) {
    const s = source.sourceVertex[v];
    if (s < first.length && first[s] < 0) first[s] = v;
  }
  return first;
}

/**
 * Metres per unit of the bake's space: 1 for Billow's cape, the node's scale for the user's (its
 * largest axis scale, so an error in node units times it bounds the error in metres).
 */
export function sourceScale(bake: Bake): number {
  if (!bake.source) return 1;
  return new Matrix4().fromArray(bake.source.worldMatrix).getMaxScaleOnAxis();
}
