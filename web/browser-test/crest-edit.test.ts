// Crest edits in the built app: a link's edit whose peak is not alive at its frame is named in a
// notice, and kept (in the scene and in the address bar), never deleted.
import type { Browser } from 'playwright-core';
import { afterAll, afterEach, beforeAll, describe, expect, inject, it } from 'vitest';
import { launchChromium, OpenedPages } from './app-driver';

let browser: Browser;
const pages = new OpenedPages();

beforeAll(async () => {
  browser = await launchChromium();
});

afterEach(async () => {
  expect(await pages.closeAll(), 'console errors, page errors and dialogs').toEqual([]);
});

afterAll(async () => {
  await browser?.close();
});

describe('crest edits', () => {
  it('names a link’s edit of a peak not alive at its frame, and keeps it', async () => {
    const { page: first } = await pages.open(browser, inject('baseUrl'));
    const hash = await first.evaluate(() => location.hash);
    const edit = '0.999999999@30:0.1,0:0:0:12';
    const { page } = await pages.open(browser, `${inject('baseUrl')}${hash}&c=${edit}`);
    const notice = page.locator('.notice', { hasText: 'crest edit at frame 30 (emitter 1, peak 999999999)' });
    await expect.poll(() => notice.count()).toBe(1);
    expect(await notice.textContent()).toContain('edits nothing: its peak is not alive at that frame under these parameters');
    expect(await page.evaluate(() => location.hash)).toContain(`&c=${edit}`);
  });
});
