// The Export dialog's USD format: the export worker writes a .usda of the scene the app shows, and
// Save hands over that file.
import { readFile } from 'node:fs/promises';
import type { Browser, Page } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { launchChromium, pagePerTest } from './app-driver';

let browser: Browser;

beforeAll(async () => {
  browser = await launchChromium();
});

afterAll(async () => {
  await browser?.close();
});

describe('USD export from the dialog', () => {
  let page: Page;
  pagePerTest(
    () => browser,
    (app) => (page = app.page),
  );

  it('exports the default cape as a .usda and saves it', async () => {
    await page.locator('.panel-action', { hasText: 'Export' }).click();
    const dialog = page.locator('[role="dialog"]', { hasText: 'Export animation' });
    await expect.poll(() => dialog.isVisible()).toBe(true);
    await dialog.locator('select').first().selectOption('usd');
    await dialog.getByLabel('Frames', { exact: true }).fill('3');
    // USD has no quantisation; the mannequin can go with it.
    expect(await dialog.getByLabel('Quantise morph targets').isVisible()).toBe(false);
    expect(await dialog.getByLabel('Include avatar').isVisible()).toBe(true);
    await dialog.getByRole('button', { name: 'Export', exact: true }).click();
    await expect.poll(() => dialog.textContent(), { timeout: 60_000 }).toMatch(/× 3 frames · exact positions/);
    const [download] = await Promise.all([page.waitForEvent('download'), dialog.getByRole('button', { name: 'Save' }).click()]);
    expect(download.suggestedFilename()).toBe('billow.usda');
    const text = await readFile(await download.path(), 'utf8');
    expect(text.startsWith('#usda 1.0\n')).toBe(true);
    expect(text).toContain('endTimeCode = 2'); // three frames, no loop: time codes 0..2
    expect(text).toContain('def Mesh "Cape"');
  });
});
