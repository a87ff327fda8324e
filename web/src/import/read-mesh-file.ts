// One entry for every reader: the files the user gave (one mesh file, and for a .gltf its .bin and
// textures), the format told from the bytes (glb magic, JSON, else OBJ text) rather than the name,
// and the size cap applied before any parsing.
import { type ImportedMesh, ImportError, MAX_IMPORT_BYTES } from './imported-mesh';
import { isGlb, readGltf } from './read-gltf';
import { readObj } from './read-obj';

/** A file as the user gave it. */
export interface SourceFile {
  name: string;
  bytes: Uint8Array;
}

export type MeshFormat = 'glb' | 'gltf' | 'obj';

/** A mesh file read: which of the given files it was, its format and its meshes. */
export interface ReadMeshFile {
  fileName: string;
  bytes: Uint8Array;
  format: MeshFormat;
  meshes: ImportedMesh[];
}

/** The format of a file from its first bytes, or null when it is none of glb, glTF and OBJ. */
export function detectFormat(bytes: Uint8Array): MeshFormat | null {
  if (isGlb(bytes)) return 'glb';
  const head = bytes.subarray(0, 4096);
  let first = 0;
  while (
    first < head.length &&
    (head[first] === 0x20 ||
      head[first] === 0x09 ||
      head[first] === 0x0a ||
      head[first] === 0x0d ||
      head[first] === 0xef ||
      head[first] === 0xbb ||
      head[first] === 0xbf)
  )
    first++;
  if (head[first] === 0x7b) return 'gltf'; // "{"
  // OBJ is text: no control bytes other than tab, newline and carriage return.
  for (const byte of head) if (byte < 0x20 && byte !== 0x09 && byte !== 0x0a && byte !== 0x0d) return null;
  return first < head.length ? 'obj' : null;
}

/**
 * Reads the mesh file among `files` (the first that is a glb, glTF or OBJ; the others are the
 * glTF's external files). Throws ImportError naming the problem.
 */
export async function readMeshFile(files: readonly SourceFile[]): Promise<ReadMeshFile> {
  if (files.length === 0) throw new ImportError('No file was given.');
  for (const file of files) {
    if (file.bytes.length > MAX_IMPORT_BYTES) {
      throw new ImportError(
        `${file.name} is ${(file.bytes.length / 2 ** 20).toFixed(0)} MiB; files over ${MAX_IMPORT_BYTES / 2 ** 20} MiB are not imported.`,
      );
    }
  }
  const isResource = (file: SourceFile): boolean => /\.(bin|png|jpe?g|webp|ktx2)$/i.test(file.name);
  const main = files.find((file) => !isResource(file));
  if (main === undefined) {
    throw new ImportError(`${files.map((f) => f.name).join(', ')}: a .bin holds a .gltf's buffers; import it together with its .gltf.`);
  }
  if (main.bytes.length === 0) throw new ImportError(`${main.name} is empty.`);
  const format = detectFormat(main.bytes);
  if (format === null) throw new ImportError(`${main.name} is not a mesh file: it is none of glb, glTF and OBJ.`);
  const resources = new Map(files.filter((file) => file !== main).map((file) => [file.name, file.bytes] as const));
  const meshes = format === 'obj' ? readObj(main.bytes, main.name) : await readGltf(main.bytes, main.name, resources);
  return { fileName: main.name, bytes: main.bytes, format, meshes };
}
