// The built app in Debian's chromium (WebGL2 through SwiftShader), driven like a user would: it
// loads without errors, both views draw and animate, the panel changes the picture, a rejected value
// is reported without breaking anything, Space plays and pauses, and a browser without WebGL2 gets a
// message instead of a blank page. Screenshots go to test-results/.
import { copyFileSync, mkdirSync, statSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import type { Browser, Page } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, inject, it } from 'vitest';
import { decodePng, luminanceStdDev, meanAbsDiff } from './png';
import type { Image } from './png';

const CHROMIUM = process.env.CHROMIUM_PATH ?? '/usr/bin/chromium';
const CHROMIUM_ARGS = [
  '--headless',
  '--no-sandbox',
  '--use-angle=swiftshader',
  '--enable-unsafe-swiftshader',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
];
const RESULTS = fileURLToPath(new URL('../../test-results/', import.meta.url));
const DOCS_SCREENSHOT = fileURLToPath(new URL('../../docs/screenshot.png', import.meta.url));
/** The README's screenshot must stay small enough to load quickly in a repository page. */
const DOCS_SCREENSHOT_MAX_BYTES = 500 * 1024;

/** A single-colour canvas has 0; the editor's grid alone is about 2. Real content is far above. */
const MIN_CONTENT_STDDEV = 8;
/** Mean per-channel change that counts as "the picture changed" (anti-aliasing noise is < 0.05). */
const MIN_CHANGE = 0.3;

let browser: Browser;
let page: Page;
const problems: string[] = [];

async function openApp(p: Page): Promise<void> {
  await p.goto(inject('baseUrl'));
  await p.waitForSelector('body[data-state="ready"]', { timeout: 60_000 });
}

async function frame(p: Page): Promise<number> {
  return Number(await p.getAttribute('#timeline', 'data-frame'));
}

async function playing(p: Page): Promise<boolean> {
  return (await p.getAttribute('#timeline', 'data-playing')) === 'true';
}

/** Waits until the animation has advanced `frames` frames past where it is now. */
async function waitFrames(p: Page, frames: number): Promise<void> {
  const start = await frame(p);
  await p.waitForFunction(
    ([from, n]) => Number(document.getElementById('timeline')?.dataset.frame) >= from + n,
    [start, frames] as const,
    { timeout: 60_000 },
  );
}

/** Lets the app draw what it has (two display refreshes). */
async function settle(p: Page): Promise<void> {
  await p.evaluate(
    () => new Promise<void>((resolve) => requestAnimationFrame(() => requestAnimationFrame(() => resolve()))),
  );
}

/**
 * A screenshot of one pane. The 3D pane's bottom strip (the live stats text) is left out, so a
 * change in the numbers never passes for a change in the picture.
 */
async function shot(p: Page, selector: string, name?: string): Promise<Image> {
  const box = await p.locator(selector).boundingBox();
  if (!box) throw new Error(`${selector} is not visible`);
  const clip = { x: box.x, y: box.y, width: box.width, height: selector === '#cape-pane' ? box.height * 0.85 : box.height };
  const png = await p.screenshot({ clip, ...(name ? { path: `${RESULTS}${name}.png` } : {}) });
  return decodePng(png);
}

async function pause(p: Page): Promise<void> {
  if (await playing(p)) await p.keyboard.press('Space');
  await expect.poll(() => playing(p)).toBe(false);
  await settle(p);
}

/** The peak colour of the editor (EDITOR_COLOURS.peak, #4ea1ff). */
const PEAK_RGB = [0x4e, 0xa1, 0xff];

/**
 * The centre of a drawn peak: a 3×3 block of the peak colour with arms reaching 2 px further in all
 * four directions. Peak centres are filled discs 7 px across (anti-aliased at their rim); the
 * circles around them are 1.5 px lines, which can never fill that shape.
 */
function findPeakDots(image: Image): { x: number; y: number }[] {
  const found: { x: number; y: number }[] = [];
  const isPeak = (x: number, y: number): boolean => {
    const i = 4 * (y * image.width + x);
    return PEAK_RGB.every((c, k) => Math.abs(image.data[i + k] - c) <= 12);
  };
  for (let y = 2; y < image.height - 2; y++) {
    for (let x = 2; x < image.width - 2; x++) {
      let all = isPeak(x - 2, y) && isPeak(x + 2, y) && isPeak(x, y - 2) && isPeak(x, y + 2);
      for (let dy = -1; dy <= 1 && all; dy++) for (let dx = -1; dx <= 1 && all; dx++) all = isPeak(x + dx, y + dy);
      if (all && found.every((p) => Math.hypot(p.x - x, p.y - y) > 6)) found.push({ x, y });
    }
  }
  return found;
}

/** Moves the pointer over drawn peak centres until the tooltip describes a peak. */
async function hoverAPeak(p: Page, image: Image): Promise<boolean> {
  const box = await p.locator('#pattern-pane').boundingBox();
  if (!box) return false;
  // An emitter handle above a peak wins the hover (it has the higher priority): try the next one.
  for (const dot of findPeakDots(image)) {
    await p.mouse.move(box.x + dot.x, box.y + dot.y);
    await settle(p);
    const text = await p.locator('#pattern-tooltip').textContent();
    if ((await p.locator('#pattern-tooltip').isVisible()) && text?.startsWith('Peak')) return true;
  }
  return false;
}

beforeAll(async () => {
  mkdirSync(RESULTS, { recursive: true });
  browser = await chromium.launch({ executablePath: CHROMIUM, args: CHROMIUM_ARGS });
  page = await browser.newPage({ viewport: { width: 1440, height: 860 }, deviceScaleFactor: 1 });
  page.on('console', (message) => {
    if (message.type() === 'error') problems.push(`console error: ${message.text()}`);
  });
  page.on('pageerror', (error) => problems.push(`page error: ${error.message}`));
  await openApp(page);
});

afterAll(async () => {
  await browser?.close();
});

describe('the app', () => {
  it('starts playing the default cape', async () => {
    expect(await playing(page)).toBe(true);
    await waitFrames(page, 5);
    await expect.poll(() => page.locator('#stats').textContent()).toMatch(/core \d+\.\d+ ms/);
  });

  it('draws both views (not blank)', async () => {
    await page.screenshot({ path: `${RESULTS}app.png` });
    const pattern = await shot(page, '#pattern-pane', 'pattern');
    const cape = await shot(page, '#cape-pane', 'cape');
    expect(luminanceStdDev(pattern)).toBeGreaterThan(MIN_CONTENT_STDDEV);
    expect(luminanceStdDev(cape)).toBeGreaterThan(MIN_CONTENT_STDDEV);
  });

  it('animates both views between two frames', async () => {
    const pattern0 = await shot(page, '#pattern-pane');
    const cape0 = await shot(page, '#cape-pane');
    await waitFrames(page, 6);
    await settle(page);
    const pattern1 = await shot(page, '#pattern-pane');
    const cape1 = await shot(page, '#cape-pane');
    expect(meanAbsDiff(pattern0, pattern1)).toBeGreaterThan(MIN_CHANGE);
    expect(meanAbsDiff(cape0, cape1)).toBeGreaterThan(MIN_CHANGE);
  });

  it('plays and pauses with Space', async () => {
    await page.locator('.topbar').click(); // focus the page, not a control
    expect(await playing(page)).toBe(true);
    await page.keyboard.press('Space');
    await expect.poll(() => playing(page)).toBe(false);
    const stopped = await frame(page);
    await page.waitForTimeout(600);
    expect(await frame(page)).toBe(stopped);
    await page.keyboard.press('Space');
    await expect.poll(() => playing(page)).toBe(true);
    await waitFrames(page, 2);
  });

  it('steps one frame with the step button', async () => {
    await pause(page);
    const before = await frame(page);
    await page.locator('.timeline-step').click();
    await expect.poll(() => frame(page)).toBe(before + 1);
  });

  it('changes the picture when a parameter changes in the panel', async () => {
    await pause(page);
    const pattern0 = await shot(page, '#pattern-pane', 'before-spacing');
    const cape0 = await shot(page, '#cape-pane');
    const input = page.locator('[data-field="emitters.0.spacing"] input');
    await input.fill('0.18');
    await input.press('Enter');
    await settle(page);
    await settle(page);
    const pattern1 = await shot(page, '#pattern-pane', 'after-spacing');
    const cape1 = await shot(page, '#cape-pane');
    expect(meanAbsDiff(pattern0, pattern1)).toBeGreaterThan(MIN_CHANGE);
    expect(meanAbsDiff(cape0, cape1)).toBeGreaterThan(MIN_CHANGE);
    expect(await page.locator('.panel-error').isHidden()).toBe(true);
  });

  it('turns smoothing in time off from the panel: the cape changes, the overlays of the frame do not', async () => {
    await pause(page);
    await settle(page);
    const pattern0 = await shot(page, '#pattern-pane', 'before-smoothing');
    const cape0 = await shot(page, '#cape-pane');
    const input = page.locator('[data-field="timeSmoothing"] input');
    await input.fill('0');
    await input.press('Enter');
    await settle(page);
    await settle(page);
    const pattern1 = await shot(page, '#pattern-pane', 'after-smoothing');
    const cape1 = await shot(page, '#cape-pane');
    expect(meanAbsDiff(cape0, cape1)).toBeGreaterThan(MIN_CHANGE);
    // The peaks, cells and valleys drawn are those of the frame shown, smoothed or not.
    expect(meanAbsDiff(pattern0, pattern1)).toBeLessThan(0.01);
    await expect.poll(() => page.evaluate(() => location.hash)).toContain('timeSmooth=0&');
    await input.fill('0.1');
    await input.press('Enter');
    await settle(page);
    await expect.poll(() => page.evaluate(() => location.hash)).toContain('timeSmooth=0.1&');
    expect(await page.locator('.panel-error').isHidden()).toBe(true);
  });

  it('colours the cape by offset from the View panel, and back', async () => {
    await pause(page);
    const cape0 = await shot(page, '#cape-pane');
    await page.locator('.billow-gui .lil-title', { hasText: 'View' }).click();
    const toggle = page.locator('[data-field="view.offsetColours"] input');
    await toggle.check();
    await settle(page);
    const heat = await shot(page, '#cape-pane', 'offset-colours');
    expect(meanAbsDiff(cape0, heat)).toBeGreaterThan(MIN_CHANGE);
    expect(await page.locator('#offset-legend').isVisible()).toBe(true);
    await toggle.uncheck();
    await settle(page);
    expect(meanAbsDiff(cape0, await shot(page, '#cape-pane'))).toBeLessThan(MIN_CHANGE);
    await page.locator('.billow-gui .lil-title', { hasText: 'View' }).click();
  });

  it('shows a peak\'s height and weight when the pointer is over it', async () => {
    await pause(page);
    const box = await page.locator('#pattern-pane').boundingBox();
    if (!box) throw new Error('no pattern pane');
    const image = await shot(page, '#pattern-pane', 'hover-before');
    expect(findPeakDots(image).length, 'peak centres are drawn').toBeGreaterThan(0);
    expect(await hoverAPeak(page, image)).toBe(true);
    const tooltip = page.locator('#pattern-tooltip');
    const text = (await tooltip.textContent()) ?? '';
    expect(text).toMatch(/Height\s*-?\d+\.\d cm/);
    expect(text).toMatch(/Weight\s*\d+\.\d cm/);
    await shot(page, '#pattern-pane', 'hover');
    await page.mouse.move(box.x + 5, box.y + box.height - 5);
    await expect.poll(() => tooltip.isVisible()).toBe(false);
  });

  it('applies a preset wind from the panel', async () => {
    await pause(page);
    const spacing = page.locator('[data-field="emitters.0.spacing"] input');
    const before = await spacing.inputValue();
    const cape0 = await shot(page, '#cape-pane');
    const options = await page.locator('.panel-preset-select option').allTextContents();
    const gale = options.find((o) => /gale/i.test(o)) ?? options[options.length - 1];
    await page.locator('.panel-preset-select').selectOption({ label: gale });
    await settle(page);
    await settle(page);
    await page.screenshot({ path: `${RESULTS}preset.png` });
    expect(meanAbsDiff(cape0, await shot(page, '#cape-pane'))).toBeGreaterThan(MIN_CHANGE);
    expect(await spacing.inputValue()).not.toBe(before);
    await page.locator('.panel-action', { hasText: 'Reset' }).click();
    await settle(page);
  });

  it('reports a value the core rejects and keeps the previous state', async () => {
    await pause(page);
    const seed = page.locator('[data-field="seed"] input');
    const before = await seed.inputValue();
    const cape0 = await shot(page, '#cape-pane');
    await seed.fill('99999999999'); // above u32
    await seed.press('Enter');
    await settle(page);
    const error = page.locator('.panel-error');
    await expect.poll(() => error.isVisible()).toBe(true);
    expect((await error.textContent())?.length).toBeGreaterThan(10);
    await page.locator('.topbar').click(); // blur: the field shows the kept value again
    await settle(page);
    expect(await seed.inputValue()).toBe(before);
    const cape1 = await shot(page, '#cape-pane');
    expect(meanAbsDiff(cape0, cape1)).toBeLessThan(MIN_CHANGE);
    await page.keyboard.press('Space');
    await waitFrames(page, 2); // still alive
  });

  it('shows a notice for Export when it is unavailable, or opens it', async () => {
    await page.locator('.panel-action', { hasText: 'Export' }).click();
    await settle(page);
    // Either the export dialog (issue 5) or a notice; never nothing, never an error.
    await expect
      .poll(async () => (await page.locator('.notice').count()) + (await page.locator('dialog[open], [role="dialog"]').count()))
      .toBeGreaterThan(0);
    await page.screenshot({ path: `${RESULTS}export.png` });
    await page.keyboard.press('Escape');
    await expect.poll(() => page.locator('[role="dialog"]').count()).toBe(0);
  });

  it('plays a seamless loop as frames 0..T-1 when Loop length is set', async () => {
    const loop = page.locator('[data-field="loopFrames"] input');
    if ((await loop.count()) === 0) return; // a core without seamless loops
    await pause(page);
    await loop.fill('12');
    await loop.press('Enter');
    await page.locator('.topbar').click();
    await page.keyboard.press('Space');
    await expect.poll(() => playing(page)).toBe(true);
    const seen: number[] = [];
    const deadline = Date.now() + 20_000;
    // Until it has wrapped twice (SwiftShader is slow), record every frame shown.
    while (Date.now() < deadline && seen.filter((f, i) => i > 0 && f < seen[i - 1]).length < 2) {
      seen.push(await frame(page));
      await page.waitForTimeout(50);
    }
    expect(Math.max(...seen)).toBeLessThanOrEqual(11); // frame 12 is frame 0: never shown twice
    expect(seen.filter((f, i) => i > 0 && f < seen[i - 1]).length).toBeGreaterThanOrEqual(2);
    expect(await page.locator('.timeline-end').isDisabled()).toBe(true);
    await pause(page);
    await loop.fill('0');
    await loop.press('Enter');
    await page.locator('.topbar').click();
    await expect.poll(() => page.locator('.timeline-end').isDisabled()).toBe(false);
    await page.keyboard.press('Space');
  });

  it('resizes both views with the window', async () => {
    await page.setViewportSize({ width: 1100, height: 700 });
    await settle(page);
    await settle(page);
    for (const id of ['pattern', 'cape']) {
      const sizes = await page.evaluate((paneId) => {
        const pane = document.getElementById(`${paneId}-pane`);
        const canvas = document.getElementById(`${paneId}-canvas`) as HTMLCanvasElement | null;
        return pane && canvas
          ? { pane: [pane.clientWidth, pane.clientHeight], canvas: [canvas.width, canvas.height], ratio: devicePixelRatio }
          : undefined;
      }, id);
      expect(sizes).toBeDefined();
      if (!sizes) continue;
      // The drawing buffer follows the pane (at the device pixel ratio), so nothing is stretched.
      expect(sizes.canvas[0]).toBe(Math.round(sizes.pane[0] * sizes.ratio));
      expect(sizes.canvas[1]).toBe(Math.round(sizes.pane[1] * sizes.ratio));
    }
    expect(luminanceStdDev(await shot(page, '#cape-pane', 'resized-cape'))).toBeGreaterThan(MIN_CONTENT_STDDEV);
    await page.setViewportSize({ width: 1440, height: 860 });
    await settle(page);
  });

  it('logged no console errors and no page errors', () => {
    expect(problems).toEqual([]);
  });

  it('takes the README screenshot on request', async () => {
    if (process.env.BILLOW_UPDATE_SCREENSHOT !== '1') return;
    const docs = await browser.newPage({ viewport: { width: 1440, height: 860 }, deviceScaleFactor: 1 });
    await openApp(docs);
    await waitFrames(docs, 40);
    await docs.keyboard.press('Space');
    await settle(docs);
    // Hover a peak so the screenshot shows its readout too.
    await hoverAPeak(docs, await shot(docs, '#pattern-pane'));
    await docs.screenshot({ path: `${RESULTS}readme.png` });
    expect(statSync(`${RESULTS}readme.png`).size).toBeLessThan(DOCS_SCREENSHOT_MAX_BYTES);
    mkdirSync(fileURLToPath(new URL('.', `file://${DOCS_SCREENSHOT}`)), { recursive: true });
    copyFileSync(`${RESULTS}readme.png`, DOCS_SCREENSHOT);
    await docs.close();
  });
});

describe('a browser without the features Billow needs', () => {
  it('explains that WebGL2 is missing instead of showing a blank page', async () => {
    const p = await browser.newPage();
    await p.addInitScript(() => {
      const proto = HTMLCanvasElement.prototype;
      const original = Object.getOwnPropertyDescriptor(proto, 'getContext')?.value as (
        this: HTMLCanvasElement,
        ...args: unknown[]
      ) => unknown;
      Object.defineProperty(proto, 'getContext', {
        value(this: HTMLCanvasElement, type: string, ...rest: unknown[]) {
          return type === 'webgl2' ? null : original.call(this, type, ...rest);
        },
      });
    });
    await p.goto(inject('baseUrl'));
    await p.waitForSelector('body[data-state="unsupported"]');
    expect(await p.locator('.fatal h1').textContent()).toMatch(/WebGL2/);
    await p.close();
  });

  it('explains that WebAssembly is missing', async () => {
    const p = await browser.newPage();
    await p.addInitScript(() => {
      Reflect.deleteProperty(globalThis, 'WebAssembly');
    });
    await p.goto(inject('baseUrl'));
    await p.waitForSelector('body[data-state="unsupported"]');
    expect(await p.locator('.fatal h1').textContent()).toMatch(/WebAssembly/);
    await p.close();
  });
});
