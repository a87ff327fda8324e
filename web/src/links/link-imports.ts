// The imports a version-1 link names: the user's cape and avatar files by their SHA-256, the mesh
// used from each, and the file's name (so a browser that lacks the file can ask for it by name).
//
//   …&e=…&cape=<sha256 hex>&capeMesh=0&capeName=my%20cape.glb&avatar=<sha256 hex>&avatarMesh=2&avatarName=hero.glb
//
// The keys are written only when an import is in use, after every parameter, so a link of the
// default cape is exactly what it always was. The files and their paints are not in the link: the
// browser keeps them (import-store.ts), and a scene file carries them (scene-file.ts).
import { isSha256 } from '../import/sha256';
import type { Entry } from './link-v1';
import { percentDecode, quote } from './link-notice';
import type { LinkNotice } from './link-notice';

/** One file a link names. */
export interface LinkImport {
  sha256: string;
  /** Index of the mesh used among the file's meshes (0 when the file has one). */
  mesh: number;
  /** The file's name, when the link has it: for asking the user for a file this browser lacks. */
  name?: string;
}

/** The imports a link names; a kind absent uses the default cape (or the mannequin). */
export interface LinkImports {
  cape?: LinkImport;
  avatar?: LinkImport;
}

const KINDS = ['cape', 'avatar'] as const;
type Kind = (typeof KINDS)[number];

/** A file has at most this many meshes worth picking by index; larger indices are damage. */
const MAX_MESH_INDEX = 65_535;
/** File names are kept to this many characters (file systems allow 255). */
const MAX_NAME_LENGTH = 255;

/** The link keys a kind uses. */
function keysOf(kind: Kind): { hash: string; mesh: string; name: string } {
  return { hash: kind, mesh: `${kind}Mesh`, name: `${kind}Name` };
}

/** Whether `key` is one of the import keys (they are not parameters). */
export function isImportKey(key: string): boolean {
  return KINDS.some((kind) => Object.values(keysOf(kind)).includes(key));
}

/** The `key=value` parts naming the imports, in link order; none for no imports. */
export function encodeImports(imports: LinkImports | undefined): string[] {
  const parts: string[] = [];
  for (const kind of KINDS) {
    const use = imports?.[kind];
    if (!use) continue;
    const keys = keysOf(kind);
    parts.push(`${keys.hash}=${use.sha256}`, `${keys.mesh}=${use.mesh}`);
    if (use.name !== undefined) parts.push(`${keys.name}=${encodeURIComponent(use.name)}`);
  }
  return parts;
}

/**
 * The imports among a link's entries. A hash that is not a SHA-256 drops that import (the default
 * shows) with a notice; a bad mesh index falls back to the first mesh; a mesh or name without a
 * hash is ignored. Never throws.
 */
export function readImports(entries: Entry[], notices: LinkNotice[]): LinkImports {
  const imports: LinkImports = {};
  for (const kind of KINDS) {
    const keys = keysOf(kind);
    const hash = first(entries, keys.hash, notices);
    const mesh = first(entries, keys.mesh, notices);
    const name = first(entries, keys.name, notices);
    if (hash === undefined) {
      for (const [key, raw] of [
        [keys.mesh, mesh],
        [keys.name, name],
      ] as const) {
        if (raw !== undefined) notices.push({ field: key, message: `the link names no ${kind} file (no ${keys.hash}=); ignored` });
      }
      continue;
    }
    const sha256 = (percentDecode(hash) ?? hash).toLowerCase();
    if (!isSha256(sha256)) {
      notices.push({
        field: keys.hash,
        message: `${quote(percentDecode(hash) ?? hash)} is not a file's SHA-256 (64 hex digits); ${kind === 'cape' ? 'showing the default cape' : 'showing the mannequin'}`,
      });
      continue;
    }
    const use: LinkImport = { sha256, mesh: 0 };
    if (mesh !== undefined) {
      const index = /^\d{1,6}$/.test(mesh) ? Number(mesh) : NaN;
      if (Number.isInteger(index) && index <= MAX_MESH_INDEX) use.mesh = index;
      else notices.push({ field: keys.mesh, message: `${quote(percentDecode(mesh) ?? mesh)} is not a mesh number; used the first mesh` });
    }
    if (name !== undefined) {
      const decoded = percentDecode(name);
      // Control characters would garble the notice that shows the name; the rest is shown as text.
      // eslint-disable-next-line no-control-regex
      const clean = decoded?.replace(/[\u0000-\u001f\u007f]/g, '').slice(0, MAX_NAME_LENGTH);
      if (clean) use.name = clean;
      else notices.push({ field: keys.name, message: `${quote(name)} is not a file name; the file is named by its hash` });
    }
    imports[kind] = use;
  }
  return imports;
}

/** The raw value of the first entry with `key`, with a notice for each repeat. */
function first(entries: Entry[], key: string, notices: LinkNotice[]): string | undefined {
  const found = entries.filter((e) => e.key === key);
  if (found.length > 1) notices.push({ field: key, message: 'appears twice in the link; used the first' });
  return found[0]?.raw;
}
