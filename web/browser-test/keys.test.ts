// Keyframes in the built app, driven like an animator would: key Fill from the panel, auto-key it
// at another frame, read the curve back in the panel as the playhead moves, change a key's
// interpolation and delete it from the timeline, and undo. The curve's values come from the core
// (paramsAtFrame); the test reads only what the page shows.
import type { Browser, Page } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { boxOf, enter, frame, idle, launchChromium, pagePerTest, pause } from './app-driver';

let browser: Browser;

beforeAll(async () => {
  browser = await launchChromium();
});

afterAll(async () => {
  await browser?.close();
});

/** Moves the playhead to `f` with the scrub bar, and waits until the page shows that frame. */
async function seek(p: Page, f: number): Promise<void> {
  await p.locator('.timeline-scrub').fill(String(f));
  await expect.poll(() => frame(p)).toBe(f);
  await idle(p);
}

/** The value the panel's Fill field shows. */
async function fillShown(p: Page): Promise<number> {
  return Number(await p.locator('[data-field="fill"] input').inputValue());
}

function marks(p: Page) {
  return p.locator('.timeline-key');
}

/** Keys `field` (its data-field) at the frame shown with its key button, and waits for the core. */
async function keyField(p: Page, field: string): Promise<void> {
  await p.locator(`[data-field="${field}"] .key-button`).click();
  await idle(p);
}

/** Drags the mark at frame `from` with the mouse to where frame `to` lies on the scrub bar (its last frame `end`). */
async function dragMark(p: Page, from: number, to: number, end: number): Promise<void> {
  const mark = await boxOf(p, `.timeline-key[data-key-frame="${from}"]`);
  const bar = await boxOf(p, '.timeline-keys');
  // The marks sit where the scrub bar's thumb is at their frame: its 16 px width in from each end.
  const thumb = 16;
  const x = bar.x + thumb / 2 + ((bar.width - thumb) * to) / end;
  const y = mark.y + mark.height / 2;
  await p.mouse.move(mark.x + mark.width / 2, y);
  await p.mouse.down();
  await p.mouse.move(x, y, { steps: 8 });
  await p.mouse.up();
  await idle(p);
}

function link(p: Page): Promise<string> {
  return p.evaluate(() => location.hash);
}

describe('keyframes', () => {
  let page: Page;
  pagePerTest(
    () => browser,
    (app) => (page = app.page),
  );

  it('keys Fill, auto-keys it, shows the curve at each frame, changes the interpolation, deletes a key and undoes it', async () => {
    await pause(page);
    const emitters = (await page.evaluate(() => location.hash)).split('&e=').length;
    await seek(page, 0);
    await enter(page, 'fill', '0');
    const key = page.locator('[data-field="fill"] .key-button');
    await expect.poll(() => key.getAttribute('data-state')).toBe('unkeyed');
    await key.click();
    await idle(page);
    await expect.poll(() => key.getAttribute('data-state')).toBe('on-key');

    await seek(page, 60);
    expect(await key.getAttribute('data-state')).toBe('keyed');
    // Fill is keyed: a new value at frame 60 is a key there (auto-key), not a new static value.
    await enter(page, 'fill', '1');
    await expect.poll(() => key.getAttribute('data-state')).toBe('on-key');
    await expect.poll(() => marks(page).count()).toBe(2);
    await expect.poll(() => page.evaluate(() => location.hash)).toContain('&k=fill@0:0:s;60:1:s');
    expect(await marks(page).nth(1).getAttribute('title')).toMatch(/^Frame 60: Fill/);

    await seek(page, 0);
    expect(await fillShown(page)).toBe(0);
    await seek(page, 30);
    const between = await fillShown(page);
    // Smooth from 0 at frame 0 to 1 at frame 60: strictly between at frame 30.
    expect(between).toBeGreaterThan(0);
    expect(between).toBeLessThan(1);

    // The curve into frame 60 is set by the key at 0: Constant holds 0 until frame 60.
    await marks(page).nth(0).click();
    await expect.poll(() => frame(page)).toBe(0);
    await page.locator('.timeline-ease').selectOption('constant');
    await idle(page);
    await expect.poll(() => page.evaluate(() => location.hash)).toContain('&k=fill@0:0:c;60:1:s');
    await seek(page, 30);
    expect(await fillShown(page)).toBe(0);
    await seek(page, 60);
    expect(await fillShown(page)).toBe(1);

    // Delete the key at 60 from its timeline mark (focused, Delete).
    await marks(page).nth(1).focus();
    await page.keyboard.press('Delete');
    await expect.poll(() => marks(page).count()).toBe(1);
    await idle(page);
    expect(await fillShown(page)).toBe(0);
    // Delete acted on the key, not on the selected emitter.
    await expect.poll(() => page.evaluate(() => location.hash)).toMatch(/&k=fill@0:0:c(&|$)/);
    expect((await page.evaluate(() => location.hash)).split('&e=').length).toBe(emitters);

    await page.locator('.topbar').click();
    await page.keyboard.press('Control+z');
    await expect.poll(() => marks(page).count()).toBe(2);
    await expect.poll(() => page.evaluate(() => location.hash)).toContain('&k=fill@0:0:c;60:1:s');
    await idle(page);
    expect(await fillShown(page)).toBe(1);
  });

  it('moves a mark’s keys by dragging it (one undo step), refuses a frame its track has a key at, and a loop shorter than a key', async () => {
    await pause(page);
    const end = Number(await page.locator('.timeline-end').inputValue());
    await seek(page, 0);
    await keyField(page, 'fill');
    await seek(page, 60);
    await enter(page, 'fill', '1');
    await seek(page, 100);
    await keyField(page, 'wander');
    await expect.poll(() => marks(page).count()).toBe(3);
    await expect.poll(() => link(page)).toMatch(/&k=fill@0:0:s;60:1:s&k=wander@100:6:s(&|$)/);

    await dragMark(page, 60, 90, end);
    await expect.poll(() => link(page)).toMatch(/&k=fill@0:0:s;90:1:s&/);
    expect(await marks(page).nth(1).getAttribute('title')).toMatch(/^Frame 90: Fill /);

    // Fill has a key at 0 already: the keys stay where they are, and a notice says why.
    await dragMark(page, 90, 0, end);
    await expect
      .poll(() => page.locator('#notices').textContent())
      .toContain('The keys stay at frame 90: Fill already has a key at frame 0.');
    expect(await link(page)).toMatch(/&k=fill@0:0:s;90:1:s&/);

    // The drag was one undo step.
    await page.locator('.topbar').click();
    await page.keyboard.press('Control+z');
    await expect.poll(() => link(page)).toMatch(/&k=fill@0:0:s;60:1:s&/);

    // A loop of 50 frames would leave Fill's key at 60 outside it: the core refuses, the panel says
    // which keys, and nothing is lost.
    await enter(page, 'loopFrames', '50');
    await expect
      .poll(() => page.locator('.panel-error').textContent())
      .toBe("Fill keys: 60 is past the loop's end (50). Kept the previous value.");
    expect(await link(page)).toMatch(/&loop=0&.*&k=fill@0:0:s;60:1:s&k=wander@100:6:s(&|$)/);
    expect(await marks(page).count()).toBe(3);
  });

  it('keys a keyed emitter origin at the frame shown when its arrow is dragged (auto-key), its own value kept', async () => {
    await pause(page);
    await seek(page, 0);
    await keyField(page, 'emitters.0.origin.u');
    const before = await link(page);
    const own = /&e=(o:[^;]+);/.exec(before)?.[1];
    await expect.poll(() => link(page)).toMatch(/&k=e0\.o@0:0\.38,1\.2:s(&|$)/);
    await seek(page, 60);
    const canvas = await boxOf(page, '#pattern-canvas');
    const [first] = await page.evaluate(() => window.__billow!.emitterHandles());
    const from = { x: canvas.x + first.origin[0], y: canvas.y + first.origin[1] };
    await page.mouse.move(from.x, from.y);
    await page.mouse.down();
    for (let i = 1; i <= 4; i++) await page.mouse.move(from.x + 10 * i, from.y);
    await page.mouse.up();
    await idle(page);
    // A second key at frame 60 holds the dragged origin; the emitter's own origin is as it was.
    await expect.poll(() => link(page)).toMatch(/&k=e0\.o@0:0\.38,1\.2:s;60:[\d.]+,1\.2:s(&|$)/);
    expect(/&e=(o:[^;]+);/.exec(await link(page))?.[1]).toBe(own);
    const moved = Number(/;60:([\d.]+),/.exec(await link(page))?.[1]);
    expect(moved).toBeGreaterThan(0.38);
    // Back at frame 0 the arrow is where the first key puts it.
    await seek(page, 0);
    const [atZero] = await page.evaluate(() => window.__billow!.emitterHandles());
    expect(atZero.origin[0]).toBeCloseTo(first.origin[0], 0);
  });
});
