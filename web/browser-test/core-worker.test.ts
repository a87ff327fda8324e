// The core in its worker, in the built app: the page answers input while the core computes a
// costly scene, shows the progress, and the newest edit supersedes the one before (which never
// shows); a trap in the core and a lost WebGL context each give a message and Reload, and Reload
// brings back the same scene (the link and the imported cape kept in the browser).
import type { Browser, Page } from 'playwright-core';
import { afterAll, afterEach, beforeAll, describe, expect, inject, it } from 'vitest';
import { makeFixtures } from '../test/fixtures/make-fixtures';
import { enter, launchChromium, newGuardedPage, OpenedPages, pause } from './app-driver';
import type { AppPage } from './app-driver';

/**
 * A valid scene whose seeks take seconds in wasm but whose mesh is light to draw (SwiftShader draws
 * on the CPU): the paper profile at 20k vertices, six emitters of spacing 0.06 and speed 0.003, and
 * the widest smoothing in time (about 1.8 s per seek in Node's wasm on the loaded build machine).
 */
const COSTLY = `#v=1&res=20000&profile=paper&timeSmooth=0.25&${[0.38, 0.43, 0.48, 0.53, 0.58, 0.63]
  .map((x) => `e=o:${x},1.2;d:0,-1;s:0.003;sp:0.06;h:0.035,0.06;w:0.2,0.3;j:0.04`)
  .join('&')}`;

/**
 * The longest the page's main thread may go without running a task while the core computes: the
 * issue's 100 ms for an input's response. The main thread does not compute frames, so this holds
 * however slow the machine is.
 */
const MAX_MAIN_THREAD_GAP_MS = 100;

/** The app's first frame of the costly scene waits for a seek of it in the worker (seconds to a minute). */
const COSTLY_READY_MS = 240_000;

let browser: Browser;
let fixtures: Map<string, Uint8Array>;
const pages = new OpenedPages();
const guarded: AppPage[] = [];

beforeAll(async () => {
  browser = await launchChromium();
  fixtures = await makeFixtures();
});

afterEach(async () => {
  const problems = [...(await pages.closeAll())];
  for (const app of guarded.splice(0)) {
    await app.page.close();
    problems.push(...app.problems);
  }
  expect(problems, 'console errors, page errors and dialogs').toEqual([]);
});

afterAll(async () => {
  await browser?.close();
});

/** Opens `hash` in a guarded page that records every link the app writes into the address bar. */
async function openRecorded(hash: string, timeout: number): Promise<Page> {
  const app = await newGuardedPage(browser);
  guarded.push(app);
  await app.page.addInitScript(() => {
    const written: string[] = [];
    (window as unknown as { __links: string[] }).__links = written;
    for (const name of ['replaceState', 'pushState'] as const) {
      const original = history[name].bind(history);
      history[name] = (data: unknown, unused: string, url?: string | URL | null) => {
        written.push(String(url ?? ''));
        original(data, unused, url);
      };
    }
  });
  await app.page.goto(`${inject('baseUrl')}${hash}`);
  await app.page.waitForSelector('body[data-state="ready"]', { timeout });
  return app.page;
}

/** Starts measuring the longest gap between the main thread's timer tasks. */
async function startHeartbeat(page: Page): Promise<void> {
  await page.evaluate(() => {
    const beat = { last: performance.now(), maxGap: 0, running: true };
    (window as unknown as { __beat: typeof beat }).__beat = beat;
    const tick = () => {
      if (!beat.running) return;
      const now = performance.now();
      beat.maxGap = Math.max(beat.maxGap, now - beat.last);
      beat.last = now;
      setTimeout(tick, 4);
    };
    setTimeout(tick, 4);
  });
}

async function stopHeartbeat(page: Page): Promise<number> {
  return page.evaluate(() => {
    const beat = (window as unknown as { __beat: { maxGap: number; running: boolean } }).__beat;
    beat.running = false;
    return beat.maxGap;
  });
}

function linksWritten(page: Page): Promise<string[]> {
  return page.evaluate(() => (window as unknown as { __links: string[] }).__links.slice());
}

function frameHash(page: Page, frames: number): Promise<string> {
  return page.evaluate((n) => window.__billow!.frameHash(n), frames);
}

describe('the page never blocks', () => {
  it('answers input while the core computes a costly scene, shows progress, and the newest edit supersedes the one before', async () => {
    const page = await openRecorded(COSTLY, COSTLY_READY_MS);
    // Space pauses (the page has the focus after load); pause() would also wait for the topbar to
    // stay still over two display refreshes, which a CPU-drawn costly scene can take long to give.
    await page.keyboard.press('Space');
    await page.waitForSelector('#timeline[data-playing="false"]', { state: 'attached', timeout: 60_000 });
    await startHeartbeat(page);
    const busy = page.locator('[data-testid="core-busy"]');

    await enter(page, 'seed', '5');
    // The change's seek runs in the worker: its progress shows while the page stays live.
    await expect.poll(() => busy.textContent(), { timeout: 60_000 }).toMatch(/Applying the parameters… \d+% \(/);
    await enter(page, 'seed', '6');
    // The panel shows the newest value at once, while the core still computes.
    expect(await page.locator('[data-field="seed"] input').inputValue()).toBe('6');
    expect(await busy.isVisible()).toBe(true);

    await page.waitForFunction(() => window.__billow!.link().includes('seed=6'), undefined, { timeout: COSTLY_READY_MS });
    const gap = await stopHeartbeat(page);
    expect(gap).toBeLessThan(MAX_MAIN_THREAD_GAP_MS);
    await expect.poll(() => busy.isHidden(), { timeout: 60_000 }).toBe(true);
    // The first edit was superseded: no link ever held its seed.
    expect((await linksWritten(page)).filter((link) => link.includes('seed=5'))).toEqual([]);
  }, 600_000);

  it('reports the worker’s memory for long-run measurements', async () => {
    const { page } = await pages.open(browser, inject('baseUrl'));
    const memory = await page.evaluate(() => window.__billow!.memory());
    // At least the wasm memory's first 64 KiB page.
    expect(memory.wasmBytes).toBeGreaterThanOrEqual(65_536);
  }, 300_000);
});

describe('failures keep the work', () => {
  it('a trap in the core shows a message and Reload; Reload restores the same link, imported cape and frames', async () => {
    const { page, problems } = await pages.open(browser, inject('baseUrl'));
    await page.setInputFiles('#import-input', {
      name: 'cape-seams.glb',
      mimeType: 'application/octet-stream',
      buffer: Buffer.from(fixtures.get('cape-seams.glb')!),
    });
    await page.waitForSelector('.import-panel[data-state="done"]', { timeout: 60_000 });
    // The link names the stored file once it is kept (its hash computed).
    await page.waitForFunction(() => window.__billow!.link().includes('cape='), undefined, { timeout: 60_000 });
    await pause(page);
    const link = await page.evaluate(() => window.__billow!.link());
    const hash = await frameHash(page, 30);

    await page.evaluate(() => window.__billow!.trap());
    const failure = page.locator('[data-testid="failure"]');
    await failure.waitFor({ timeout: 30_000 });
    expect(await failure.textContent()).toContain('The Billow core stopped');
    // The trap is reported as the page's own message, not an uncaught error.
    expect(problems).toEqual([]);

    await Promise.all([page.waitForEvent('load'), page.locator('[data-testid="reload"]').click()]);
    await page.waitForSelector('body[data-state="ready"]', { timeout: 60_000 });
    await expect.poll(() => page.evaluate(() => window.__billow!.imports().cape), { timeout: 60_000 }).toBe('Cape');
    expect(await page.evaluate(() => window.__billow!.link())).toBe(link);
    expect(await frameHash(page, 30)).toBe(hash);
    expect(await failure.count()).toBe(0);
  }, 300_000);

  it('a lost WebGL context shows a message and Reload; Reload opens the same scene', async () => {
    const { page } = await pages.open(browser, `${inject('baseUrl')}#v=1&seed=77&gust=0.5`);
    await pause(page);
    const link = await page.evaluate(() => window.__billow!.link());
    const hash = await frameHash(page, 10);
    await page.evaluate(() => {
      const canvas = document.getElementById('cape-canvas') as HTMLCanvasElement;
      const gl = canvas.getContext('webgl2');
      gl?.getExtension('WEBGL_lose_context')?.loseContext();
    });
    const failure = page.locator('[data-testid="failure"]');
    await failure.waitFor({ timeout: 30_000 });
    expect(await failure.textContent()).toContain('lost its GPU context');
    await Promise.all([page.waitForEvent('load'), page.locator('[data-testid="reload"]').click()]);
    await page.waitForSelector('body[data-state="ready"]', { timeout: 60_000 });
    expect(await page.evaluate(() => window.__billow!.link())).toBe(link);
    expect(await frameHash(page, 10)).toBe(hash);
  }, 300_000);
});
