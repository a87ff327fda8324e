// The import store as a user meets it: an import survives a reload with its choices and paint, a
// full or missing storage never loses the import in use, and a damaged record is reported by name.
import { IDBFactory, IDBObjectStore } from 'fake-indexeddb';
import { afterEach, describe, expect, it, vi } from 'vitest';
import { ImportStore } from '../src/import/import-store';
import type { StoredImport } from '../src/import/import-store';
import { isSha256, sha256Hex } from '../src/import/sha256';

const HASH_A = 'a'.repeat(64);
const HASH_B = 'b'.repeat(64);

function record(sha256 = HASH_A): StoredImport {
  return {
    sha256,
    fileName: 'cape.glb',
    bytes: new Uint8Array([1, 2, 3, 250]),
    cape: {
      mesh: { index: 1, name: 'Cape' },
      uvScale: 0.75,
      rotation: 90,
      paint: { pins: new Uint8Array([1, 0, 0]), response: new Float32Array([1, 0.25, 0.5]) },
    },
    avatar: null,
  };
}

afterEach(() => {
  vi.restoreAllMocks();
});

describe('sha256Hex', () => {
  it('gives the standard digest of "abc"', async () => {
    // FIPS 180-2's first example.
    expect(await sha256Hex(new TextEncoder().encode('abc'))).toBe('ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad');
  });

  it('hashes only the bytes of a view, not its whole buffer', async () => {
    const buffer = new Uint8Array([9, 9, 97, 98, 99, 9]);
    expect(await sha256Hex(buffer.subarray(2, 5))).toBe(await sha256Hex(new TextEncoder().encode('abc')));
  });

  it('recognises its own output only', () => {
    expect(isSha256(HASH_A)).toBe(true);
    expect(isSha256(HASH_A.toUpperCase())).toBe(false);
    expect(isSha256(HASH_A.slice(1))).toBe(false);
  });
});

describe('ImportStore', () => {
  it('keeps an import with its choices and paint across a reload', async () => {
    const factory = new IDBFactory();
    const first = await ImportStore.open(factory);
    expect(first.persistent).toBe(true);
    expect((await first.put(record())).ok).toBe(true);
    first.close();

    const second = await ImportStore.open(factory);
    const found = await second.get(HASH_A);
    expect(found.ok).toBe(true);
    expect(found.value).toEqual(record());
    expect(found.value?.cape?.paint?.response).toBeInstanceOf(Float32Array);
    expect((await second.keys()).value).toEqual([HASH_A]);
  });

  it('updates how a file is used, as cape and as avatar, keeping its bytes', async () => {
    const factory = new IDBFactory();
    const store = await ImportStore.open(factory);
    await store.put(record());
    const paint = { pins: new Uint8Array([0, 0, 1]), response: new Float32Array([0, 1, 1]) };
    const cape = { ...record().cape!, rotation: 180, paint };
    const avatar = { mesh: { index: 0, name: 'Body' } };
    const updated = await store.update(HASH_A, { cape, avatar });
    expect(updated.ok).toBe(true);
    store.close();
    const reopened = await ImportStore.open(factory);
    const found = (await reopened.get(HASH_A)).value;
    expect(found?.cape).toEqual(cape);
    expect(found?.avatar).toEqual(avatar);
    expect(found?.bytes).toEqual(record().bytes);
  });

  it('answers undefined for a file it does not have, and for an update of one', async () => {
    const store = await ImportStore.open(new IDBFactory());
    expect(await store.get(HASH_B)).toEqual({ ok: true, value: undefined });
    expect(await store.update(HASH_B, { avatar: null })).toEqual({ ok: true, value: undefined });
  });

  it('deletes a record', async () => {
    const factory = new IDBFactory();
    const store = await ImportStore.open(factory);
    await store.put(record(HASH_A));
    await store.put(record(HASH_B));
    await store.delete(HASH_A);
    store.close();
    const reopened = await ImportStore.open(factory);
    expect((await reopened.keys()).value).toEqual([HASH_B]);
  });

  it('keeps the import in memory with a message when the storage is full', async () => {
    const store = await ImportStore.open(new IDBFactory());
    vi.spyOn(IDBObjectStore.prototype, 'put').mockImplementation(() => {
      throw new DOMException('quota', 'QuotaExceededError');
    });
    const outcome = await store.put(record());
    expect(outcome.ok).toBe(false);
    expect(outcome.ok ? '' : outcome.message).toMatch(/“cape\.glb” is kept until the page is closed.*storage for this site is full/);
    expect((await store.get(HASH_A)).value).toEqual(record());
  });

  it('works in memory, saying why, without IndexedDB', async () => {
    const store = await ImportStore.open(undefined);
    expect(store.persistent).toBe(false);
    expect(store.problem).toMatch(/no IndexedDB/);
    expect((await store.put(record())).ok).toBe(true);
    expect((await store.get(HASH_A)).value).toEqual(record());
  });

  it('works in memory, saying why, when the database does not open', async () => {
    const factory = new IDBFactory();
    vi.spyOn(factory, 'open').mockImplementation(() => {
      throw new DOMException('denied', 'SecurityError');
    });
    const store = await ImportStore.open(factory);
    expect(store.persistent).toBe(false);
    expect(store.problem).toMatch(/SecurityError: denied/);
  });

  it('refuses a record that is not one, naming the problem', async () => {
    const store = await ImportStore.open(new IDBFactory());
    const outcome = await store.put({ ...record(), sha256: 'not-a-hash' });
    expect(outcome).toEqual({ ok: false, value: undefined, message: 'not stored: its key is not a SHA-256' });
    const uneven = await store.put({
      ...record(),
      cape: { ...record().cape!, paint: { pins: new Uint8Array(2), response: new Float32Array(3) } },
    });
    expect(uneven.ok ? '' : uneven.message).toMatch(/pins and response differ in length/);
  });

  it('reports a damaged stored record instead of returning it', async () => {
    const factory = new IDBFactory();
    const store = await ImportStore.open(factory);
    await store.put(record());
    store.close();
    // A record written by hand (or by a damaged older build): its rotation is text.
    const db = await new Promise<IDBDatabase>((resolve) => {
      const open = factory.open('billow-imports', 1);
      open.onsuccess = () => resolve(open.result);
    });
    await new Promise<void>((resolve) => {
      const tx = db.transaction('imports', 'readwrite');
      tx.objectStore('imports').put({ ...record(), cape: { ...record().cape, rotation: 'ninety' } });
      tx.oncomplete = () => resolve();
    });
    db.close();
    const reopened = await ImportStore.open(factory);
    const found = await reopened.get(HASH_A);
    expect(found.ok).toBe(false);
    expect(found.ok ? '' : found.message).toMatch(/unreadable \(its rotation is not a number\)/);
  });
});
