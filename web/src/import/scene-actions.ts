// Save scene… and Open scene…, between the page and scene-file.ts: saving downloads the zip of the
// current link and the records of its imports; opening reads a chosen file, keeps its imports in
// the browser's store, and hands back the link to open (the app opens it as it opens any link, so
// the imports then load from the store as a link's do).
import type { ImportStore, StoredImport } from './import-store';
import { readScene, SCENE_EXTENSION, writeScene } from './scene-file';

/** Downloads the scene as `<name>.billow.zip`. */
export function downloadScene(link: string, records: readonly StoredImport[], name = 'scene'): void {
  const bytes = writeScene(link, records);
  const url = URL.createObjectURL(new Blob([bytes as Uint8Array<ArrayBuffer>], { type: 'application/zip' }));
  const anchor = document.createElement('a');
  anchor.href = url;
  anchor.download = `${name}${SCENE_EXTENSION}`;
  document.body.append(anchor);
  anchor.click();
  anchor.remove();
  // The download has started from the URL by now; a later revoke would only keep the bytes alive.
  setTimeout(() => URL.revokeObjectURL(url), 0);
}

export type OpenedScene = { ok: true; link: string; notices: string[] } | { ok: false; message: string };

/**
 * Reads a scene file and keeps its imports in `store`. A storage failure is a notice, not a failure:
 * the store keeps the records in memory, so the scene still opens. Never rejects.
 */
export async function openSceneFile(file: Pick<Blob, 'arrayBuffer'>, store: ImportStore): Promise<OpenedScene> {
  let bytes: Uint8Array;
  try {
    bytes = new Uint8Array(await file.arrayBuffer());
  } catch (error) {
    return { ok: false, message: `The scene file could not be read (${error instanceof Error ? error.message : String(error)}).` };
  }
  const result = await readScene(bytes);
  if (!result.ok) return result;
  const notices: string[] = [];
  for (const record of result.scene.records) {
    const stored = await store.put(record);
    if (!stored.ok) notices.push(stored.message);
  }
  return { ok: true, link: result.scene.link, notices };
}
