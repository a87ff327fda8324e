// .glb and .gltf → ImportedMesh[] through glTF-Transform's WebIO (the same code in Node and the
// browser). The container (glb header and chunks, buffer and view ranges, the vertex count the
// accessors claim, compression extensions) is checked here before glTF-Transform reads anything,
// so a truncated or hostile file is refused with a message instead of a RangeError deep inside a
// reader, and a file that claims millions of vertices is refused before any allocation.
import { type Accessor, type Document, type mat4, type Node, Primitive, type JSONDocument, type Skin, WebIO } from '@gltf-transform/core';
import { ALL_EXTENSIONS } from '@gltf-transform/extensions';
import { MeshoptDecoder } from 'meshoptimizer';
import { snapshotMaterial } from '../export/material-snapshot';
import { type ImportedJoint, type ImportedMesh, ImportError, MAX_IMPORT_VERTICES } from './imported-mesh';
import { type ImportedRig, readRig, type RigSkeleton } from './read-rig';

const GLB_MAGIC = 0x46546c67; // "glTF"
const CHUNK_JSON = 0x4e4f534a;
const CHUNK_BIN = 0x004e4942;
/** The name glTF-Transform gives a glb's binary chunk in a JSONDocument's resources. */
const GLB_BUFFER = '@glb.bin';
const DRACO = 'KHR_draco_mesh_compression';

/** Where a glTF's external files (its .bin, textures) come from: the files given with it, by name. */
export type GltfResources = ReadonlyMap<string, Uint8Array>;

interface GltfBufferDef {
  uri?: string;
  byteLength?: number;
  extensions?: { EXT_meshopt_compression?: { fallback?: boolean } };
}
interface GltfJson {
  asset?: { version?: string };
  buffers?: GltfBufferDef[];
  bufferViews?: { buffer?: number; byteOffset?: number; byteLength?: number }[];
  accessors?: { count?: number }[];
  meshes?: { primitives?: { attributes?: Record<string, number> }[] }[];
  images?: { uri?: string }[];
  extensionsUsed?: string[];
  extensionsRequired?: string[];
}

/** True when the bytes start with the glb magic. */
export function isGlb(bytes: Uint8Array): boolean {
  return bytes.length >= 4 && new DataView(bytes.buffer, bytes.byteOffset, 4).getUint32(0, true) === GLB_MAGIC;
}

/** Splits a glb into its JSON and binary chunk, refusing a truncated or malformed container. */
function splitGlb(bytes: Uint8Array, fileName: string): { json: unknown; bin: Uint8Array<ArrayBuffer> | null } {
  if (bytes.length < 20) throw new ImportError(`${fileName} is truncated: ${bytes.length} bytes is shorter than a glb header.`);
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const version = view.getUint32(4, true);
  if (version !== 2) throw new ImportError(`${fileName} is a glb of version ${version}; only glTF 2.0 is read.`);
  const length = view.getUint32(8, true);
  if (length > bytes.length) {
    throw new ImportError(`${fileName} is truncated: its header says ${length} bytes but the file has ${bytes.length}.`);
  }
  const jsonLength = view.getUint32(12, true);
  if (view.getUint32(16, true) !== CHUNK_JSON) throw new ImportError(`${fileName} is corrupt: its first glb chunk is not JSON.`);
  if (20 + jsonLength > length) throw new ImportError(`${fileName} is truncated inside its JSON chunk.`);
  const json = parseJson(bytes.subarray(20, 20 + jsonLength), fileName);
  let bin: Uint8Array<ArrayBuffer> | null = null;
  const binAt = 20 + jsonLength;
  if (binAt + 8 <= length) {
    const binLength = view.getUint32(binAt, true);
    if (view.getUint32(binAt + 4, true) === CHUNK_BIN) {
      if (binAt + 8 + binLength > length) throw new ImportError(`${fileName} is truncated inside its binary chunk.`);
      // A copy, so typed arrays over it are aligned whatever the chunk's offset in the file.
      bin = bytes.slice(binAt + 8, binAt + 8 + binLength);
    }
  }
  return { json, bin };
}

function parseJson(bytes: Uint8Array, fileName: string): unknown {
  try {
    return JSON.parse(new TextDecoder('utf-8', { fatal: true }).decode(bytes)) as unknown;
  } catch {
    throw new ImportError(`${fileName} is corrupt: its glTF JSON does not parse.`);
  }
}

function dataUriBytes(uri: string, fileName: string): Uint8Array<ArrayBuffer> {
  const comma = uri.indexOf(',');
  if (comma < 0 || !/;base64$/i.test(uri.slice(0, comma))) {
    throw new ImportError(`${fileName} has a data URI that is not base64.`);
  }
  try {
    const text = atob(uri.slice(comma + 1));
    const out = new Uint8Array(text.length);
    for (let i = 0; i < text.length; i++) out[i] = text.charCodeAt(i);
    return out;
  } catch {
    throw new ImportError(`${fileName} has a corrupt base64 data URI.`);
  }
}

/** Checks what glTF-Transform would otherwise trip over, and gathers the buffers into a JSONDocument. */
function checkedDocument(
  jsonValue: unknown,
  bin: Uint8Array<ArrayBuffer> | null,
  fileName: string,
  resources: GltfResources,
): JSONDocument {
  if (typeof jsonValue !== 'object' || jsonValue === null || Array.isArray(jsonValue)) {
    throw new ImportError(`${fileName} is not a glTF file: its JSON is not an object.`);
  }
  const json = jsonValue as GltfJson;
  if (typeof json.asset !== 'object' || json.asset === null || !String(json.asset.version ?? '').startsWith('2')) {
    throw new ImportError(`${fileName} is not a glTF 2.0 file (no asset.version "2.0").`);
  }
  const used = [...(json.extensionsUsed ?? []), ...(json.extensionsRequired ?? [])];
  if (used.includes(DRACO)) {
    throw new ImportError(
      `${fileName} uses Draco compression (${DRACO}), which Billow does not decode: export it uncompressed or with meshopt.`,
    );
  }
  if (!Array.isArray(json.meshes) || json.meshes.length === 0) throw new ImportError(`${fileName} holds no mesh.`);

  let claimed = 0;
  for (const mesh of json.meshes) {
    for (const primitive of mesh.primitives ?? []) {
      const at = primitive.attributes?.POSITION;
      const accessor = typeof at === 'number' ? json.accessors?.[at] : undefined;
      claimed += typeof accessor?.count === 'number' ? accessor.count : 0;
    }
  }
  if (claimed > MAX_IMPORT_VERTICES) {
    throw new ImportError(`${fileName} has ${claimed} vertices; at most ${MAX_IMPORT_VERTICES} are imported.`);
  }

  const out: Record<string, Uint8Array<ArrayBuffer>> = {};
  const lengths: number[] = [];
  (json.buffers ?? []).forEach((buffer, i) => {
    let data: Uint8Array<ArrayBuffer>;
    if (buffer.uri === undefined && buffer.extensions?.EXT_meshopt_compression?.fallback === true) {
      // meshopt's fallback buffer has no bytes: its views are decoded from the compressed ones.
      lengths.push(Infinity);
      return;
    }
    if (buffer.uri === undefined) {
      if (bin === null) throw new ImportError(`${fileName} is truncated: buffer ${i} should be its glb binary chunk, which is missing.`);
      data = bin;
      out[GLB_BUFFER] = bin;
    } else if (buffer.uri.startsWith('data:')) {
      data = dataUriBytes(buffer.uri, fileName);
      out[buffer.uri] = data;
    } else {
      const given = resources.get(decodeURIComponent(buffer.uri)) ?? resources.get(baseName(decodeURIComponent(buffer.uri)));
      if (given === undefined) {
        throw new ImportError(
          `${fileName} needs its buffer file "${buffer.uri}", which was not given: import the .gltf together with its .bin.`,
        );
      }
      data = given.slice();
      out[buffer.uri] = data;
    }
    if (typeof buffer.byteLength === 'number' && data.length < buffer.byteLength) {
      throw new ImportError(`${fileName} is truncated: buffer ${i} has ${data.length} of its ${buffer.byteLength} bytes.`);
    }
    lengths.push(data.length);
  });
  (json.bufferViews ?? []).forEach((view, i) => {
    const length = lengths[view.buffer ?? -1];
    const end = (view.byteOffset ?? 0) + (view.byteLength ?? 0);
    if (length === undefined || !(end <= length)) {
      throw new ImportError(`${fileName} is corrupt or truncated: buffer view ${i} reaches past its buffer.`);
    }
  });
  // Only the geometry is used: an external texture the user did not give is read as empty.
  for (const image of json.images ?? []) {
    if (image.uri !== undefined && !image.uri.startsWith('data:') && !(image.uri in out)) {
      out[image.uri] = resources.get(baseName(decodeURIComponent(image.uri)))?.slice() ?? new Uint8Array(0);
    }
  }
  return { json: json as JSONDocument['json'], resources: out };
}

function baseName(path: string): string {
  return path.slice(path.lastIndexOf('/') + 1);
}

let io: Promise<WebIO> | undefined;

/** One WebIO for every read, with the meshopt decoder ready. */
function gltfIo(): Promise<WebIO> {
  io ??= MeshoptDecoder.ready.then(() =>
    new WebIO().registerExtensions(ALL_EXTENSIONS).registerDependencies({ 'meshopt.decoder': MeshoptDecoder }),
  );
  return io;
}

/** Reads a .glb or .gltf (its external files from `resources`) into its triangle meshes. */
export async function readGltf(bytes: Uint8Array, fileName: string, resources: GltfResources = new Map()): Promise<ImportedMesh[]> {
  return meshesOf(await readGltfDocument(bytes, fileName, resources), fileName);
}

/**
 * A .glb or .gltf as a glTF-Transform Document, its container checked first (see the file's head);
 * throws ImportError.
 */
export async function readGltfDocument(bytes: Uint8Array, fileName: string, resources: GltfResources = new Map()): Promise<Document> {
  const { json, bin } = isGlb(bytes) ? splitGlb(bytes, fileName) : { json: parseJson(bytes, fileName), bin: null };
  const jsonDoc = checkedDocument(json, bin, fileName, resources);
  try {
    return await (await gltfIo()).readJSON(jsonDoc);
  } catch (error) {
    throw new ImportError(`${fileName} is corrupt: ${error instanceof Error ? error.message : String(error)}`);
  }
}

function meshesOf(document: Document, fileName: string): ImportedMesh[] {
  const meshes: ImportedMesh[] = [];
  const root = document.getRoot();
  // The meshes of one skin share its skeleton, read once.
  const skeletons = new Map<Skin, RigSkeleton | ImportError>();
  const rigs: RigReader = (node, skin, primitive) => rigOf(document, node, skin, primitive, fileName, skeletons);
  for (const node of root.listNodes()) {
    const mesh = node.getMesh();
    if (mesh === null) continue;
    const primitives = mesh.listPrimitives();
    primitives.forEach((primitive, k) => {
      const name = node.getName() || mesh.getName() || `mesh ${meshes.length + 1}`;
      const read = readPrimitive(primitive, node, fileName, primitives.length > 1 ? `${name} (primitive ${k + 1})` : name, rigs);
      if (read !== null) meshes.push(read);
    });
  }
  if (meshes.length === 0) throw new ImportError(`${fileName} holds no triangle mesh (points and lines are not imported).`);
  const total = meshes.reduce((sum, m) => sum + m.positions.length / 3, 0);
  if (total > MAX_IMPORT_VERTICES) {
    throw new ImportError(`${fileName} has ${total} vertices in its scene; at most ${MAX_IMPORT_VERTICES} are imported.`);
  }
  return meshes;
}

/** An accessor's elements as floats (normalized and quantized components decoded). */
function floats(accessor: Accessor, size: number): Float32Array {
  const count = accessor.getCount();
  const array = accessor.getArray();
  if (array instanceof Float32Array && accessor.getElementSize() === size && array.length === count * size) return array.slice();
  const out = new Float32Array(count * size);
  const element: number[] = [];
  for (let i = 0; i < count; i++) {
    accessor.getElement(i, element);
    for (let c = 0; c < size; c++) out[i * size + c] = element[c] ?? 0;
  }
  return out;
}

function triangles(primitive: Primitive, vertexCount: number, name: string, fileName: string): Uint32Array | null {
  const mode = primitive.getMode();
  const accessor = primitive.getIndices();
  const source = accessor === null ? null : accessor.getArray();
  const count = source === null ? vertexCount : source.length;
  const at = (i: number): number => (source === null ? i : Number(source[i]));
  for (let i = 0; i < count; i++) {
    const v = at(i);
    if (!(v >= 0 && v < vertexCount))
      throw new ImportError(`${fileName} is corrupt: ${name} has an index ${v} past its ${vertexCount} vertices.`);
  }
  if (mode === Primitive.Mode.TRIANGLES) {
    const out = new Uint32Array(count - (count % 3));
    for (let i = 0; i < out.length; i++) out[i] = at(i);
    return out;
  }
  if (mode === Primitive.Mode.TRIANGLE_STRIP || mode === Primitive.Mode.TRIANGLE_FAN) {
    const out: number[] = [];
    for (let i = 0; i + 2 < count; i++) {
      // A strip alternates its winding; a fan turns around its first vertex.
      const [a, b, c] =
        mode === Primitive.Mode.TRIANGLE_FAN
          ? [at(0), at(i + 1), at(i + 2)]
          : i % 2 === 0
            ? [at(i), at(i + 1), at(i + 2)]
            : [at(i + 1), at(i), at(i + 2)];
      if (a !== b && b !== c && a !== c) out.push(a, b, c);
    }
    return Uint32Array.from(out);
  }
  return null;
}

/** A skinned primitive's rig, or why it has none (rigOf, with the file's skeletons read once). */
type RigReader = (node: Node, skin: Skin, primitive: Primitive) => { rig: ImportedRig } | { rigProblem: string };

function readPrimitive(primitive: Primitive, node: Node, fileName: string, name: string, rigs: RigReader): ImportedMesh | null {
  const position = primitive.getAttribute('POSITION');
  if (position === null) return null;
  const local = floats(position, 3);
  const n = local.length / 3;
  const indices = triangles(primitive, n, name, fileName);
  if (indices === null || indices.length === 0) return null;

  const m: mat4 = node.getWorldMatrix();
  const positions = new Float32Array(3 * n);
  for (let i = 0; i < n; i++) {
    const x = local[3 * i],
      y = local[3 * i + 1],
      z = local[3 * i + 2];
    for (let r = 0; r < 3; r++) positions[3 * i + r] = m[r] * x + m[4 + r] * y + m[8 + r] * z + m[12 + r];
  }
  for (let i = 0; i < positions.length; i++) {
    if (!Number.isFinite(positions[i])) {
      throw new ImportError(`${fileName}: ${name} has a NaN or infinite coordinate (vertex ${Math.floor(i / 3)}).`);
    }
  }

  // Normals go through the inverse transpose; a mirroring matrix also flips the triangles' winding.
  const det = m[0] * (m[5] * m[10] - m[9] * m[6]) - m[4] * (m[1] * m[10] - m[9] * m[2]) + m[8] * (m[1] * m[6] - m[5] * m[2]);
  let normals: Float32Array | null = null;
  const normalAccessor = primitive.getAttribute('NORMAL');
  if (normalAccessor !== null && normalAccessor.getCount() === n) {
    const ln = floats(normalAccessor, 3);
    const inv = inverseTranspose3(m, det);
    normals = new Float32Array(3 * n);
    for (let i = 0; i < n; i++) {
      const x = ln[3 * i],
        y = ln[3 * i + 1],
        z = ln[3 * i + 2];
      const nx = inv[0] * x + inv[3] * y + inv[6] * z;
      const ny = inv[1] * x + inv[4] * y + inv[7] * z;
      const nz = inv[2] * x + inv[5] * y + inv[8] * z;
      const len = Math.hypot(nx, ny, nz);
      const s = len > 0 && Number.isFinite(len) ? 1 / len : 0;
      normals[3 * i] = nx * s;
      normals[3 * i + 1] = ny * s;
      normals[3 * i + 2] = nz * s;
    }
    if (!normals.every(Number.isFinite)) normals = null;
  }
  if (det < 0) {
    for (let t = 0; t < indices.length; t += 3) {
      const b = indices[t + 1];
      indices[t + 1] = indices[t + 2];
      indices[t + 2] = b;
    }
  }

  let uvs: Float32Array | null = null;
  const uvAccessor = primitive.getAttribute('TEXCOORD_0');
  if (uvAccessor !== null && uvAccessor.getCount() === n) {
    uvs = floats(uvAccessor, 2);
    // glTF's v runs down the texture; the pattern's v runs up.
    for (let i = 1; i < uvs.length; i += 2) uvs[i] = 1 - uvs[i];
    if (!uvs.every(Number.isFinite)) throw new ImportError(`${fileName}: ${name} has a NaN or infinite UV.`);
  }

  const sourceVertex = new Uint32Array(n);
  for (let i = 0; i < n; i++) sourceVertex[i] = i;
  const material = primitive.getMaterial();
  const skin = node.getSkin();
  return {
    name,
    positions,
    normals,
    uvs,
    indices,
    sourceVertex,
    sourceVertexCount: n,
    worldMatrix: Array.from(m),
    material: material?.getName() || null,
    materialSnapshot: material ? snapshotMaterial(material) : null,
    skinned: skin !== null,
    ...(skin !== null ? { joints: skinJoints(skin, m), ...rigs(node, skin, primitive) } : {}),
  };
}

/**
 * A skinned mesh's rig, or why it has none: a rig the reader refuses leaves the mesh usable as a
 * still avatar, with the refusal kept in `rigProblem`.
 */
function rigOf(
  document: Document,
  node: Node,
  skin: Skin,
  primitive: Primitive,
  fileName: string,
  skeletons: Map<Skin, RigSkeleton | ImportError>,
): { rig: ImportedRig } | { rigProblem: string } {
  try {
    return { rig: readRig(document, node, skin, primitive, fileName, skeletons) };
  } catch (error) {
    if (error instanceof ImportError) return { rigProblem: error.message };
    throw error;
  }
}

/**
 * A skin's joints at bind pose in the space the mesh's positions are read into: the origin of
 * each joint's bind matrix (the inverse of its inverse bind matrix, which takes the mesh's own
 * coordinates into the joint's), through the mesh node's world matrix `m`, as the positions are.
 * So the joints sit in the mesh as it was bound, whatever pose the file's nodes are left in. A
 * joint without a usable inverse bind matrix (none given: glTF's identity; or a singular one)
 * is where its node is in the file's scene.
 */
function skinJoints(skin: Skin, m: mat4): ImportedJoint[] {
  const ibm = skin.getInverseBindMatrices();
  const element: number[] = [];
  return skin.listJoints().map((joint, k) => {
    let local: [number, number, number] | null = null;
    if (ibm !== null && k < ibm.getCount()) {
      ibm.getElement(k, element);
      local = bindOrigin(element);
    }
    let position: [number, number, number];
    if (local === null) {
      position = joint.getWorldTranslation();
    } else {
      const [x, y, z] = local;
      position = [0, 1, 2].map((r) => m[r] * x + m[4 + r] * y + m[8 + r] * z + m[12 + r]) as [number, number, number];
    }
    return { name: joint.getName(), position };
  });
}

/**
 * The point an inverse bind matrix (column-major 4×4, affine) takes to the joint's origin: the p
 * with A·p + t = 0, by Cramer's rule; null when A is singular or anything is not finite.
 */
function bindOrigin(e: readonly number[]): [number, number, number] | null {
  const [a, b, c, , d, f, g, , h, i, j, , tx, ty, tz] = e;
  // Columns of A: (a, b, c), (d, f, g), (h, i, j); solve A·p = −t.
  const det = a * (f * j - g * i) - d * (b * j - c * i) + h * (b * g - c * f);
  if (!Number.isFinite(det) || Math.abs(det) < 1e-12) return null;
  const [rx, ry, rz] = [-tx, -ty, -tz];
  const p: [number, number, number] = [
    (rx * (f * j - g * i) - d * (ry * j - rz * i) + h * (ry * g - rz * f)) / det,
    (a * (ry * j - rz * i) - rx * (b * j - c * i) + h * (b * rz - c * ry)) / det,
    (a * (f * rz - g * ry) - d * (b * rz - c * ry) + rx * (b * g - c * f)) / det,
  ];
  return p.every(Number.isFinite) ? p : null;
}

/** The inverse transpose of a 4×4's upper 3×3 (column-major out), for normals. */
function inverseTranspose3(m: mat4, det: number): number[] {
  const a = m[0],
    b = m[1],
    c = m[2],
    d = m[4],
    e = m[5],
    f = m[6],
    g = m[8],
    h = m[9],
    i = m[10];
  const s = det !== 0 ? 1 / det : 0;
  // Cofactor matrix / det = (M⁻¹)ᵀ.
  return [
    (e * i - f * h) * s,
    (f * g - d * i) * s,
    (d * h - e * g) * s,
    (c * h - b * i) * s,
    (a * i - c * g) * s,
    (b * g - a * h) * s,
    (b * f - c * e) * s,
    (c * d - a * f) * s,
    (a * e - b * d) * s,
  ];
}
