// Wavefront .obj → ImportedMesh[]: v, vt, vn and f (v, v/vt, v//vn, v/vt/vn, negative indices),
// polygons fan-triangulated, `o` / `g` start a new mesh, `usemtl` names its material (a change of
// material inside a group starts a new mesh too). One vertex per distinct (v, vt, vn) corner, and
// its `sourceVertex` is the `v` it came from, so an export can map back to the file's vertex order.
// One pass over the text; every other statement (mtllib, s, l, p, curves) is skipped.
import { IDENTITY_MATRIX, type ImportedMesh, ImportError, MAX_IMPORT_VERTICES } from './imported-mesh';

interface Building {
  name: string;
  material: string | null;
  /** The first vertex made from each `v` (most `v` make one vertex); further (vt, vn) pairs in `corners`. */
  firstOfV: number[];
  corners: Map<string, number>;
  sourceVertex: number[];
  uvOf: number[];
  normalOf: number[];
  indices: number[];
}

/** Reads an .obj file's text into its meshes. */
export function readObj(bytes: Uint8Array, fileName: string): ImportedMesh[] {
  const text = new TextDecoder().decode(bytes);
  const v: number[] = [];
  const vt: number[] = [];
  const vn: number[] = [];
  const done: Building[] = [];
  let groupName = baseName(fileName);
  let material: string | null = null;
  let current: Building | null = null;
  let lineNumber = 0;
  let vertexTotal = 0;

  const finish = (): void => {
    if (current !== null && current.indices.length > 0) done.push(current);
    current = null;
  };

  const corner = (token: string, mesh: Building): number => {
    const slash = token.indexOf('/');
    const slash2 = slash < 0 ? -1 : token.indexOf('/', slash + 1);
    const vs = slash < 0 ? token : token.slice(0, slash);
    const ts = slash < 0 ? '' : token.slice(slash + 1, slash2 < 0 ? token.length : slash2);
    const ns = slash2 < 0 ? '' : token.slice(slash2 + 1);
    const vi = resolve(vs, v.length / 3, 'v', token);
    const ti = ts === '' ? -1 : resolve(ts, vt.length / 2, 'vt', token);
    const ni = ns === '' ? -1 : resolve(ns, vn.length / 3, 'vn', token);
    let at: number | undefined = mesh.firstOfV[vi];
    if (at !== undefined && (mesh.uvOf[at] !== ti || mesh.normalOf[at] !== ni)) at = mesh.corners.get(`${vi}/${ti}/${ni}`);
    if (at === undefined) {
      at = mesh.sourceVertex.length;
      if (++vertexTotal > MAX_IMPORT_VERTICES) {
        throw new ImportError(`${fileName} has more than ${MAX_IMPORT_VERTICES} vertices; at most that many are imported.`);
      }
      if (mesh.firstOfV[vi] !== undefined) mesh.corners.set(`${vi}/${ti}/${ni}`, at);
      else mesh.firstOfV[vi] = at;
      mesh.sourceVertex.push(vi);
      mesh.uvOf.push(ti);
      mesh.normalOf.push(ni);
    }
    return at;
  };

  const resolve = (token: string, count: number, what: string, corner: string): number => {
    const i = Number(token);
    const at = i < 0 ? count + i : i - 1;
    if (!Number.isInteger(i) || i === 0 || at < 0 || at >= count) {
      throw new ImportError(
        `${fileName} line ${lineNumber}: the face corner "${corner}" names ${what} ${token}, which is not defined before it.`,
      );
    }
    return at;
  };

  let start = 0;
  while (start <= text.length) {
    let end = text.indexOf('\n', start);
    if (end < 0) end = text.length;
    const line = text.slice(start, end).trim();
    start = end + 1;
    lineNumber++;
    if (line === '' || line.charCodeAt(0) === 0x23) continue; // "#"
    let parts = line.split(' ');
    if (parts.includes('') || line.includes('\t')) parts = line.split(/\s+/);
    const head = parts[0];
    if (head === 'v') {
      if (v.length / 3 >= MAX_IMPORT_VERTICES) {
        throw new ImportError(`${fileName} has more than ${MAX_IMPORT_VERTICES} vertices; at most that many are imported.`);
      }
      const x = Number(parts[1]),
        y = Number(parts[2]),
        z = Number(parts[3]);
      if (parts.length < 4) throw new ImportError(`${fileName} line ${lineNumber}: a vertex needs x, y and z.`);
      if (!Number.isFinite(x) || !Number.isFinite(y) || !Number.isFinite(z)) {
        throw new ImportError(`${fileName} line ${lineNumber}: vertex ${v.length / 3 + 1} has a NaN or infinite coordinate.`);
      }
      v.push(x, y, z);
    } else if (head === 'vt') {
      const s = Number(parts[1]),
        t = parts.length > 2 ? Number(parts[2]) : 0;
      if (!Number.isFinite(s) || !Number.isFinite(t)) throw new ImportError(`${fileName} line ${lineNumber}: a NaN or infinite UV.`);
      vt.push(s, t);
    } else if (head === 'vn') {
      const x = Number(parts[1]),
        y = Number(parts[2]),
        z = Number(parts[3]);
      vn.push(Number.isFinite(x) ? x : 0, Number.isFinite(y) ? y : 0, Number.isFinite(z) ? z : 0);
    } else if (head === 'f') {
      if (parts.length < 4) throw new ImportError(`${fileName} line ${lineNumber}: a face needs at least three corners.`);
      current ??= {
        name: groupName,
        material,
        firstOfV: [],
        corners: new Map(),
        sourceVertex: [],
        uvOf: [],
        normalOf: [],
        indices: [],
      };
      const mesh: Building = current;
      const first = corner(parts[1], mesh);
      let previous = corner(parts[2], mesh);
      for (let k = 3; k < parts.length; k++) {
        const next = corner(parts[k], mesh);
        mesh.indices.push(first, previous, next);
        previous = next;
      }
    } else if (head === 'o' || head === 'g') {
      finish();
      groupName = parts.slice(1).join(' ') || groupName;
    } else if (head === 'usemtl') {
      const next = parts.slice(1).join(' ') || null;
      if (next !== material && current !== null && current.indices.length > 0) finish();
      material = next;
      if (current !== null) current.material = material;
    } else if (!/^[a-z_]+$/i.test(head)) {
      throw new ImportError(`${fileName} is not an OBJ file: line ${lineNumber} starts with "${head.slice(0, 20)}".`);
    }
  }
  finish();
  if (done.length === 0) throw new ImportError(`${fileName} holds no faces: it is not a mesh.`);
  const filePositions = Float32Array.from(v);
  return done.map((mesh) => toImported(mesh, v, vt, vn, filePositions));
}

function toImported(mesh: Building, v: number[], vt: number[], vn: number[], filePositions: Float32Array): ImportedMesh {
  const n = mesh.sourceVertex.length;
  const positions = new Float32Array(3 * n);
  // A mesh has UVs (or normals) only when every one of its corners gives them.
  const hasUvs = mesh.uvOf.every((t) => t >= 0);
  const hasNormals = mesh.normalOf.every((t) => t >= 0);
  const uvs = hasUvs ? new Float32Array(2 * n) : null;
  const normals = hasNormals ? new Float32Array(3 * n) : null;
  for (let i = 0; i < n; i++) {
    const s = mesh.sourceVertex[i];
    positions.set([v[3 * s], v[3 * s + 1], v[3 * s + 2]], 3 * i);
    if (uvs !== null) uvs.set([vt[2 * mesh.uvOf[i]], vt[2 * mesh.uvOf[i] + 1]], 2 * i);
    if (normals !== null) normals.set([vn[3 * mesh.normalOf[i]], vn[3 * mesh.normalOf[i] + 1], vn[3 * mesh.normalOf[i] + 2]], 3 * i);
  }
  return {
    name: mesh.name,
    positions,
    normals,
    uvs,
    indices: Uint32Array.from(mesh.indices),
    sourceVertex: Uint32Array.from(mesh.sourceVertex),
    sourceVertexCount: v.length / 3,
    worldMatrix: [...IDENTITY_MATRIX],
    material: mesh.material,
    // Shared by the file's meshes: each one's export writes the file's whole `v` list.
    filePositions,
    skinned: false,
  };
}

function baseName(fileName: string): string {
  const name = fileName.slice(fileName.lastIndexOf('/') + 1);
  const dot = name.lastIndexOf('.');
  return dot > 0 ? name.slice(0, dot) : name;
}
