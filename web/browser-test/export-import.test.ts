// The Export dialog on an imported cape: the export worker bakes the scene the app shows (its own
// core set up with the app's imports), not the default cape.
import type { Browser, Page } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { makeFixtures } from '../test/fixtures/make-fixtures';
import { launchChromium, pagePerTest } from './app-driver';

let browser: Browser;
let fixtures: Map<string, Uint8Array>;

beforeAll(async () => {
  browser = await launchChromium();
  fixtures = await makeFixtures();
});

afterAll(async () => {
  await browser?.close();
});

describe('export of an imported cape', () => {
  let page: Page;
  pagePerTest(
    () => browser,
    (app) => (page = app.page),
  );

  it("bakes the imported cape in the worker: the file has the cape's vertices", async () => {
    await page.setInputFiles('#import-input', [
      { name: 'cape-seams.glb', mimeType: 'application/octet-stream', buffer: Buffer.from(fixtures.get('cape-seams.glb')!) },
    ]);
    await page.waitForSelector('.import-panel[data-state="done"]', { timeout: 60_000 });
    await page.locator('.panel-action', { hasText: 'Export' }).click();
    const dialog = page.locator('[role="dialog"]', { hasText: 'Export animation' });
    await expect.poll(() => dialog.isVisible()).toBe(true);
    await dialog.locator('select').first().selectOption('pc2');
    await dialog.getByLabel('Frames', { exact: true }).fill('4');
    await dialog.getByRole('button', { name: 'Export', exact: true }).click();
    // The seam cape: 9 × 11 grid vertices, its middle column twice (two UV islands); the default
    // cape has thousands, so this count says which cape the worker baked.
    await expect.poll(() => dialog.textContent(), { timeout: 60_000 }).toMatch(/· 110 vertices × 4 frames/);
  });
});
