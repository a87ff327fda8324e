// Drives the built app in Debian's chromium (WebGL2 through SwiftShader) the way a user would, for
// the browser tests and for `npm run screenshot`. It opens pages (guarded: what went wrong on them
// is collected), reads the state the app publishes on the page (data attributes, a test build's
// window.__billow) and takes screenshots; the one thing that asserts is pagePerTest, the browser
// tests' page setup (a test whose page had problems fails).
import { mkdirSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import type { Browser, ConsoleMessage, Page } from 'playwright-core';
import { afterEach, beforeEach, expect, inject } from 'vitest';
import { decodePng } from './png';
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
/** Screenshots that a failing test leaves for a person to look at (git-ignored). */
export const RESULTS = fileURLToPath(new URL('../../test-results/', import.meta.url));
/** The window the app is designed for, at one device pixel per CSS pixel so screenshots are exact. */
export const VIEWPORT = { width: 1440, height: 860 };
/** The app's first frame waits for the wasm core and SwiftShader's shader compiles: slow on CPU. */
const READY_TIMEOUT_MS = 60_000;

export function launchChromium(): Promise<Browser> {
  mkdirSync(RESULTS, { recursive: true });
  return chromium.launch({ executablePath: CHROMIUM, args: CHROMIUM_ARGS });
}

/** A page of the app and what went wrong on it (console errors, page errors, dialogs). */
export interface AppPage {
  page: Page;
  problems: string[];
}

/** Whether `url` stays on this machine (the served app), or is a page-local scheme (data:, blob:). */
export function isLocalRequest(url: string): boolean {
  let parsed: URL;
  try {
    parsed = new URL(url);
  } catch {
    return false;
  }
  if (!['http:', 'https:', 'ws:', 'wss:'].includes(parsed.protocol)) return ['data:', 'blob:', 'about:'].includes(parsed.protocol);
  return ['127.0.0.1', 'localhost', '[::1]'].includes(parsed.hostname);
}

/**
 * A new page whose problems every browser test asserts are none: console errors (the page's and
 * its workers'), page errors, dialogs, any Content-Security-Policy violation (the app must run
 * under its policy, src/content-security-policy.ts) and any request to another machine (aborted,
 * so nothing a test does leaves it).
 */
export async function newGuardedPage(browser: Browser, viewport = VIEWPORT): Promise<AppPage> {
  const page = await browser.newPage({ viewport, deviceScaleFactor: 1 });
  const problems: string[] = [];
  const onConsole = (where: string) => (message: ConsoleMessage) => {
    if (message.type() === 'error') problems.push(`${where}console error: ${message.text()}`);
  };
  page.on('console', onConsole(''));
  page.on('worker', (worker) => worker.on('console', onConsole(`worker ${worker.url()}: `)));
  page.on('pageerror', (error) => problems.push(`page error: ${error.message}`));
  page.on('dialog', (dialog) => {
    problems.push(`dialog: ${dialog.message()}`);
    void dialog.dismiss();
  });
  await page.exposeFunction('__billowCspViolation', (text: string) => problems.push(`CSP violation: ${text}`));
  await page.addInitScript(() => {
    document.addEventListener('securitypolicyviolation', (event) => {
      const report = (window as unknown as { __billowCspViolation: (text: string) => void }).__billowCspViolation;
      report(`${event.effectiveDirective} blocked ${event.blockedURI || 'inline'} (${event.sourceFile}:${event.lineNumber})`);
    });
  });
  await page.route(
    (url) => !isLocalRequest(url.href),
    (route) => {
      problems.push(`request to another machine: ${route.request().url()}`);
      void route.abort('blockedbyclient');
    },
  );
  return { page, problems };
}

/** Opens the app at `url` (a hash after it is a link) and waits until it is ready. */
export async function openApp(browser: Browser, url: string, viewport = VIEWPORT): Promise<AppPage> {
  const app = await newGuardedPage(browser, viewport);
  await app.page.goto(url);
  await app.page.waitForSelector('body[data-state="ready"]', { timeout: READY_TIMEOUT_MS });
  return app;
}

export async function frame(p: Page): Promise<number> {
  return Number(await p.getAttribute('#timeline', 'data-frame'));
}

export async function playing(p: Page): Promise<boolean> {
  return (await p.getAttribute('#timeline', 'data-playing')) === 'true';
}

/** Waits until the animation has advanced `frames` frames past where it is now. */
export async function waitFrames(p: Page, frames: number): Promise<void> {
  const start = await frame(p);
  await p.waitForFunction(([from, n]) => Number(document.getElementById('timeline')?.dataset.frame) >= from + n, [start, frames] as const, {
    timeout: READY_TIMEOUT_MS,
  });
}

/** Moves the playhead to frame `at` with the scrub bar, and waits until the views show it. */
export async function goTo(p: Page, at: number): Promise<void> {
  await p.locator('.timeline-scrub').fill(String(at));
  await p.waitForFunction((f) => Number(document.getElementById('timeline')?.dataset.frame) === f, at, { timeout: READY_TIMEOUT_MS });
  await idle(p);
}

/** The largest difference between two arrays of numbers, entry by entry. */
export function largestChange(a: readonly number[], b: readonly number[]): number {
  return a.reduce((m, x, i) => Math.max(m, Math.abs(x - b[i])), 0);
}

/** Lets the app draw what it has (two display refreshes). */
export async function settle(p: Page): Promise<void> {
  await p.evaluate(() => new Promise<void>((resolve) => requestAnimationFrame(() => requestAnimationFrame(() => resolve()))));
}

/**
 * Waits until the core worker has answered every request and the views show its latest frame
 * (frames and edits reach the worker and come back asynchronously), then lets the page draw.
 */
export async function idle(p: Page): Promise<void> {
  await p.waitForFunction(() => window.__billow!.idle(), undefined, { timeout: READY_TIMEOUT_MS });
  await settle(p);
}

/**
 * Focuses the page (not a control, so keys reach the app), stops playback and waits for the frame
 * already asked for to arrive, so the frame shown stays put.
 */
export async function pause(p: Page): Promise<void> {
  await p.locator('.topbar').click();
  if (await playing(p)) await p.keyboard.press('Space');
  await p.waitForSelector('#timeline[data-playing="false"]', { state: 'attached' });
  await idle(p);
}

/**
 * Turns the 3D view's shadows off from the View panel: the test browser draws on the CPU
 * (SwiftShader), where the shadows take close to half of a display frame.
 */
export async function shadowsOff(p: Page): Promise<void> {
  await p.locator('.billow-gui .lil-title', { hasText: 'View' }).click();
  await p.locator('[data-field="view.shadows"] input').uncheck();
}

/** Where `selector`'s element is on the page, in CSS pixels; an error if it is not shown. */
export async function boxOf(p: Page, selector: string): Promise<{ x: number; y: number; width: number; height: number }> {
  const box = await p.locator(selector).boundingBox();
  if (!box) throw new Error(`${selector} is not visible`);
  return box;
}

/**
 * A screenshot of one pane, kept in test-results/ under `name` when given. The 3D pane's bottom
 * strip (the live stats text) is left out, so a change in the numbers never passes for a change in
 * the picture.
 */
export async function shot(p: Page, selector: string, name?: string): Promise<Image> {
  const box = await boxOf(p, selector);
  const clip = { x: box.x, y: box.y, width: box.width, height: selector === '#cape-pane' ? box.height * 0.85 : box.height };
  const png = await p.screenshot({ clip, ...(name ? { path: `${RESULTS}${name}.png` } : {}) });
  return decodePng(png);
}

/** Both panes at once, kept in test-results/ as `name`-pattern and `name`-cape when `name` is given. */
export async function panes(p: Page, name?: string): Promise<{ pattern: Image; cape: Image }> {
  const pattern = await shot(p, '#pattern-pane', name && `${name}-pattern`);
  const cape = await shot(p, '#cape-pane', name && `${name}-cape`);
  return { pattern, cape };
}

/**
 * Types `value` into the panel's field named `field` (its data-field), commits it with Enter and
 * lets the app draw: paused, once the core worker has answered the edit and the views show it.
 */
export async function enter(p: Page, field: string, value: string): Promise<void> {
  const input = p.locator(`[data-field="${field}"] input`);
  await input.fill(value);
  await input.press('Enter');
  await settle(p);
  if (await playing(p)) await settle(p);
  else await idle(p);
}

/** The app pages a test opened, to close after it together with what went wrong on any of them. */
export class OpenedPages {
  private readonly opened: AppPage[] = [];

  async open(browser: Browser, url: string, viewport = VIEWPORT): Promise<AppPage> {
    const app = await openApp(browser, url, viewport);
    this.opened.push(app);
    return app;
  }

  /** Closes every page opened since the last call; returns their problems, in the order they came. */
  async closeAll(): Promise<string[]> {
    const pages = this.opened.splice(0);
    await Promise.all(pages.map(({ page }) => page.close()));
    return pages.flatMap(({ problems }) => problems);
  }
}

/**
 * Gives every test of the enclosing describe a fresh app page at the default link, handed to
 * `opened` before the test, and closes every page the test opened after it, failing the test on
 * any console error, page error or dialog they had. The browser is a getter because it is launched
 * in a beforeAll, after describe blocks run. Returns the pages, for a test that opens more.
 */
export function pagePerTest(browser: () => Browser, opened: (app: AppPage) => void): OpenedPages {
  const pages = new OpenedPages();
  beforeEach(async () => {
    opened(await pages.open(browser(), inject('baseUrl')));
  });
  afterEach(async () => {
    expect(await pages.closeAll(), 'console errors, page errors and dialogs').toEqual([]);
  });
  return pages;
}

/** The peak colour of the editor (EDITOR_COLOURS.peak, #4ea1ff). */
const PEAK_RGB = [0x4e, 0xa1, 0xff];

/**
 * The centre of a drawn peak: a 3×3 block of the peak colour with arms reaching 2 px further in all
 * four directions. Peak centres are filled discs 7 px across (anti-aliased at their rim); the
 * circles around them are 1.5 px lines, which can never fill that shape.
 */
export function findPeakDots(image: Image): { x: number; y: number }[] {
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

/**
 * Moves the pointer over the drawn peak centres of `image` (a shot of the pattern pane) until the
 * tooltip describes a peak; false if none does.
 */
export async function hoverAPeak(p: Page, image: Image): Promise<boolean> {
  const box = await boxOf(p, '#pattern-pane');
  // An emitter handle above a peak wins the hover (it has the higher priority): try the next one.
  for (const dot of findPeakDots(image)) {
    await p.mouse.move(box.x + dot.x, box.y + dot.y);
    await settle(p);
    const text = await p.locator('#pattern-tooltip').textContent();
    if ((await p.locator('#pattern-tooltip').isVisible()) && text?.startsWith('Peak')) return true;
  }
  return false;
}
