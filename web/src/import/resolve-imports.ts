// What a link's imports mean in this browser: which stored files to load (with the choices and
// paint kept for them) and which files to ask the user for. Pure: the app reads the store, this
// decides, so the rules are tested without IndexedDB or a page.
//
// The rules: a file the browser has is loaded with the link's mesh; its stored cape choices (UV
// scale, rotation, paint) are used when they were made on that same mesh, since a paint is per
// vertex of one mesh. A file it lacks is asked for by name (the link's `…Name=`, else the stored
// name, else the start of its hash) while the default cape (or the mannequin) shows; a file the user
// then supplies is taken when its SHA-256 is the one the link names.
import type { LinkImport, LinkImports } from '../links/link-imports';
import type { StoredCape, StoredImport } from './import-store';

export type ImportKind = 'cape' | 'avatar';

/** A stored file to load for a link. */
export interface ImportToLoad {
  kind: ImportKind;
  record: StoredImport;
  /** The mesh the link names. */
  mesh: number;
  /** The cape's choices kept for that mesh (null: the core's defaults, no paint). Avatars: null. */
  cape: StoredCape | null;
}

/** A file the link names that this browser lacks. */
export interface MissingImport {
  kind: ImportKind;
  sha256: string;
  mesh: number;
  /** How to name it to the user: its file name when known, else `file 1a2b3c4d5e6f…`. */
  label: string;
}

export interface ResolvedImports {
  load: ImportToLoad[];
  missing: MissingImport[];
}

const KINDS: readonly ImportKind[] = ['cape', 'avatar'];

/** Decides what to load and what to ask for; `found` holds the store's records by hash. */
export function resolveImports(imports: LinkImports, found: ReadonlyMap<string, StoredImport>): ResolvedImports {
  const load: ImportToLoad[] = [];
  const missing: MissingImport[] = [];
  for (const kind of KINDS) {
    const use = imports[kind];
    if (!use) continue;
    const record = found.get(use.sha256);
    if (record) load.push(toLoad(kind, use, record));
    else missing.push({ kind, sha256: use.sha256, mesh: use.mesh, label: labelOf(use) });
  }
  return { load, missing };
}

/**
 * A file the user supplied for the missing ones: what it now lets the app load (both uses when the
 * link names the same file as cape and avatar), and what is still missing. A file whose hash no
 * missing entry names loads nothing, and `matched` is false so the app can say so.
 */
export function supplyFile(
  missing: readonly MissingImport[],
  record: StoredImport,
): { matched: boolean; load: ImportToLoad[]; missing: MissingImport[] } {
  const load: ImportToLoad[] = [];
  const still: MissingImport[] = [];
  for (const m of missing) {
    if (m.sha256 === record.sha256) load.push(toLoad(m.kind, { sha256: m.sha256, mesh: m.mesh }, record));
    else still.push(m);
  }
  return { matched: load.length > 0, load, missing: still };
}

/**
 * A new store record for a supplied file the browser did not have: used the ways the missing
 * entries with its hash name (cape, avatar or both), with the link's mesh and the core's defaults
 * for everything else (the mesh's name is filled in once the file is read). Undefined when no
 * missing entry names `sha256`.
 */
export function recordForSupplied(
  missing: readonly MissingImport[],
  sha256: string,
  fileName: string,
  bytes: Uint8Array,
): StoredImport | undefined {
  const uses = missing.filter((m) => m.sha256 === sha256);
  if (uses.length === 0) return undefined;
  const cape = uses.find((m) => m.kind === 'cape');
  const avatar = uses.find((m) => m.kind === 'avatar');
  return {
    sha256,
    fileName,
    bytes,
    cape: cape ? { mesh: { index: cape.mesh, name: '' }, uvScale: null, rotation: 0, paint: null } : null,
    avatar: avatar ? { mesh: { index: avatar.mesh, name: '' } } : null,
  };
}

/** The notice for the files a link names that this browser lacks. */
export function missingNotice(missing: readonly MissingImport[]): string {
  const parts = missing.map((m) => `the ${m.kind} ${m.label}`);
  const defaults = missing.map((m) => (m.kind === 'cape' ? 'the default cape' : 'the mannequin'));
  return `This link uses ${parts.join(' and ')}, which this browser does not have. Drop ${missing.length > 1 ? 'the files' : 'the file'} here or choose ${missing.length > 1 ? 'them' : 'it'}; ${defaults.join(' and ')} ${missing.length > 1 ? 'show' : 'shows'} meanwhile.`;
}

function toLoad(kind: ImportKind, use: LinkImport, record: StoredImport): ImportToLoad {
  const cape = kind === 'cape' && record.cape?.mesh.index === use.mesh ? record.cape : null;
  return { kind, record, mesh: use.mesh, cape };
}

function labelOf(use: LinkImport): string {
  return use.name !== undefined ? `“${use.name}”` : `file ${use.sha256.slice(0, 12)}…`;
}
