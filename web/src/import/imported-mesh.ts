// What every reader (glb, gltf, obj) returns: the meshes of one file in the scene's space, with
// enough of the file's own layout kept (sourceVertex, worldMatrix, name, material) that an export
// can put the animated cape back in place of the original.
import type { MaterialSnapshot } from '../export/types';
import type { ImportedRig } from './read-rig';

/** One mesh of an imported file, as triangles in the scene's space. */
export interface ImportedMesh {
  /** The node's or mesh's name in the file. */
  name: string;
  /** xyz per vertex, in the scene's space (the node's world transform applied), metres, y up. */
  positions: Float32Array;
  /** From the file, in the same space, or null (the core computes them). */
  normals: Float32Array | null;
  /** TEXCOORD_0 / vt, turned to v-up (glTF's v becomes 1 − v; OBJ's vt is v-up already). */
  uvs: Float32Array | null;
  /** Triangles (quads and n-gons fan-triangulated, strips and fans converted). */
  indices: Uint32Array;
  /** Per vertex here, its index in the file's own vertex list (OBJ: the `v` line). */
  sourceVertex: Uint32Array;
  /** How many vertices the file's own vertex list has. */
  sourceVertexCount: number;
  /** Column-major 4×4 world matrix of the node (identity for OBJ). */
  worldMatrix: number[];
  material: string | null;
  /**
   * The material with its factors and textures (glTF), so an export writes the cape with the file's
   * own look; absent or null when the file has none (an OBJ names its material only).
   */
  materialSnapshot?: MaterialSnapshot | null;
  /**
   * The file's whole vertex list in the scene's space (3 per `sourceVertexCount`), when the file
   * may list vertices no face uses (OBJ): an export writes those back as the file had them.
   */
  filePositions?: Float32Array;
  skinned: boolean;
  /**
   * A skinned mesh's skeleton: its skin's joints with their names and bind-pose positions in the
   * same space as `positions`, which the core fits the default cape to (docs/model.md §16). Absent
   * for a mesh without a skin.
   */
  joints?: ImportedJoint[];
  /**
   * A skinned glTF mesh's rig: its skeleton, the file's animations as clips and its skin weights in
   * this mesh's vertex order (read-rig.ts). Absent for a mesh without a skin, for an OBJ, and
   * when the rig was refused, with `rigProblem` saying why.
   */
  rig?: ImportedRig;
  /** Why a skinned mesh has no `rig` (an ImportError's message naming the file part). */
  rigProblem?: string;
}

/** One joint of a skinned mesh's skeleton. */
export interface ImportedJoint {
  /** The joint node's name in the file (empty when it has none). */
  name: string;
  /** Where the joint is at bind pose, in the scene's space (as the mesh's positions), metres. */
  position: [number, number, number];
}

/** An imported file: what it is used as, its bytes (kept for storage and scene files) and meshes. */
export interface ImportedFile {
  fileName: string;
  kind: 'cape' | 'avatar';
  sha256: string;
  bytes: Uint8Array;
  meshes: ImportedMesh[];
}

/** A file the readers refuse; the message names the problem (and the file). */
export class ImportError extends Error {
  constructor(message: string) {
    super(message);
    this.name = 'ImportError';
  }
}

/** The most vertices one file may bring (summed over its meshes). */
export const MAX_IMPORT_VERTICES = 1_000_000;

/** The largest file the readers open (256 MiB). */
export const MAX_IMPORT_BYTES = 256 * 1024 * 1024;

export const IDENTITY_MATRIX: readonly number[] = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];
