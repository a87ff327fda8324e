// A link's imports in the app: stored files load with their choices, missing ones are asked for by
// name, a supplied file loads only when its SHA-256 is the link's, and it is then kept for reloads.
import { IDBFactory } from 'fake-indexeddb';
import { describe, expect, it } from 'vitest';
import { ImportStore } from '../src/import/import-store';
import type { StoredImport } from '../src/import/import-store';
import { LinkImportsSession } from '../src/import/link-imports-session';
import type { LinkImportsHost } from '../src/import/link-imports-session';
import type { ImportToLoad, MissingImport } from '../src/import/resolve-imports';
import { sha256Hex } from '../src/import/sha256';

const CAPE_BYTES = new TextEncoder().encode('the cape file');
const OTHER_BYTES = new TextEncoder().encode('some other file');

class Host implements LinkImportsHost {
  loaded: ImportToLoad[] = [];
  asked: { missing: readonly MissingImport[]; problem?: string }[] = [];
  problems: string[] = [];
  failLoad: string | undefined;
  load(item: ImportToLoad): Promise<string | undefined> {
    this.loaded.push(item);
    return Promise.resolve(this.failLoad);
  }
  ask(missing: readonly MissingImport[], problem?: string): void {
    this.asked.push({ missing, problem });
  }
  problem(message: string): void {
    this.problems.push(message);
  }
}

async function storedCape(): Promise<StoredImport> {
  return {
    sha256: await sha256Hex(CAPE_BYTES),
    fileName: 'cape.glb',
    bytes: CAPE_BYTES,
    cape: { mesh: { index: 0, name: 'Cape' }, uvScale: 0.5, rotation: 90, paint: null },
    avatar: null,
  };
}

describe('LinkImportsSession', () => {
  it('loads a stored file with its choices, asking for nothing', async () => {
    const store = await ImportStore.open(new IDBFactory());
    const record = await storedCape();
    await store.put(record);
    const host = new Host();
    await new LinkImportsSession(store, host).open({ cape: { sha256: record.sha256, mesh: 0 } });
    expect(host.loaded).toEqual([{ kind: 'cape', record, mesh: 0, cape: record.cape }]);
    expect(host.asked).toEqual([{ missing: [], problem: undefined }]);
    expect(host.problems).toEqual([]);
  });

  it('asks for a missing file, refuses another file, takes the right one and keeps it across a reload', async () => {
    const factory = new IDBFactory();
    const store = await ImportStore.open(factory);
    const sha256 = await sha256Hex(CAPE_BYTES);
    const host = new Host();
    const session = new LinkImportsSession(store, host);
    await session.open({ cape: { sha256, mesh: 1, name: 'cape.glb' } });
    expect(host.loaded).toEqual([]);
    expect(host.asked[0].missing.map((m) => m.label)).toEqual(['“cape.glb”']);

    await session.supply([{ name: 'wrong.glb', bytes: OTHER_BYTES }]);
    expect(host.loaded).toEqual([]);
    expect(host.asked.at(-1)?.problem).toBe('“wrong.glb” is not a file this link names (its contents differ).');
    expect(session.stillMissing).toHaveLength(1);

    await session.supply([{ name: 'renamed.glb', bytes: CAPE_BYTES }]);
    expect(host.loaded.map((l) => [l.kind, l.mesh, l.record.fileName])).toEqual([['cape', 1, 'renamed.glb']]);
    expect(host.asked.at(-1)).toEqual({ missing: [], problem: undefined });
    store.close();

    const reloaded = new Host();
    await new LinkImportsSession(await ImportStore.open(factory), reloaded).open({ cape: { sha256, mesh: 1 } });
    expect(reloaded.loaded.map((l) => l.record.fileName)).toEqual(['renamed.glb']);
  });

  it('passes on a load that failed as a problem', async () => {
    const store = await ImportStore.open(new IDBFactory());
    const record = await storedCape();
    await store.put(record);
    const host = new Host();
    host.failLoad = '“cape.glb” has no UVs';
    await new LinkImportsSession(store, host).open({ cape: { sha256: record.sha256, mesh: 0 } });
    expect(host.problems).toEqual(['“cape.glb” has no UVs']);
  });

  it('removes an earlier request when a link without imports opens', async () => {
    const store = await ImportStore.open(new IDBFactory());
    const host = new Host();
    const session = new LinkImportsSession(store, host);
    await session.open({ avatar: { sha256: 'd'.repeat(64), mesh: 0 } });
    await session.open(undefined);
    expect(host.asked.map((a) => a.missing.length)).toEqual([1, 0]);
  });
});
