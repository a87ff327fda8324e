// What every reader returns: the meshes of one imported file, as the core and the exports need them.
export interface ImportedMesh {
  name: string; // node or mesh name in the file
  positions: Float32Array; // xyz per vertex, in the scene's space (node world transform applied), metres, y up
  normals: Float32Array | null; // from the file, same space, or null (the core computes them)
  uvs: Float32Array | null; // TEXCOORD_0 / vt as in the file's convention turned to v-up (glTF v' = 1 − v)
  indices: Uint32Array; // triangles (quads and n-gons triangulated)
  sourceVertex: Uint32Array; // per vertex here, its index in the file's own vertex list (OBJ: the `v` line)
  sourceVertexCount: number;
  worldMatrix: number[]; // column-major 4×4 of the node (identity for OBJ)
  material: string | null;
  skinned: boolean;
}
export interface ImportedFile {
  fileName: string;
  kind: 'cape' | 'avatar';
  sha256: string;
  bytes: Uint8Array;
  meshes: ImportedMesh[];
}
