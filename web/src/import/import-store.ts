// Imported files kept across reloads: an IndexedDB object store keyed by each file's SHA-256, one
// record per file holding its bytes and what the user chose for it (the mesh, the UV scale, the
// pattern's rotation) and the paints made on it (pins and response per vertex of the chosen mesh).
// Links name imports by hash, so a reload or a link finds its files here.
//
// Storage can fail in ordinary use (private windows without IndexedDB, a full quota, a database
// another tab keeps open at an older version). None of that may lose what the user is doing: every
// record is also kept in memory for the page's lifetime, each call resolves (never rejects) with a
// message naming what failed, and the app goes on with the in-memory copy.
import { isSha256 } from './sha256';

/** The database and object store names; the version changes only with the record's layout. */
export const IMPORT_DB_NAME = 'billow-imports';
const DB_VERSION = 1;
const STORE = 'imports';

/** Pins (1 = pinned, 0 = free) and response (0–1) per vertex of the cape's mesh, as painted. */
export interface StoredPaint {
  pins: Uint8Array;
  response: Float32Array;
}

/** The mesh used from a file: its index among the reader's meshes and its name. */
export interface StoredMeshChoice {
  index: number;
  name: string;
}

/** How a file is used as the cape. */
export interface StoredCape {
  mesh: StoredMeshChoice;
  /** Metres per UV unit the user chose; null = the median ratio the core measures. */
  uvScale: number | null;
  /** The pattern view's rotation in degrees (UV layouts are not always upright). */
  rotation: number;
  /** The pins and response painted on `mesh`, or null when nothing was painted (the core's defaults hold). */
  paint: StoredPaint | null;
}

/** How a file is used as the avatar. */
export interface StoredAvatar {
  mesh: StoredMeshChoice;
}

/**
 * One imported file and the choices made for it. A file modelled with both the cape and the
 * character in it is one record used both ways, so each use has its own choices.
 */
export interface StoredImport {
  /** The bytes' SHA-256 (hex): the record's key. */
  sha256: string;
  fileName: string;
  bytes: Uint8Array;
  cape: StoredCape | null;
  avatar: StoredAvatar | null;
}

/** What a store call did: `message` names the failure when storage did not keep the change. */
export type StoreOutcome<T> = { ok: true; value: T } | { ok: false; value: T; message: string };

export class ImportStore {
  private readonly memory = new Map<string, StoredImport>();

  private constructor(
    private readonly db: IDBDatabase | undefined,
    /** Why the store keeps records in memory only (undefined when IndexedDB is in use). */
    readonly problem: string | undefined,
  ) {}

  /**
   * Opens the store; with no IndexedDB (or one that fails to open) it works in memory only and says
   * why in `problem`. Never rejects.
   */
  static async open(factory: IDBFactory | undefined = globalThis.indexedDB, name = IMPORT_DB_NAME): Promise<ImportStore> {
    if (!factory) return new ImportStore(undefined, 'this browser has no IndexedDB; imports are kept until the page is closed');
    try {
      const db = await openDatabase(factory, name);
      return new ImportStore(db, undefined);
    } catch (error) {
      return new ImportStore(
        undefined,
        `the browser's storage could not be opened (${describeError(error)}); imports are kept until the page is closed`,
      );
    }
  }

  /** Whether records survive a reload. */
  get persistent(): boolean {
    return this.db !== undefined;
  }

  /** Stores (or replaces) a record. The in-memory copy is kept whatever storage says. */
  async put(record: StoredImport): Promise<StoreOutcome<void>> {
    const problem = checkRecord(record);
    if (problem) return { ok: false, value: undefined, message: `not stored: ${problem}` };
    this.memory.set(record.sha256, record);
    return this.write((store) => store.put(toStored(record)), `“${record.fileName}”`);
  }

  /** The record of a file, or undefined when neither memory nor storage has it. */
  async get(sha256: string): Promise<StoreOutcome<StoredImport | undefined>> {
    const inMemory = this.memory.get(sha256);
    if (inMemory || !this.db) return { ok: true, value: inMemory };
    try {
      const raw: unknown = await request<unknown>(this.db.transaction(STORE, 'readonly').objectStore(STORE).get(sha256));
      if (raw === undefined) return { ok: true, value: undefined };
      const record = fromStored(raw);
      if (typeof record === 'string')
        return { ok: false, value: undefined, message: `the stored import ${sha256.slice(0, 12)}… is unreadable (${record})` };
      this.memory.set(sha256, record);
      return { ok: true, value: record };
    } catch (error) {
      return { ok: false, value: undefined, message: `the browser's storage could not be read (${describeError(error)})` };
    }
  }

  /**
   * Changes how a stored file is used (its cape choices and paint, its avatar choice; the bytes stay). Resolves with the updated
   * record, or undefined when there is no record of that hash.
   */
  async update(sha256: string, change: Partial<Pick<StoredImport, 'cape' | 'avatar'>>): Promise<StoreOutcome<StoredImport | undefined>> {
    const found = await this.get(sha256);
    if (!found.value) return found;
    const record = { ...found.value, ...change };
    const stored = await this.put(record);
    return stored.ok ? { ok: true, value: record } : { ok: false, value: record, message: stored.message };
  }

  /** Forgets a record. */
  async delete(sha256: string): Promise<StoreOutcome<void>> {
    this.memory.delete(sha256);
    return this.write((store) => store.delete(sha256), `the import ${sha256.slice(0, 12)}…`);
  }

  /** The hashes the browser keeps (storage and memory). */
  async keys(): Promise<StoreOutcome<string[]>> {
    const keys = new Set(this.memory.keys());
    if (!this.db) return { ok: true, value: [...keys].sort() };
    try {
      const stored = await request(this.db.transaction(STORE, 'readonly').objectStore(STORE).getAllKeys());
      for (const key of stored) if (typeof key === 'string') keys.add(key);
      return { ok: true, value: [...keys].sort() };
    } catch (error) {
      return { ok: false, value: [...keys].sort(), message: `the browser's storage could not be read (${describeError(error)})` };
    }
  }

  close(): void {
    this.db?.close();
  }

  private async write(change: (store: IDBObjectStore) => IDBRequest, what: string): Promise<StoreOutcome<void>> {
    if (!this.db) return { ok: true, value: undefined };
    try {
      const tx = this.db.transaction(STORE, 'readwrite');
      change(tx.objectStore(STORE));
      await transactionDone(tx);
      return { ok: true, value: undefined };
    } catch (error) {
      const quota = error instanceof DOMException && error.name === 'QuotaExceededError';
      const why = quota ? "the browser's storage for this site is full" : `the browser's storage failed (${describeError(error)})`;
      return { ok: false, value: undefined, message: `${what} is kept until the page is closed but not across reloads: ${why}` };
    }
  }
}

// --- IndexedDB as promises ------------------------------------------------------------------------

function openDatabase(factory: IDBFactory, name: string): Promise<IDBDatabase> {
  return new Promise((resolve, reject) => {
    const open = factory.open(name, DB_VERSION);
    open.onupgradeneeded = () => {
      if (!open.result.objectStoreNames.contains(STORE)) open.result.createObjectStore(STORE, { keyPath: 'sha256' });
    };
    open.onsuccess = () => {
      // Another tab upgrading later must not wait on this one forever.
      open.result.onversionchange = () => open.result.close();
      resolve(open.result);
    };
    open.onerror = () => reject(open.error ?? new Error('open failed'));
    open.onblocked = () => reject(new Error('another Billow tab keeps an older version open'));
  });
}

function request<T>(req: IDBRequest<T>): Promise<T> {
  return new Promise((resolve, reject) => {
    req.onsuccess = () => resolve(req.result);
    req.onerror = () => reject(req.error ?? new Error('request failed'));
  });
}

function transactionDone(tx: IDBTransaction): Promise<void> {
  return new Promise((resolve, reject) => {
    tx.oncomplete = () => resolve();
    tx.onerror = () => reject(tx.error ?? new Error('transaction failed'));
    tx.onabort = () => reject(tx.error ?? new Error('transaction aborted'));
  });
}

function describeError(error: unknown): string {
  if (error instanceof Error || error instanceof DOMException)
    return error.name && error.name !== 'Error' ? `${error.name}: ${error.message}` : error.message;
  return String(error);
}

// --- the record's layout --------------------------------------------------------------------------

/** What is wrong with a record, or undefined. Checked on writing and on reading back. */
function checkRecord(r: StoredImport): string | undefined {
  if (!isSha256(r.sha256)) return 'its key is not a SHA-256';
  if (typeof r.fileName !== 'string') return 'it has no file name';
  if (!(r.bytes instanceof Uint8Array)) return 'it has no bytes';
  if (r.cape === undefined || r.avatar === undefined) return 'it says neither how it is used as a cape nor as an avatar';
  if (r.avatar !== null && !isMeshChoice(r.avatar.mesh)) return 'its avatar mesh is unreadable';
  if (r.cape !== null) {
    const { mesh, uvScale, rotation, paint } = r.cape;
    if (!isMeshChoice(mesh)) return 'its cape mesh is unreadable';
    if (uvScale !== null && !(Number.isFinite(uvScale) && uvScale > 0)) return 'its UV scale is not a positive number';
    if (!Number.isFinite(rotation)) return 'its rotation is not a number';
    if (paint !== null) {
      if (!(paint.pins instanceof Uint8Array) || !(paint.response instanceof Float32Array)) return 'its paint is unreadable';
      if (paint.pins.length !== paint.response.length) return 'its pins and response differ in length';
    }
  }
  return undefined;
}

function isMeshChoice(mesh: StoredMeshChoice | undefined): boolean {
  return typeof mesh === 'object' && mesh !== null && Number.isInteger(mesh.index) && mesh.index >= 0 && typeof mesh.name === 'string';
}

/** Stored as plain fields; the typed arrays go through the structured clone as they are. */
function toStored(r: StoredImport): StoredImport {
  return {
    sha256: r.sha256,
    fileName: r.fileName,
    bytes: r.bytes,
    cape: r.cape && {
      mesh: { index: r.cape.mesh.index, name: r.cape.mesh.name },
      uvScale: r.cape.uvScale,
      rotation: r.cape.rotation,
      paint: r.cape.paint && { pins: r.cape.paint.pins, response: r.cape.paint.response },
    },
    avatar: r.avatar && { mesh: { index: r.avatar.mesh.index, name: r.avatar.mesh.name } },
  };
}

function fromStored(raw: unknown): StoredImport | string {
  if (typeof raw !== 'object' || raw === null) return 'not a record';
  const record = raw as StoredImport;
  return checkRecord(record) ?? toStored(record);
}
