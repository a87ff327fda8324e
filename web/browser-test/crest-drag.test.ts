// Crest edits made by hand in the built app, as an animator would: click a peak while the cape
// plays (playback stops), drag it, Shift-drag it up, drag its rim handle; read the edit in the
// link, the moved peak where the pointer left it and the timeline's mark, which brings the
// playhead back to the edit; change the blend in the panel; undo; delete. The test reads what the page shows and the link, nothing else.
import type { Browser, Page } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { boxOf, frame, idle, launchChromium, pagePerTest, playing } from './app-driver';

let browser: Browser;

beforeAll(async () => {
  browser = await launchChromium();
});

afterAll(async () => {
  await browser?.close();
});

type ShownPeak = NonNullable<Window['__billow']>['peaks'] extends () => (infer P)[] ? P : never;

function peaks(p: Page): Promise<ShownPeak[]> {
  return p.evaluate(() => window.__billow!.peaks());
}

/** The shown peak with this emitter and key, or undefined. */
async function peakOf(p: Page, ref: { emitter: number; peak: number }): Promise<ShownPeak | undefined> {
  return (await peaks(p)).find((q) => q.ref.emitter === ref.emitter && q.ref.peak === ref.peak);
}

/** A peak well inside the pattern canvas, grown in (life 1), and far from every other peak on screen. */
async function aLonePeak(p: Page): Promise<ShownPeak> {
  const canvas = await boxOf(p, '#pattern-canvas');
  const all = await peaks(p);
  const candidates = all.filter(
    (q) =>
      q.life > 0.99 &&
      q.x > 80 &&
      q.y > 80 &&
      q.x < canvas.width - 80 &&
      q.y < canvas.height - 80 &&
      all.every((o) => o === q || Math.hypot(o.x - q.x, o.y - q.y) > 24),
  );
  expect(candidates.length, 'a grown peak alone on screen').toBeGreaterThan(0);
  return candidates[0];
}

/** Presses at (x, y) in the pattern canvas, moves by (dx, dy) in steps, releases; Shift held when asked. */
async function drag(p: Page, x: number, y: number, dx: number, dy: number, shift = false): Promise<void> {
  const canvas = await boxOf(p, '#pattern-canvas');
  const from = { x: canvas.x + x, y: canvas.y + y };
  if (shift) await p.keyboard.down('Shift');
  await p.mouse.move(from.x, from.y);
  await p.mouse.down();
  for (let i = 1; i <= 8; i++) await p.mouse.move(from.x + (dx * i) / 8, from.y + (dy * i) / 8);
  await p.mouse.up();
  if (shift) await p.keyboard.up('Shift');
  await idle(p);
}

function link(p: Page): Promise<string> {
  return p.evaluate(() => location.hash);
}

/** The crest edits the link holds, as `emitter.peak@frame:du,dv:height:weight:blend` strings. */
async function editsInLink(p: Page): Promise<string[]> {
  const entry = /&c=([^&]*)/.exec(await link(p))?.[1];
  return entry ? entry.split(';') : [];
}

describe('crest edits by hand', () => {
  let page: Page;
  pagePerTest(
    () => browser,
    (app) => (page = app.page),
  );

  it('stops playback at a click on a peak, moves the peak where it is dragged, and undoes the move', async () => {
    await expect.poll(() => playing(page)).toBe(true);
    await expect.poll(async () => (await peaks(page)).length).toBeGreaterThan(3);
    // A click on a peak selects it and stops the cape: an edit belongs to a frame.
    const first = await aLonePeak(page);
    const canvas = await boxOf(page, '#pattern-canvas');
    await page.mouse.click(canvas.x + first.x, canvas.y + first.y);
    await expect.poll(() => playing(page)).toBe(false);
    await idle(page);
    const panel = page.locator('.crest-edit-panel');
    await expect.poll(() => panel.isVisible()).toBe(true);

    const peak = await aLonePeak(page);
    const at = await frame(page);
    await drag(page, peak.x, peak.y, 60, -30);
    const edits = await editsInLink(page);
    expect(edits).toHaveLength(1);
    expect(edits[0]).toMatch(new RegExp(`^0\\.${peak.ref.peak}@${at}:-?[\\d.]+,-?[\\d.]+:0:0:12$`));
    const moved = await peakOf(page, peak.ref);
    expect(moved, 'the dragged peak is still on the cloth').toBeDefined();
    // It lies under the pointer's release (the free-edge rule may nudge it by a pixel or two).
    expect(Math.hypot(moved!.x - (peak.x + 60), moved!.y - (peak.y - 30))).toBeLessThan(3);
    // Its ring and the timeline's mark show the edit.
    expect(await page.locator(`.timeline-crest-edit[data-edit-frame="${at}"]`).count()).toBe(1);
    expect(await page.locator('.crest-edit-panel').textContent()).toContain('edited');

    // Away from the edit, its timeline mark brings the playhead back with the peak selected.
    await page.locator('[data-field="crest.deselect"] button').click();
    await page.locator('.timeline-scrub').fill('0');
    await expect.poll(() => frame(page)).toBe(0);
    await expect.poll(() => panel.isVisible()).toBe(false);
    await page.locator(`.timeline-crest-edit[data-edit-frame="${at}"]`).click();
    await expect.poll(() => frame(page)).toBe(at);
    await idle(page);
    await expect.poll(() => panel.textContent()).toContain(`frame ${at} (emitter ${peak.ref.emitter + 1}, peak ${peak.ref.peak}): edited`);

    // Undo takes the edit away, and the peak is where it was.
    await page.keyboard.press('Control+z');
    await idle(page);
    expect(await editsInLink(page)).toEqual([]);
    const back = await peakOf(page, peak.ref);
    expect(Math.hypot(back!.x - peak.x, back!.y - peak.y)).toBeLessThan(0.5);
  });

  it('raises a peak with a Shift-drag up, widens it with its rim handle, and sets the blend in the panel', async () => {
    const canvas = await boxOf(page, '#pattern-canvas');
    await expect.poll(async () => (await peaks(page)).length).toBeGreaterThan(3);
    const chosen = await aLonePeak(page);
    await page.mouse.click(canvas.x + chosen.x, canvas.y + chosen.y);
    await expect.poll(() => playing(page)).toBe(false);
    await idle(page);
    const peak = (await peakOf(page, chosen.ref))!;

    // 100 px up raises the peak 5 cm (RISE_PER_PX), scaled back by its life into the edit.
    await drag(page, peak.x, peak.y, 0, -100, true);
    const raised = (await peakOf(page, peak.ref))!;
    expect(raised.height - peak.height).toBeGreaterThan(0.04);
    expect(Math.hypot(raised.x - peak.x, raised.y - peak.y), 'a Shift-drag does not move the peak').toBeLessThan(0.5);

    // The handle on the rim, ahead along the travel: dragged outward, the crest's radius follows it.
    const { handle } = raised;
    const len = Math.hypot(handle.x - raised.x, handle.y - raised.y);
    const pxPerMetre = len / raised.weight;
    const out = 20;
    await drag(page, handle.x, handle.y, ((handle.x - raised.x) / len) * out, ((handle.y - raised.y) / len) * out);
    const widened = (await peakOf(page, peak.ref))!;
    expect(widened.weight - raised.weight).toBeGreaterThan((0.8 * out) / pxPerMetre);
    const edits = await editsInLink(page);
    expect(edits).toHaveLength(1);
    const [, , height, weight, blend] = edits[0].split(':');
    expect(Number(height)).toBeGreaterThan(0.04);
    expect(Number(weight)).toBeGreaterThan(0);
    expect(blend).toBe('12');

    // The panel names the edit and sets its blend.
    const field = page.locator('[data-field="crest.blend"] input');
    await field.fill('30');
    await field.press('Enter');
    await idle(page);
    await expect.poll(async () => (await editsInLink(page))[0]?.split(':')[4]).toBe('30');
    // Delete from the panel takes it away.
    await page.locator('[data-field="crest.remove"] button').click();
    await idle(page);
    expect(await editsInLink(page)).toEqual([]);
    expect(await page.locator('.timeline-crest-edit').count()).toBe(0);
  });

  it('selects the crest under a click on the 3D cape, and not on a double click or an orbit drag', async () => {
    await expect.poll(async () => (await peaks(page)).length).toBeGreaterThan(3);
    const cape = await boxOf(page, '#cape-canvas');
    const panel = page.locator('.crest-edit-panel');
    // The cape hangs in the middle of the view, in front of the mannequin's back.
    const middle = { x: cape.x + cape.width / 2, y: cape.y + cape.height * 0.55 };
    // A double click resets the view and selects nothing: the cape plays on.
    await page.mouse.dblclick(middle.x, middle.y);
    await page.waitForTimeout(1000);
    expect(await playing(page)).toBe(true);
    expect(await panel.isVisible()).toBe(false);
    // A click there is on a crest: it selects its peak, and the cape stops.
    await page.mouse.click(middle.x, middle.y);
    // The click waits out a double click's interval, then the next drawn frame shows the panel.
    await expect.poll(() => panel.isVisible(), { timeout: 15_000 }).toBe(true);
    expect(await playing(page)).toBe(false);
    expect(await panel.textContent()).toMatch(/Crest at frame \d+ \(emitter \d, peak -?\d+\)/);
    await page.locator('[data-field="crest.deselect"] button').click();
    await expect.poll(() => panel.isVisible()).toBe(false);
    // An orbit (a press that moves) selects nothing.
    await page.mouse.move(middle.x, middle.y);
    await page.mouse.down();
    await page.mouse.move(middle.x + 40, middle.y, { steps: 4 });
    await page.mouse.up();
    await page.waitForTimeout(1000);
    expect(await panel.isVisible()).toBe(false);
  });
});
