// A link's imports in the running app: look each named file up in the store, load what is there,
// ask for what is not, and take the files the user then supplies when their SHA-256 is one the link
// names. Loading a file into the core (reading it, the mesh, setCape/setAvatar with the stored
// choices and paint) is the host's; this decides what to load and keeps the store up to date.
// Never rejects: storage and loading problems reach the host as messages.
import type { LinkImports } from '../links/link-imports';
import type { ImportStore, StoredImport } from './import-store';
import { recordForSupplied, resolveImports, supplyFile } from './resolve-imports';
import type { ImportToLoad, MissingImport } from './resolve-imports';
import { sha256Hex } from './sha256';

export interface LinkImportsHost {
  /** Loads one import; resolves with a message when it could not (the default stays). */
  load(item: ImportToLoad): Promise<string | undefined>;
  /** Shows (or, with an empty list, removes) the request for the missing files, with a problem line. */
  ask(missing: readonly MissingImport[], problem?: string): void;
  /** A problem worth a notice (storage failed; the import still works for this page). */
  problem(message: string): void;
}

/** A file the user gave: its name and bytes. */
export interface SuppliedFile {
  name: string;
  bytes: Uint8Array;
}

export class LinkImportsSession {
  private missing: MissingImport[] = [];

  constructor(
    private readonly store: ImportStore,
    private readonly host: LinkImportsHost,
  ) {}

  /** The files still asked for. */
  get stillMissing(): readonly MissingImport[] {
    return this.missing;
  }

  /** Opens a link's imports (undefined: none, and any earlier request goes away). */
  async open(imports: LinkImports | undefined): Promise<void> {
    const found = new Map<string, StoredImport>();
    for (const use of [imports?.cape, imports?.avatar]) {
      if (!use || found.has(use.sha256)) continue;
      const stored = await this.store.get(use.sha256);
      if (!stored.ok) this.host.problem(stored.message);
      if (stored.value) found.set(use.sha256, stored.value);
    }
    const resolved = resolveImports(imports ?? {}, found);
    this.missing = resolved.missing;
    this.host.ask(this.missing);
    for (const item of resolved.load) await this.loadOne(item);
  }

  /** Files the user chose or dropped on the request: each one the link names is stored and loaded. */
  async supply(files: readonly SuppliedFile[]): Promise<void> {
    const unmatched: string[] = [];
    for (const file of files) {
      let sha256: string;
      try {
        sha256 = await sha256Hex(file.bytes);
      } catch (error) {
        this.host.problem(`“${file.name}” could not be checked (${error instanceof Error ? error.message : String(error)})`);
        continue;
      }
      const record = recordForSupplied(this.missing, sha256, file.name, file.bytes);
      if (!record) {
        unmatched.push(file.name);
        continue;
      }
      const stored = await this.store.put(record);
      if (!stored.ok) this.host.problem(stored.message);
      const supplied = supplyFile(this.missing, record);
      this.missing = supplied.missing;
      for (const item of supplied.load) await this.loadOne(item);
    }
    const problem =
      unmatched.length > 0
        ? `${unmatched.map((n) => `“${n}”`).join(', ')} ${unmatched.length > 1 ? 'are not the files' : 'is not a file'} this link names (its contents differ).`
        : undefined;
    this.host.ask(this.missing, problem);
  }

  private async loadOne(item: ImportToLoad): Promise<void> {
    let message: string | undefined;
    try {
      message = await this.host.load(item);
    } catch (error) {
      message = `“${item.record.fileName}” could not be loaded (${error instanceof Error ? error.message : String(error)})`;
    }
    if (message !== undefined) this.host.problem(message);
  }
}
