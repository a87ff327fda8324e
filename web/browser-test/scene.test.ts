// Scene files in the built app: Save scene… downloads a .billow.zip of what is on screen, Open
// scene… in another page restores it (same link, bit-identical frames), and a damaged scene file
// gives a message naming the problem while the scene on screen stays.
import { readFileSync } from 'node:fs';
import { strFromU8, unzipSync } from 'fflate';
import type { Browser, Page } from 'playwright-core';
import { afterAll, afterEach, beforeAll, describe, expect, inject, it } from 'vitest';
import { launchChromium, OpenedPages, pause } from './app-driver';
import type { AppPage } from './app-driver';

/** Frames hashed to compare two pages: two seconds at 30 fps. */
const HASH_FRAMES = 60;

let browser: Browser;
const pages = new OpenedPages();

function open(hash = ''): Promise<AppPage> {
  return pages.open(browser, `${inject('baseUrl')}${hash}`);
}

async function frameHash(p: Page): Promise<string> {
  return p.evaluate((n) => window.__billow?.frameHash(n) ?? '', HASH_FRAMES);
}

async function openScene(p: Page, file: { name: string; mimeType: string; buffer: Buffer }): Promise<void> {
  const chooser = p.waitForEvent('filechooser');
  await p.getByRole('button', { name: 'Open scene…' }).click();
  await (await chooser).setFiles(file);
}

beforeAll(async () => {
  browser = await launchChromium();
});

afterEach(async () => {
  expect(await pages.closeAll(), 'console errors, page errors and dialogs').toEqual([]);
});

afterAll(async () => {
  await browser?.close();
});

describe('scene files', () => {
  it('save a scene, open it in another page: the same link and the same frames', async () => {
    // A scene that is not the default one, so opening it visibly changes the second page.
    const { page } = await open('#v=1&seed=77&gust=0.5');
    await pause(page);
    const link = new URL(page.url()).hash.slice(1);
    const download = page.waitForEvent('download');
    await page.getByRole('button', { name: 'Save scene…' }).click();
    const saved = await download;
    expect(saved.suggestedFilename()).toBe('scene.billow.zip');
    const bytes = readFileSync(await saved.path());
    const json = JSON.parse(strFromU8(unzipSync(bytes)['scene.json'])) as { link: string; files: unknown[] };
    expect(json.link).toBe(link);
    expect(json.files).toEqual([]); // the default cape: no imported files to carry
    const hash = await frameHash(page);

    const other = await open();
    await pause(other.page);
    await openScene(other.page, { name: 'scene.billow.zip', mimeType: 'application/zip', buffer: bytes });
    await expect.poll(() => new URL(other.page.url()).hash.slice(1)).toBe(link);
    expect(await frameHash(other.page)).toBe(hash);
    expect(await other.page.locator('.notice-error').count()).toBe(0);
  });

  it('says what is wrong with a damaged scene file and keeps the scene', async () => {
    const { page } = await open('#v=1&seed=78');
    await pause(page);
    const before = page.url();
    await openScene(page, { name: 'broken.billow.zip', mimeType: 'application/zip', buffer: Buffer.from('PK this is not a zip') });
    const notice = page.locator('.notice-error');
    await expect.poll(() => notice.count()).toBe(1);
    expect(await notice.textContent()).toMatch(/^This scene file cannot be opened: it is not a readable zip/);
    expect(page.url()).toBe(before);
  });
});
