// The built app in Debian's chromium (WebGL2 through SwiftShader), driven like a user would: it
// loads without errors, both views draw and animate, the panel changes the picture, a rejected value
// is reported without breaking anything, Space plays and pauses, Export opens its dialog, and a
// browser without WebGL2 gets a message instead of a blank page. Each test has a page of its own,
// fresh from the default link, and ends with no console or page errors on it. Screenshots go to
// test-results/.
import type { Browser, Page } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, inject, it } from 'vitest';
import {
  boxOf,
  enter,
  findPeakDots,
  frame,
  hoverAPeak,
  idle,
  launchChromium,
  newGuardedPage,
  pagePerTest,
  panes,
  pause,
  playing,
  RESULTS,
  settle,
  shot,
  waitFrames,
} from './app-driver';
import { luminanceStdDev, meanAbsDiff } from './png';

/** A single-colour canvas has 0; the editor's grid alone is about 2. Real content is far above. */
const MIN_CONTENT_STDDEV = 8;
/** Mean per-channel change that counts as "the picture changed" (anti-aliasing noise is < 0.05). */
const MIN_CHANGE = 0.3;

let browser: Browser;

beforeAll(async () => {
  browser = await launchChromium();
});

afterAll(async () => {
  await browser?.close();
});

describe('the app', () => {
  let page: Page;
  pagePerTest(
    () => browser,
    (app) => (page = app.page),
  );

  it('starts playing the default cape', async () => {
    expect(await playing(page)).toBe(true);
    await waitFrames(page, 5);
    await expect.poll(() => page.locator('#stats').textContent()).toMatch(/core \d+\.\d+ ms/);
  });

  it('draws both views (not blank)', async () => {
    await waitFrames(page, 2);
    await settle(page);
    await page.screenshot({ path: `${RESULTS}app.png` });
    const { pattern, cape } = await panes(page, 'drawn');
    expect(luminanceStdDev(pattern)).toBeGreaterThan(MIN_CONTENT_STDDEV);
    expect(luminanceStdDev(cape)).toBeGreaterThan(MIN_CONTENT_STDDEV);
  });

  it('animates both views between two frames', async () => {
    const before = await panes(page);
    await waitFrames(page, 6);
    await settle(page);
    const after = await panes(page);
    expect(meanAbsDiff(before.pattern, after.pattern)).toBeGreaterThan(MIN_CHANGE);
    expect(meanAbsDiff(before.cape, after.cape)).toBeGreaterThan(MIN_CHANGE);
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
    const before = await panes(page, 'before-spacing');
    await enter(page, 'emitters.0.spacing', '0.18');
    const after = await panes(page, 'after-spacing');
    expect(meanAbsDiff(before.pattern, after.pattern)).toBeGreaterThan(MIN_CHANGE);
    expect(meanAbsDiff(before.cape, after.cape)).toBeGreaterThan(MIN_CHANGE);
    expect(await page.locator('.panel-error').isHidden()).toBe(true);
  });

  it('turns smoothing in time off from the panel: the cape changes, the overlays of the frame do not', async () => {
    await pause(page);
    const before = await panes(page, 'before-smoothing');
    await enter(page, 'timeSmoothing', '0');
    const after = await panes(page, 'after-smoothing');
    expect(meanAbsDiff(before.cape, after.cape)).toBeGreaterThan(MIN_CHANGE);
    // The peaks, cells and valleys drawn are those of the frame shown, smoothed or not: the editor
    // draws the same pixels again (0.01 leaves room for a stray anti-aliased pixel, no more).
    expect(meanAbsDiff(before.pattern, after.pattern)).toBeLessThan(0.01);
    await expect.poll(() => page.evaluate(() => location.hash)).toContain('timeSmooth=0&');
    await enter(page, 'timeSmoothing', '0.1');
    await expect.poll(() => page.evaluate(() => location.hash)).toContain('timeSmooth=0.1&');
    expect(await page.locator('.panel-error').isHidden()).toBe(true);
  });

  it('ridges the crests and fills the cape from the panel, and the link carries both', async () => {
    await pause(page);
    const before = await panes(page, 'before-ridge');
    await enter(page, 'emitters.0.ridge', '3');
    const ridged = await panes(page, 'after-ridge');
    // The first stream's crests are drawn as ellipses three times as wide, and the cape's folds change.
    expect(meanAbsDiff(before.pattern, ridged.pattern)).toBeGreaterThan(MIN_CHANGE);
    expect(meanAbsDiff(before.cape, ridged.cape)).toBeGreaterThan(MIN_CHANGE);
    await expect.poll(() => page.evaluate(() => location.hash)).toContain(';r:3&');
    const hanging = await page.evaluate(() => window.__billow!.capePositions());
    await enter(page, 'fill', '1');
    const filled = await page.evaluate(() => window.__billow!.capePositions());
    // Swung away from the body: some vertex moved by tens of centimetres.
    let moved = 0;
    for (let i = 0; i < filled.length; i += 3) {
      moved = Math.max(moved, Math.hypot(filled[i] - hanging[i], filled[i + 1] - hanging[i + 1], filled[i + 2] - hanging[i + 2]));
    }
    expect(moved).toBeGreaterThan(0.2);
    await expect.poll(() => page.evaluate(() => location.hash)).toContain('&fill=1&');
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
  });

  it("shows a peak's height and weight when the pointer is over it", async () => {
    await pause(page);
    const image = await shot(page, '#pattern-pane', 'hover-before');
    expect(findPeakDots(image).length, 'peak centres are drawn').toBeGreaterThan(0);
    expect(await hoverAPeak(page, image)).toBe(true);
    const tooltip = page.locator('#pattern-tooltip');
    const text = (await tooltip.textContent()) ?? '';
    expect(text).toMatch(/Height\s*-?\d+\.\d cm/);
    expect(text).toMatch(/Weight\s*\d+\.\d cm/);
    await shot(page, '#pattern-pane', 'hover');
    const box = await boxOf(page, '#pattern-pane');
    await page.mouse.move(box.x + 5, box.y + box.height - 5);
    await expect.poll(() => tooltip.isVisible()).toBe(false);
  });

  it('applies a preset wind from the panel', async () => {
    await pause(page);
    const spacing = page.locator('[data-field="emitters.0.spacing"] input');
    const before = await spacing.inputValue();
    const cape0 = await shot(page, '#cape-pane');
    await page.locator('.panel-preset-select').selectOption({ label: 'Gale' });
    await idle(page);
    await page.screenshot({ path: `${RESULTS}preset.png` });
    expect(meanAbsDiff(cape0, await shot(page, '#cape-pane'))).toBeGreaterThan(MIN_CHANGE);
    expect(await spacing.inputValue()).not.toBe(before);
  });

  it('reports a value the core rejects and keeps the previous state', async () => {
    await pause(page);
    const seed = page.locator('[data-field="seed"] input');
    const before = await seed.inputValue();
    const cape0 = await shot(page, '#cape-pane');
    await enter(page, 'seed', '99999999999'); // above u32
    const error = page.locator('.panel-error');
    await expect.poll(() => error.isVisible()).toBe(true);
    // A sentence for people (the field and what it accepts), not an empty box or a bare code.
    expect((await error.textContent())?.length).toBeGreaterThan(10);
    await page.locator('.topbar').click(); // blur: the field shows the kept value again
    await settle(page);
    expect(await seed.inputValue()).toBe(before);
    expect(meanAbsDiff(cape0, await shot(page, '#cape-pane'))).toBeLessThan(MIN_CHANGE);
    await page.keyboard.press('Space');
    await waitFrames(page, 2); // still alive
  });

  it('opens the export dialog from the panel and closes it with Escape', async () => {
    await pause(page);
    await page.locator('.panel-action', { hasText: 'Export' }).click();
    const dialog = page.locator('[role="dialog"]', { hasText: 'Export animation' });
    await expect.poll(() => dialog.isVisible()).toBe(true);
    // A dialog that failed to load would say so in a notice instead.
    expect(await page.locator('.notice').count()).toBe(0);
    await page.screenshot({ path: `${RESULTS}export.png` });
    await page.keyboard.press('Escape');
    await expect.poll(() => page.locator('[role="dialog"]').count()).toBe(0);
  });

  it('refuses an exact glb over 240 morph targets before exporting and offers the compact glb', async () => {
    await pause(page);
    await page.locator('.panel-action', { hasText: 'Export' }).click();
    const dialog = page.locator('[role="dialog"]', { hasText: 'Export animation' });
    await expect.poll(() => dialog.isVisible()).toBe(true);
    await dialog.locator('select').first().selectOption('glb');
    // 241: one more morph target than the limit of 240 (docs/export.md).
    await dialog.getByLabel('Frames', { exact: true }).fill('241');
    await expect
      .poll(() => dialog.textContent())
      .toMatch(/241 frames would be 241 morph targets, over the limit of 240 .*use the compact glb or a vertex animation texture/);
    const exportButton = dialog.getByRole('button', { name: 'Export', exact: true });
    expect(await exportButton.isDisabled()).toBe(true);
    await dialog.getByRole('button', { name: 'Use the compact glb' }).click();
    expect(await dialog.locator('select').first().inputValue()).toBe('compact');
    expect(await exportButton.isDisabled()).toBe(false);
    expect(await dialog.textContent()).not.toMatch(/over the limit/);
    await page.keyboard.press('Escape');
    await expect.poll(() => page.locator('[role="dialog"]').count()).toBe(0);
  });

  it('plays a seamless loop as frames 0..T-1 when Loop length is set', async () => {
    await pause(page);
    await enter(page, 'loopFrames', '12');
    await page.locator('.topbar').click();
    await page.keyboard.press('Space');
    await expect.poll(() => playing(page)).toBe(true);
    const wraps = (frames: number[]): number => frames.filter((f, i) => i > 0 && f < frames[i - 1]).length;
    const seen: number[] = [];
    // Until it has wrapped twice (SwiftShader is slow, hence the 20 s), record every frame shown.
    const deadline = Date.now() + 20_000;
    while (Date.now() < deadline && wraps(seen) < 2) {
      seen.push(await frame(page));
      await page.waitForTimeout(50);
    }
    expect(Math.max(...seen)).toBeLessThanOrEqual(11); // frame 12 is frame 0: never shown twice
    expect(wraps(seen)).toBeGreaterThanOrEqual(2);
    expect(await page.locator('.timeline-end').isDisabled()).toBe(true);
    await pause(page);
    await enter(page, 'loopFrames', '0');
    await page.locator('.topbar').click();
    await expect.poll(() => page.locator('.timeline-end').isDisabled()).toBe(false);
  });

  it('resizes both views with the window', async () => {
    await page.setViewportSize({ width: 1100, height: 700 });
    await settle(page);
    await settle(page);
    // The drawing buffer follows the pane at the device pixel ratio, so nothing is stretched.
    const buffers = await page.evaluate(() =>
      ['pattern', 'cape'].map((id) => {
        const pane = document.getElementById(`${id}-pane`);
        const canvas = document.getElementById(`${id}-canvas`) as HTMLCanvasElement | null;
        const expected = [pane?.clientWidth, pane?.clientHeight].map((css) => Math.round((css ?? NaN) * devicePixelRatio));
        return { id, size: [canvas?.width, canvas?.height], expected };
      }),
    );
    expect(buffers.map(({ id, size }) => ({ id, size }))).toEqual(buffers.map(({ id, expected }) => ({ id, size: expected })));
    expect(luminanceStdDev(await shot(page, '#cape-pane', 'resized-cape'))).toBeGreaterThan(MIN_CONTENT_STDDEV);
  });
});

describe('a browser without the features Billow needs', () => {
  it('explains that WebGL2 is missing instead of showing a blank page', async () => {
    const { page: p, problems } = await newGuardedPage(browser);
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
    expect(problems).toEqual([]);
    await p.close();
  });

  it('explains that WebAssembly is missing', async () => {
    const { page: p, problems } = await newGuardedPage(browser);
    await p.addInitScript(() => {
      Reflect.deleteProperty(globalThis, 'WebAssembly');
    });
    await p.goto(inject('baseUrl'));
    await p.waitForSelector('body[data-state="unsupported"]');
    expect(await p.locator('.fatal h1').textContent()).toMatch(/WebAssembly/);
    expect(problems).toEqual([]);
    await p.close();
  });
});
