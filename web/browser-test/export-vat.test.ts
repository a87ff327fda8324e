// The Export dialog's VAT Preview in real WebGL2: the export's files played by the three.js player
// beside the live cape, following the timeline, its vertex shader's positions read back from the
// GPU and compared with the live core's frame.
import type { Browser, Page } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { frame, idle, launchChromium, pagePerTest, pause, settle } from './app-driver';

let browser: Browser;

beforeAll(async () => {
  browser = await launchChromium();
});

afterAll(async () => {
  await browser?.close();
});

/** Largest distance between corresponding points of two 3n arrays. */
function maxDistance(a: number[], b: number[]): number {
  let max = 0;
  for (let i = 0; i < a.length; i += 3) max = Math.max(max, Math.hypot(a[i] - b[i], a[i + 1] - b[i + 1], a[i + 2] - b[i + 2]));
  return max;
}

describe('VAT preview', () => {
  let page: Page;
  pagePerTest(
    () => browser,
    (app) => (page = app.page),
  );

  it("plays the exported VAT on the GPU at the live cape's frame, and closing it removes it", async () => {
    await pause(page);
    const start = await frame(page);
    await page.locator('.panel-action', { hasText: 'Export' }).click();
    const dialog = page.locator('[role="dialog"]', { hasText: 'Export animation' });
    await expect.poll(() => dialog.isVisible()).toBe(true);
    await dialog.locator('select').first().selectOption('vat');
    await dialog.getByLabel('Start frame', { exact: true }).fill(String(start));
    await dialog.getByLabel('Frames', { exact: true }).fill('12');
    await dialog.getByRole('button', { name: 'Export', exact: true }).click();
    await expect.poll(() => dialog.textContent(), { timeout: 120_000 }).toMatch(/× 12 frames/);
    const previewButton = dialog.getByRole('button', { name: 'Preview', exact: true });
    await previewButton.click();
    await dialog.getByRole('button', { name: 'Close preview', exact: true }).waitFor();
    await settle(page);

    // Bake frame j is app frame start + j; step the timeline and the preview follows.
    for (const step of [0, 3]) {
      for (let k = 0; k < step; k++) await page.keyboard.press('ArrowRight');
      await idle(page);
      expect(await frame(page)).toBe(start + step);
      const { live, played } = await page.evaluate(() => ({
        live: window.__billow!.capePositions(),
        played: window.__billow!.vatPreviewPositions(),
      }));
      expect(played).not.toBeNull();
      expect(played!.length).toBe(live.length);
      // The float32 EXR's remap (offset ranges below 0.2 m: 2^-24 × 0.2 per axis) plus the GPU's
      // float32 sum of rest and offset near 1 m (6e-8): well under a micrometre; 1e-5 m leaves room
      // for a GPU's looser float rounding while still catching a wrong row (waves move mm per frame).
      expect(maxDistance(played!, live)).toBeLessThan(1e-5);
    }

    await dialog.getByRole('button', { name: 'Close preview', exact: true }).click();
    await settle(page);
    expect(await page.evaluate(() => window.__billow!.vatPreviewPositions())).toBeNull();
  });
});
