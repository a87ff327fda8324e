// Direct manipulation and links in the built app, driven with the mouse and keyboard: dragging an
// emitter's tip changes the URL, and that URL opened in a new page gives bit-identical frames; undo
// restores the previous URL; hostile links run nothing and say what they rejected; Delete and `?`
// do what the shortcuts list says.
import type { Browser, Page } from 'playwright-core';
import { afterAll, afterEach, beforeAll, describe, expect, inject, it } from 'vitest';
import { boxOf, launchChromium, OpenedPages, pause, settle } from './app-driver';
import type { AppPage } from './app-driver';

/** Frames hashed to compare two pages: two seconds at 30 fps, past the peaks' first crossing. */
const HASH_FRAMES = 60;

let browser: Browser;
const pages = new OpenedPages();

/** The app opened at a link (`hash`, empty for the default scene) in a page of its own. */
function open(hash = ''): Promise<AppPage> {
  return pages.open(browser, `${inject('baseUrl')}${hash}`);
}

function hashOf(url: string): string {
  return new URL(url).hash;
}

/** Waits until the URL has stopped changing (the app throttles its writes during a drag). */
async function stableUrl(p: Page): Promise<string> {
  let last = p.url();
  for (let i = 0; i < 40; i++) {
    await p.waitForTimeout(150);
    const now = p.url();
    if (now === last) return now;
    last = now;
  }
  return last;
}

/** Presses Ctrl+Z with the page focused (not a control) and expects the link to return to `url`. */
async function expectUndoTo(p: Page, url: string): Promise<void> {
  await p.locator('.topbar').click();
  await p.keyboard.press('Control+z');
  await expect.poll(() => stableUrl(p)).toBe(url);
}

async function handles(p: Page): Promise<{ origin: [number, number]; tip: [number, number] }[]> {
  await settle(p);
  return p.evaluate(() => window.__billow?.emitterHandles() ?? []);
}

async function frameHash(p: Page): Promise<string> {
  return p.evaluate((n) => window.__billow?.frameHash(n) ?? '', HASH_FRAMES);
}

async function emitterCount(p: Page): Promise<number> {
  return (await handles(p)).length;
}

beforeAll(async () => {
  browser = await launchChromium();
});

afterEach(async () => {
  expect(await pages.closeAll(), 'console errors, page errors and dialogs').toEqual([]);
});

afterAll(async () => {
  await browser?.close();
});

describe('editing emitters and sharing links', () => {
  it('writes a versioned link on start', async () => {
    const { page } = await open();
    expect(hashOf(page.url())).toMatch(/^#v=1&seed=/);
  });

  it('drag an emitter tip → the URL changes → that URL in a new page gives identical frames; undo restores the URL', async () => {
    const { page } = await open();
    await pause(page);
    const before = await stableUrl(page);
    const canvas = await boxOf(page, '#pattern-canvas');
    const [first] = await handles(page);
    const from = { x: canvas.x + first.tip[0], y: canvas.y + first.tip[1] };
    // Hovering the tip shows the aiming cursor.
    await page.mouse.move(from.x, from.y);
    await settle(page);
    expect(await page.locator('#pattern-canvas').evaluate((c) => (c as HTMLCanvasElement).style.cursor)).toBe('crosshair');
    await page.mouse.down();
    // Sideways and longer, in several moves like a hand would: the 3D view follows each one.
    for (let i = 1; i <= 8; i++) {
      await page.mouse.move(from.x + 9 * i, from.y + 5 * i);
      await settle(page);
    }
    await page.mouse.up();
    const after = await stableUrl(page);
    expect(hashOf(after)).not.toBe(hashOf(before));
    expect(hashOf(after)).toMatch(/^#v=1&/);
    // The first emitter's direction and step changed; the link says so.
    const firstEmitter = (url: string): string | undefined =>
      hashOf(url)
        .split('&')
        .find((t) => t.startsWith('e='));
    expect(firstEmitter(after)).not.toBe(firstEmitter(before));
    const hash = await frameHash(page);
    expect(hash).toMatch(/^[0-9a-f]{16}$/);

    const copy = await open(hashOf(after));
    expect(copy.page.url()).toBe(after);
    await expect(copy.page.locator('.notice-error').count()).resolves.toBe(0);
    expect(await frameHash(copy.page)).toBe(hash);
    await copy.page.close(); // it stops drawing: the undo below has the machine to itself

    // The whole drag is one undo step.
    await expectUndoTo(page, before);
    await page.keyboard.press('Control+Shift+z');
    await expect.poll(() => stableUrl(page)).toBe(after);
  });

  it('runs nothing from a hostile link and names the rejected fields', async () => {
    const img = encodeURIComponent('<img src=x onerror=alert(1)>');
    const hostile = `#v=1&profile=${img}&pin=javascript:alert(1)&${img}=1&e=o:javascript:alert(2);s:${img}`;
    const { page, problems } = await open(hostile);
    const notice = page.locator('.notice-error');
    await expect.poll(() => notice.count()).toBeGreaterThan(0);
    const text = (await notice.first().textContent()) ?? '';
    for (const field of ['profile', 'pinRadius', 'emitters[0].origin', 'emitters[0].speed']) expect(text).toContain(field);
    // Shown as text: the page holds no element made from the link.
    expect(await page.locator('#notices img, .notice img').count()).toBe(0);
    expect(await page.evaluate(() => document.querySelectorAll('img[src="x"]').length)).toBe(0);
    await page.waitForTimeout(500);
    expect(problems).toEqual([]);
    // And the app runs on the defaults for those fields, with a clean link again.
    expect(hashOf(page.url())).toContain('&profile=smooth&');
    expect(hashOf(page.url())).not.toContain('javascript');
  });

  it('selects an emitter by clicking its arrow and deletes it with Delete, never the last one', async () => {
    const { page } = await open();
    await pause(page);
    const canvas = await boxOf(page, '#pattern-canvas');
    expect(await emitterCount(page)).toBe(2);
    const second = (await handles(page))[1];
    await page.mouse.click(canvas.x + second.origin[0], canvas.y + second.origin[1]);
    await expect.poll(() => page.locator('.panel-emitter-label').textContent()).toBe('Emitter E2');
    await page.keyboard.press('Delete');
    await expect.poll(() => emitterCount(page)).toBe(1);
    expect(hashOf(await stableUrl(page)).match(/&e=/g)).toHaveLength(1);
    await page.keyboard.press('Delete');
    await expect.poll(() => page.locator('.notice', { hasText: 'at least one emitter' }).count()).toBe(1);
    expect(await emitterCount(page)).toBe(1);
    // Add and duplicate from the panel; undo takes them back one at a time.
    await page.locator('.panel-emitter-add').click();
    await expect.poll(() => emitterCount(page)).toBe(2);
    await page.locator('.panel-emitter-duplicate').click();
    await expect.poll(() => emitterCount(page)).toBe(3);
    await page.keyboard.press('Control+z');
    await expect.poll(() => emitterCount(page)).toBe(2);
  });

  it('makes one continuous slider drag one undo step', async () => {
    const { page } = await open();
    await pause(page);
    const before = await stableUrl(page);
    const slider = await boxOf(page, '[data-field="emitters.0.spacing"] .lil-slider');
    const y = slider.y + slider.height / 2;
    await page.mouse.move(slider.x + slider.width * 0.2, y);
    await page.mouse.down();
    for (let i = 1; i <= 6; i++) {
      await page.mouse.move(slider.x + slider.width * (0.2 + 0.1 * i), y);
      await settle(page);
    }
    await page.mouse.up();
    const after = await stableUrl(page);
    expect(after).not.toBe(before);
    await expectUndoTo(page, before);
  });

  it('makes a preset one step: its link in the URL, undone by Ctrl+Z', async () => {
    const { page } = await open();
    await pause(page);
    const before = await stableUrl(page);
    const select = page.locator('.panel-preset-select');
    await select.selectOption({ label: 'Gale' });
    await expect.poll(() => stableUrl(page)).not.toBe(before);
    expect((hashOf(page.url()).match(/&e=/g) ?? []).length).toBe(3);
    await expectUndoTo(page, before);
  });

  it('shows the shortcuts with ? and closes them with Esc; keys typed into a field do nothing else', async () => {
    const { page } = await open();
    await pause(page);
    await page.keyboard.press('?');
    const dialog = page.locator('[role="dialog"]', { hasText: 'Keyboard shortcuts' });
    await expect.poll(() => dialog.isVisible()).toBe(true);
    await page.keyboard.press('Escape');
    await expect.poll(() => dialog.count()).toBe(0);

    const seed = page.locator('[data-field="seed"] input');
    await seed.click();
    await page.keyboard.press('?');
    await page.keyboard.press('Space');
    await page.keyboard.press('Backspace');
    expect(await dialog.count()).toBe(0);
    expect(await page.getAttribute('#timeline', 'data-playing')).toBe('false');
    expect(await emitterCount(page)).toBe(2);
  });
});
