// Scene files (`.billow.zip`): a link and the imported files it names, with the choices and paints
// made for them, in one file another machine (or the bake command) opens exactly as it was saved.
//
//   scene.json                   { format, version, link, files: [...] } (below)
//   files/<sha256>.<ext>         each imported file's bytes, as imported
//   paint/<sha256>.pins          the cape's painted pins: one byte per vertex (1 pinned, 0 free)
//   paint/<sha256>.response      the cape's painted response: one little-endian f32 per vertex, 0–1
//
// The link is the address bar's hash (links.md), imports included, so opening a scene is: keep its
// files in the browser's store, then open its link. Reading trusts nothing in the zip: every entry
// the JSON names must be there, within the size caps, each file's SHA-256 must be the one it is
// filed under, and each problem is a message naming the entry. Pure apart from crypto.subtle, so it
// runs in the app and in Node (the bake command).
import { strFromU8, strToU8, unzipSync, zipSync } from 'fflate';
import type { Unzipped } from 'fflate';
import { MAX_HASH_LENGTH } from '../links/decode-link';
import { readImports } from '../links/link-imports';
import type { LinkImports } from '../links/link-imports';
import type { LinkNotice } from '../links/link-notice';
import { splitEntries } from '../links/link-v1';
import type { StoredAvatar, StoredCape, StoredImport } from './import-store';
import { isSha256, sha256Hex } from './sha256';

export const SCENE_FORMAT = 'billow-scene';
export const SCENE_VERSION = 1;
/** The file name's ending the app offers and looks for. */
export const SCENE_EXTENSION = '.billow.zip';

/** Limits a scene must keep; beyond them it is damage (or a zip bomb), not a scene. */
export const SCENE_LIMITS = {
  /** One imported file's bytes (the import's own file-size cap is below this). */
  fileBytes: 512 * 1024 * 1024,
  /** scene.json's bytes. */
  jsonBytes: 1024 * 1024,
  /** All entries together, uncompressed. */
  totalBytes: 1024 * 1024 * 1024,
  /** Vertices of a painted cape (the import's vertex cap). */
  paintVertices: 1_000_000,
  /** A link longer than this is not one Billow wrote (decode-link.ts refuses it too). */
  linkLength: MAX_HASH_LENGTH,
};

/** What scene.json holds for one imported file. */
interface SceneJsonFile {
  sha256: string;
  fileName: string;
  /** The zip entry with the bytes. */
  entry: string;
  size: number;
  cape: (Omit<StoredCape, 'paint'> & { paint: { vertices: number; pins: string; response: string } | null }) | null;
  avatar: StoredAvatar | null;
}

interface SceneJson {
  format: typeof SCENE_FORMAT;
  version: number;
  /** The link's hash (without `#`), naming the imports by hash. */
  link: string;
  files: SceneJsonFile[];
}

/** An opened scene: its link, and the records to keep in the store before the link is opened. */
export interface Scene {
  link: string;
  /** The imports the link names (links/link-imports.ts). */
  imports: LinkImports;
  records: StoredImport[];
}

export type SceneResult = { ok: true; scene: Scene } | { ok: false; message: string };

/**
 * The zip of a scene: `link` (a hash, imports included) and the records of the files it names
 * (a file used as both cape and avatar is one record, written once). The bytes are the same for the
 * same scene: entries in a fixed order with a fixed date.
 */
export function writeScene(link: string, records: readonly StoredImport[]): Uint8Array {
  // A fixed date (the zip format's earliest) so that saving twice gives the same file.
  const options = { mtime: new Date(1980, 0, 1) };
  const zippable: Record<string, [Uint8Array, { level: 0 | 6 }]> = {};
  const files: SceneJsonFile[] = [];
  const seen = new Set<string>();
  for (const record of records) {
    if (seen.has(record.sha256)) continue;
    seen.add(record.sha256);
    const entry = `files/${record.sha256}${extensionOf(record.fileName)}`;
    zippable[entry] = [record.bytes, { level: 6 }];
    let cape: SceneJsonFile['cape'] = null;
    if (record.cape) {
      const { paint, ...choices } = record.cape;
      cape = { ...choices, paint: null };
      if (paint) {
        const pins = `paint/${record.sha256}.pins`;
        const response = `paint/${record.sha256}.response`;
        zippable[pins] = [paint.pins, { level: 6 }];
        zippable[response] = [encodeF32(paint.response), { level: 6 }];
        cape.paint = { vertices: paint.pins.length, pins, response };
      }
    }
    files.push({ sha256: record.sha256, fileName: record.fileName, entry, size: record.bytes.length, cape, avatar: record.avatar });
  }
  const json: SceneJson = { format: SCENE_FORMAT, version: SCENE_VERSION, link, files };
  const ordered: Record<string, [Uint8Array, { level: 0 | 6 }]> = { 'scene.json': [strToU8(JSON.stringify(json, null, 2)), { level: 6 }] };
  for (const name of Object.keys(zippable).sort()) ordered[name] = zippable[name];
  return zipSync(ordered, options);
}

/** Opens a scene file. Never rejects: anything wrong is a message naming the entry. */
export async function readScene(bytes: Uint8Array): Promise<SceneResult> {
  let entries: Unzipped;
  let tooLarge: string | undefined;
  try {
    let total = 0;
    entries = unzipSync(bytes, {
      filter: (file) => {
        const cap = file.name === 'scene.json' ? SCENE_LIMITS.jsonBytes : SCENE_LIMITS.fileBytes;
        total += file.originalSize;
        if (file.originalSize > cap || total > SCENE_LIMITS.totalBytes) tooLarge ??= file.name;
        return tooLarge === undefined;
      },
    });
  } catch (error) {
    return fail(`it is not a readable zip (${error instanceof Error ? error.message : String(error)})`);
  }
  if (tooLarge !== undefined) return fail(`its entry “${tooLarge}” is larger than a scene allows`);

  const jsonBytes = entries['scene.json'];
  if (!jsonBytes) return fail('it has no scene.json');
  let json: unknown;
  try {
    json = JSON.parse(strFromU8(jsonBytes));
  } catch {
    return fail('its scene.json is not JSON');
  }
  const checked = checkSceneJson(json);
  if (typeof checked === 'string') return fail(`its scene.json ${checked}`);

  const records: StoredImport[] = [];
  for (const file of checked.files) {
    const data = entries[file.entry];
    if (!data) return fail(`it lacks the entry “${file.entry}” (${file.fileName})`);
    if (data.length !== file.size) return fail(`“${file.entry}” (${file.fileName}) has ${data.length} bytes, scene.json says ${file.size}`);
    let hash: string;
    try {
      hash = await sha256Hex(data);
    } catch (error) {
      return fail(`its files could not be checked (${error instanceof Error ? error.message : String(error)})`);
    }
    if (hash !== file.sha256) return fail(`“${file.entry}” (${file.fileName}) is not the file it is filed under: its SHA-256 is ${hash}`);
    let cape: StoredCape | null = null;
    if (file.cape) {
      const { paint, ...choices } = file.cape;
      cape = { ...choices, paint: null };
      if (paint) {
        const read = readPaint(entries, paint);
        if (typeof read === 'string') return fail(read);
        cape.paint = read;
      }
    }
    records.push({ sha256: file.sha256, fileName: file.fileName, bytes: data, cape, avatar: file.avatar });
  }

  const notices: LinkNotice[] = [];
  const imports = readImports(splitEntries(checked.link.replace(/^#/, '')), notices);
  if (notices.length > 0) return fail(`its link names its imports wrongly (${notices[0].field}: ${notices[0].message})`);
  for (const [kind, use] of Object.entries(imports) as [string, { sha256: string }][]) {
    if (!records.some((r) => r.sha256 === use.sha256))
      return fail(`its link uses ${kind === 'avatar' ? 'an' : 'a'} ${kind} file (${use.sha256.slice(0, 12)}…) the scene does not hold`);
  }
  return { ok: true, scene: { link: checked.link, imports, records } };
}

function fail(problem: string): SceneResult {
  return { ok: false, message: `This scene file cannot be opened: ${problem}.` };
}

function readPaint(entries: Unzipped, paint: { vertices: number; pins: string; response: string }): StoredCape['paint'] | string {
  const pins = entries[paint.pins];
  const response = entries[paint.response];
  if (!pins) return `it lacks the entry “${paint.pins}”`;
  if (!response) return `it lacks the entry “${paint.response}”`;
  if (pins.length !== paint.vertices) return `“${paint.pins}” has ${pins.length} pins for ${paint.vertices} vertices`;
  if (response.length !== 4 * paint.vertices)
    return `“${paint.response}” has ${response.length} bytes for ${paint.vertices} vertices (4 each)`;
  if (pins.some((p) => p > 1)) return `“${paint.pins}” holds a pin that is neither 0 nor 1`;
  const values = decodeF32(response);
  if (values.some((r) => !(r >= 0 && r <= 1))) return `“${paint.response}” holds a response outside 0–1`;
  return { pins: new Uint8Array(pins), response: values };
}

/** What is wrong with scene.json (a phrase following "its scene.json"), or the checked value. */
function checkSceneJson(json: unknown): SceneJson | string {
  if (!isObject(json)) return 'is not an object';
  if (json.format !== SCENE_FORMAT) return `is not a Billow scene (its format is not “${SCENE_FORMAT}”)`;
  if (json.version !== SCENE_VERSION) return `is version ${JSON.stringify(json.version)}; this app reads version ${SCENE_VERSION}`;
  if (typeof json.link !== 'string' || json.link.length > SCENE_LIMITS.linkLength) return 'has no link';
  if (!Array.isArray(json.files)) return 'lists no files';
  const files: SceneJsonFile[] = [];
  const seen = new Set<string>();
  for (const [i, raw] of (json.files as unknown[]).entries()) {
    const problem = checkFile(raw);
    if (problem) return `files[${i}] ${problem}`;
    const file = raw as SceneJsonFile;
    if (seen.has(file.sha256)) return `files[${i}] lists a file twice`;
    seen.add(file.sha256);
    files.push(file);
  }
  return { format: SCENE_FORMAT, version: SCENE_VERSION, link: json.link, files };
}

function checkFile(raw: unknown): string | undefined {
  if (!isObject(raw)) return 'is not an object';
  if (typeof raw.sha256 !== 'string' || !isSha256(raw.sha256)) return 'has no SHA-256';
  if (typeof raw.fileName !== 'string' || raw.fileName.length > 255) return 'has no file name';
  if (typeof raw.entry !== 'string' || !raw.entry.startsWith(`files/${raw.sha256}`)) return 'names no entry of its own';
  if (!isCount(raw.size, SCENE_LIMITS.fileBytes)) return 'has no size';
  if (raw.cape === undefined || raw.avatar === undefined) return 'says neither how it is used as a cape nor as an avatar';
  if (raw.avatar !== null && !(isObject(raw.avatar) && isMesh(raw.avatar.mesh))) return 'has an unreadable avatar mesh';
  if (raw.cape !== null) {
    const cape = raw.cape;
    if (!isObject(cape) || !isMesh(cape.mesh)) return 'has an unreadable cape mesh';
    if (cape.uvScale !== null && !(typeof cape.uvScale === 'number' && Number.isFinite(cape.uvScale) && cape.uvScale > 0))
      return 'has a UV scale that is not a positive number';
    if (typeof cape.rotation !== 'number' || !Number.isFinite(cape.rotation)) return 'has a rotation that is not a number';
    const paint = cape.paint;
    if (paint !== null) {
      if (!isObject(paint) || !isCount(paint.vertices, SCENE_LIMITS.paintVertices)) return 'has a paint of no readable vertex count';
      if (paint.pins !== `paint/${raw.sha256}.pins` || paint.response !== `paint/${raw.sha256}.response`)
        return 'names paint entries not its own';
    }
  }
  return undefined;
}

function isObject(value: unknown): value is Record<string, unknown> {
  return typeof value === 'object' && value !== null && !Array.isArray(value);
}

function isCount(value: unknown, max: number): value is number {
  return typeof value === 'number' && Number.isInteger(value) && value >= 0 && value <= max;
}

function isMesh(value: unknown): boolean {
  return isObject(value) && isCount(value.index, 65_535) && typeof value.name === 'string';
}

/** `.glb`, `.gltf` or `.obj` as the file had it (lower case), else nothing: the entry's name is for people. */
function extensionOf(fileName: string): string {
  const match = /\.(glb|gltf|obj)$/i.exec(fileName);
  return match ? `.${match[1].toLowerCase()}` : '';
}

function encodeF32(values: Float32Array): Uint8Array {
  const out = new Uint8Array(values.length * 4);
  const view = new DataView(out.buffer);
  for (let i = 0; i < values.length; i++) view.setFloat32(4 * i, values[i], true);
  return out;
}

function decodeF32(bytes: Uint8Array): Float32Array {
  const out = new Float32Array(bytes.length / 4);
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  for (let i = 0; i < out.length; i++) out[i] = view.getFloat32(4 * i, true);
  return out;
}
