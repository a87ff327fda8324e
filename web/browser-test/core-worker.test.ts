// The core in its worker, in the built app: it reports its memory to the test hook; a trap in the
// core and a lost WebGL context each give a message and Reload, and Reload brings back the same
// scene (the link and the imported cape kept in the browser).
import type { Browser, Page } from 'playwright-core';
import { afterAll, afterEach, beforeAll, describe, expect, inject, it } from 'vitest';
import { makeFixtures } from '../test/fixtures/make-fixtures';
import { launchChromium, OpenedPages, pause } from './app-driver';

let browser: Browser;
let fixtures: Map<string, Uint8Array>;
const pages = new OpenedPages();

beforeAll(async () => {
  browser = await launchChromium();
  fixtures = await makeFixtures();
});

afterEach(async () => {
  expect(await pages.closeAll(), 'console errors, page errors and dialogs').toEqual([]);
});

afterAll(async () => {
  await browser?.close();
});

function frameHash(page: Page, frames: number): Promise<string> {
  return page.evaluate((n) => window.__billow!.frameHash(n), frames);
}

describe('the core worker', () => {
  it('reports the worker’s memory for long-run measurements', async () => {
    const { page } = await pages.open(browser, inject('baseUrl'));
    const memory = await page.evaluate(() => window.__billow!.memory());
    // At least the wasm memory's first 64 KiB page.
    expect(memory.wasmBytes).toBeGreaterThanOrEqual(65_536);
  }, 300_000);
});

describe('failures keep the work', () => {
  it('a trap in the core shows a message and Reload; Reload restores the same link, imported cape and frames', async () => {
    const { page, problems } = await pages.open(browser, inject('baseUrl'));
    await page.setInputFiles('#import-input', {
      name: 'cape-seams.glb',
      mimeType: 'application/octet-stream',
      buffer: Buffer.from(fixtures.get('cape-seams.glb')!),
    });
    await page.waitForSelector('.import-panel[data-state="done"]', { timeout: 60_000 });
    // The link names the stored file once it is kept (its hash computed).
    await page.waitForFunction(() => window.__billow!.link().includes('cape='), undefined, { timeout: 60_000 });
    await pause(page);
    const link = await page.evaluate(() => window.__billow!.link());
    const hash = await frameHash(page, 30);

    await page.evaluate(() => window.__billow!.trap());
    const failure = page.locator('[data-testid="failure"]');
    await failure.waitFor({ timeout: 30_000 });
    expect(await failure.textContent()).toContain('The Billow core stopped');
    // The trap is reported as the page's own message, not an uncaught error.
    expect(problems).toEqual([]);

    await Promise.all([page.waitForEvent('load'), page.locator('[data-testid="reload"]').click()]);
    await page.waitForSelector('body[data-state="ready"]', { timeout: 60_000 });
    await expect.poll(() => page.evaluate(() => window.__billow!.imports().cape), { timeout: 60_000 }).toBe('Cape');
    expect(await page.evaluate(() => window.__billow!.link())).toBe(link);
    expect(await frameHash(page, 30)).toBe(hash);
    expect(await failure.count()).toBe(0);
  }, 300_000);

  it('a lost WebGL context shows a message and Reload; Reload opens the same scene', async () => {
    const { page } = await pages.open(browser, `${inject('baseUrl')}#v=1&seed=77&gust=0.5`);
    await pause(page);
    const link = await page.evaluate(() => window.__billow!.link());
    const hash = await frameHash(page, 10);
    await page.evaluate(() => {
      const canvas = document.getElementById('cape-canvas') as HTMLCanvasElement;
      const gl = canvas.getContext('webgl2');
      gl?.getExtension('WEBGL_lose_context')?.loseContext();
    });
    const failure = page.locator('[data-testid="failure"]');
    await failure.waitFor({ timeout: 30_000 });
    expect(await failure.textContent()).toContain('lost its GPU context');
    await Promise.all([page.waitForEvent('load'), page.locator('[data-testid="reload"]').click()]);
    await page.waitForSelector('body[data-state="ready"]', { timeout: 60_000 });
    expect(await page.evaluate(() => window.__billow!.link())).toBe(link);
    expect(await frameHash(page, 10)).toBe(hash);
  }, 300_000);
});
