// Scene files: what is saved opens exactly, and a damaged, tampered or incomplete scene file gives a
// message naming what is wrong instead of opening something else.
import { IDBFactory } from 'fake-indexeddb';
import { strFromU8, strToU8, unzipSync, zipSync } from 'fflate';
import { describe, expect, it } from 'vitest';
import { ImportStore } from '../src/import/import-store';
import type { StoredImport } from '../src/import/import-store';
import { openSceneFile } from '../src/import/scene-actions';
import { readScene, writeScene } from '../src/import/scene-file';
import { sha256Hex } from '../src/import/sha256';

const PARAMS = 'v=1&seed=3&e=o:0.38,1.2';

async function capeRecord(): Promise<StoredImport> {
  const bytes = strToU8('glTF pretend bytes of a cape');
  return {
    sha256: await sha256Hex(bytes),
    fileName: 'my cape.glb',
    bytes,
    cape: {
      mesh: { index: 1, name: 'Cape' },
      uvScale: 0.8,
      rotation: -90,
      paint: { pins: new Uint8Array([1, 1, 0, 0]), response: new Float32Array([1, 0.5, 0.125, 0]) },
    },
    avatar: null,
  };
}

async function avatarRecord(): Promise<StoredImport> {
  const bytes = strToU8('o hero\nv 0 0 0\n');
  return { sha256: await sha256Hex(bytes), fileName: 'hero.obj', bytes, cape: null, avatar: { mesh: { index: 0, name: 'hero' } } };
}

async function savedScene(): Promise<{ zip: Uint8Array; link: string; records: StoredImport[] }> {
  const records = [await capeRecord(), await avatarRecord()];
  const link = `${PARAMS}&cape=${records[0].sha256}&capeMesh=1&capeName=my%20cape.glb&avatar=${records[1].sha256}&avatarMesh=0`;
  return { zip: writeScene(link, records), link, records };
}

/** The zip with one entry changed (undefined removes it). */
function edited(zip: Uint8Array, name: string, change: (bytes: Uint8Array) => Uint8Array | undefined): Uint8Array {
  const entries: Record<string, Uint8Array> = unzipSync(zip);
  const next = change(entries[name]);
  const kept = Object.entries(entries).filter(([n]) => n !== name);
  return zipSync(Object.fromEntries(next === undefined ? kept : [...kept, [name, next]]));
}

function editedJson(zip: Uint8Array, change: (json: Record<string, unknown>) => void): Uint8Array {
  return edited(zip, 'scene.json', (bytes) => {
    const json = JSON.parse(strFromU8(bytes)) as Record<string, unknown>;
    change(json);
    return strToU8(JSON.stringify(json));
  });
}

async function messageOf(zip: Uint8Array): Promise<string> {
  const result = await readScene(zip);
  return result.ok ? 'opened' : result.message;
}

describe('scene files', () => {
  it('open exactly as saved: the link, the files, their choices and paint', async () => {
    const { zip, link, records } = await savedScene();
    const result = await readScene(zip);
    expect(result.ok).toBe(true);
    const { scene } = result as Extract<typeof result, { ok: true }>;
    expect(scene.link).toBe(link);
    expect(scene.records).toEqual(records);
    expect(scene.records[0].cape?.paint?.response).toBeInstanceOf(Float32Array);
    expect(scene.imports).toEqual({
      cape: { sha256: records[0].sha256, mesh: 1, name: 'my cape.glb' },
      avatar: { sha256: records[1].sha256, mesh: 0 },
    });
  });

  it('are the same bytes when saved twice, and hold a file used both ways once', async () => {
    const { zip, link, records } = await savedScene();
    expect(writeScene(link, records)).toEqual(zip);
    const both: StoredImport = { ...records[0], avatar: { mesh: { index: 0, name: 'Body' } } };
    const once = writeScene(`${PARAMS}&cape=${both.sha256}&avatar=${both.sha256}`, [both, both]);
    expect(Object.keys(unzipSync(once)).filter((n) => n.startsWith('files/'))).toEqual([`files/${both.sha256}.glb`]);
  });

  it('hold a scene without imports', async () => {
    const result = await readScene(writeScene(PARAMS, []));
    expect(result).toEqual({ ok: true, scene: { link: PARAMS, imports: {}, records: [] } });
  });

  it('refuse bytes that are not a zip, or a truncated zip', async () => {
    const { zip } = await savedScene();
    expect(await messageOf(strToU8('not a zip at all'))).toMatch(/^This scene file cannot be opened: it is not a readable zip/);
    expect(await messageOf(zip.subarray(0, zip.length - 30))).toMatch(/is not a readable zip/);
  });

  it('refuse a file whose bytes are not the ones its hash names', async () => {
    const { zip, records } = await savedScene();
    const name = `files/${records[1].sha256}.obj`;
    const tampered = edited(zip, name, (bytes) => {
      const copy = new Uint8Array(bytes);
      copy[0] ^= 1;
      return copy;
    });
    expect(await messageOf(tampered)).toMatch(new RegExp(`“${name}” \\(hero\\.obj\\) is not the file it is filed under`));
  });

  it('refuse a missing entry, naming it', async () => {
    const { zip, records } = await savedScene();
    expect(await messageOf(edited(zip, 'scene.json', () => undefined))).toBe('This scene file cannot be opened: it has no scene.json.');
    const file = `files/${records[0].sha256}.glb`;
    expect(await messageOf(edited(zip, file, () => undefined))).toBe(
      `This scene file cannot be opened: it lacks the entry “${file}” (my cape.glb).`,
    );
    const pins = `paint/${records[0].sha256}.pins`;
    expect(await messageOf(edited(zip, pins, () => undefined))).toBe(`This scene file cannot be opened: it lacks the entry “${pins}”.`);
  });

  it('refuse paint of the wrong size or outside its range', async () => {
    const { zip, records } = await savedScene();
    const pins = `paint/${records[0].sha256}.pins`;
    const response = `paint/${records[0].sha256}.response`;
    expect(await messageOf(edited(zip, pins, (b) => b.subarray(1)))).toMatch(/has 3 pins for 4 vertices/);
    expect(await messageOf(edited(zip, pins, () => new Uint8Array([1, 2, 0, 0])))).toMatch(/neither 0 nor 1/);
    expect(await messageOf(edited(zip, response, () => new Uint8Array(new Float32Array([1, 0, 0, 2]).buffer)))).toMatch(/outside 0–1/);
  });

  it('refuse scene.json that is not JSON or not a scene, naming the field', async () => {
    const { zip, records } = await savedScene();
    expect(await messageOf(edited(zip, 'scene.json', () => strToU8('{"format": ')))).toMatch(/scene\.json is not JSON/);
    expect(await messageOf(editedJson(zip, (j) => (j.format = 'other')))).toMatch(/is not a Billow scene/);
    expect(await messageOf(editedJson(zip, (j) => (j.version = 2)))).toMatch(/is version 2; this app reads version 1/);
    expect(await messageOf(editedJson(zip, (j) => ((j.files as Record<string, unknown>[])[0].size = 3)))).toMatch(
      /has \d+ bytes, scene\.json says 3/,
    );
    expect(
      await messageOf(editedJson(zip, (j) => (((j.files as Record<string, unknown>[])[0].cape as Record<string, unknown>).uvScale = -1))),
    ).toMatch(/files\[0\] has a UV scale that is not a positive number/);
    expect(await messageOf(editedJson(zip, (j) => (j.files = [(j.files as unknown[])[0]])))).toMatch(
      new RegExp(`its link uses an avatar file \\(${records[1].sha256.slice(0, 12)}…\\) the scene does not hold`),
    );
  });
});

describe('openSceneFile', () => {
  it('keeps the scene’s imports in the store and gives back its link', async () => {
    const { zip, link, records } = await savedScene();
    const store = await ImportStore.open(new IDBFactory());
    const opened = await openSceneFile(new Blob([zip as Uint8Array<ArrayBuffer>]), store);
    expect(opened).toEqual({ ok: true, link, notices: [] });
    expect((await store.get(records[0].sha256)).value).toEqual(records[0]);
    expect((await store.get(records[1].sha256)).value).toEqual(records[1]);
  });

  it('gives the reader’s message for a damaged file and stores nothing', async () => {
    const store = await ImportStore.open(new IDBFactory());
    const opened = await openSceneFile(new Blob(['PK not really']), store);
    expect(opened).toEqual({
      ok: false,
      message: expect.stringMatching(/^This scene file cannot be opened: it is not a readable zip/) as string,
    });
    expect((await store.keys()).value).toEqual([]);
  });
});
