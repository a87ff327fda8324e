// The character's clip in the built app, as an artist picks it: the panel's Character picker plays
// the mannequin's walk, the mannequin in the 3D view moves from frame to frame and the cape with
// it, the link carries the clip, a loop becomes a whole number of the walk's cycles, and Standing
// brings the mannequin back to rest. A link naming a clip the mannequin does not have opens with a
// notice naming the field, the rest of the link kept.
import type { Browser, Page } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { inject } from 'vitest';
import { enter, goTo, idle, largestChange, launchChromium, pagePerTest, pause } from './app-driver';

let browser: Browser;

beforeAll(async () => {
  browser = await launchChromium();
});

afterAll(async () => {
  await browser?.close();
});

function centres(p: Page): Promise<number[]> {
  return p.evaluate(() => window.__billow!.avatarCentres());
}

function capePositions(p: Page): Promise<number[]> {
  return p.evaluate(() => window.__billow!.capePositions());
}

describe('the character’s clip', () => {
  let page: Page;
  const pages = pagePerTest(
    () => browser,
    (app) => (page = app.page),
  );

  it('plays the walk from the panel: the mannequin and the cape move, the link keeps it, Standing stands', async () => {
    const select = page.locator('.panel-clip-select');
    await expect.poll(() => select.locator('option').allTextContents()).toEqual(['Standing', 'Walk (1.00 s, loops)']);
    await pause(page);
    await goTo(page, 10);
    const rest = await centres(page);
    const standing = await capePositions(page);
    expect(rest.length).toBe(3 * 18);

    await select.selectOption('Walk');
    await expect.poll(() => page.evaluate(() => location.hash)).toContain('&clip=Walk');
    await idle(page);
    const at10 = await centres(page);
    // The walk has moved the body (the legs swing about 25°: centimetres at the knees).
    expect(largestChange(at10, rest)).toBeGreaterThan(0.02);
    expect(largestChange(await capePositions(page), standing)).toBeGreaterThan(0.005);
    await goTo(page, 25);
    expect(largestChange(await centres(page), at10)).toBeGreaterThan(0.02);

    // Standing again: the mannequin is back at rest, exactly as it was built.
    await select.selectOption('');
    await idle(page);
    expect(await page.evaluate(() => location.hash)).not.toContain('clip=Walk');
    expect(largestChange(await centres(page), rest)).toBeLessThan(1e-6);
  });

  it('makes a loop a whole number of the walk’s cycles when the walk is picked', async () => {
    await pause(page);
    await enter(page, 'loopFrames', '100');
    await page.locator('.panel-clip-select').selectOption('Walk');
    // 100 frames at 30 fps is about three one-second cycles: 90 frames.
    await expect.poll(() => page.evaluate(() => location.hash)).toContain('&loop=90&');
    await expect.poll(() => page.locator('.notices').textContent()).toContain('The loop is now 90 frames');
  });

  it('opens a link naming a clip the mannequin does not have with a notice, keeping the rest of the link', async () => {
    const base = inject('baseUrl');
    const opened = await pages.open(browser, `${base}#v=1&seed=7&clip=Run`);
    const p = opened.page;
    await expect.poll(() => p.locator('.notices').textContent()).toContain('no clip named "Run"');
    const hash = await p.evaluate(() => location.hash);
    expect(hash).toContain('seed=7');
    expect(hash).not.toContain('clip=Run');
    await expect.poll(() => p.locator('.panel-clip-select').inputValue()).toBe('');
  });
});
