// The page under its Content-Security-Policy: served as a header and written into the built page,
// the app works under it (lil-gui's panels and the export dialog styled from stylesheets, the
// core's wasm and the export worker running), the guard every browser test uses catches a
// violation and a request to another machine, a startup that fails says so with a way back to the
// default scene, and the shipped build has no test hook.
import { mkdtempSync, readdirSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import type { Browser } from 'playwright-core';
import { build } from 'vite';
import { afterAll, afterEach, beforeAll, describe, expect, inject, it } from 'vitest';
import { contentSecurityPolicy } from '../src/content-security-policy';
import { isLocalRequest, launchChromium, newGuardedPage, OpenedPages } from './app-driver';

const CONFIG = fileURLToPath(new URL('../vite.config.ts', import.meta.url));

let browser: Browser;

beforeAll(async () => {
  browser = await launchChromium();
});

afterAll(async () => {
  await browser?.close();
});

describe('the policy', () => {
  it('is served as a header and written into the built page', async () => {
    const response = await fetch(inject('baseUrl'));
    expect(response.headers.get('content-security-policy')).toBe(contentSecurityPolicy());
    const html = await response.text();
    // The meta tag, entity-free as the build writes it, without frame-ancestors (ignored in a meta tag).
    expect(html).toContain(`<meta http-equiv="Content-Security-Policy" content="${contentSecurityPolicy({ meta: true })}" />`);
    expect(contentSecurityPolicy({ meta: true })).not.toContain('frame-ancestors');
    expect(contentSecurityPolicy()).toContain("frame-ancestors 'none'");
    expect(contentSecurityPolicy()).toContain("style-src 'self';");
  });

  it('tells the local addresses from the others', () => {
    expect(
      ['http://127.0.0.1:4173/x.wasm', 'ws://localhost:5173/', 'blob:http://127.0.0.1/1', 'data:font/woff2;base64,AA'].map(isLocalRequest),
    ).toEqual([true, true, true, true]);
    expect(['https://example.com/', 'http://10.0.0.1/', 'http://127.0.0.1.example.com/', 'ftp://localhost/'].map(isLocalRequest)).toEqual([
      false,
      false,
      false,
      false,
    ]);
  });
});

describe('the app under it', () => {
  const pages = new OpenedPages();

  afterEach(async () => {
    expect(await pages.closeAll(), 'console errors, page errors, dialogs, CSP violations, requests elsewhere').toEqual([]);
  });

  it("styles lil-gui's panels and the export dialog from stylesheets, and exports through the worker", async () => {
    const { page } = await pages.open(browser, inject('baseUrl'));
    expect(await page.locator('style').count()).toBe(0); // nothing injected a <style> element
    // lil-gui's stylesheet sizes the panel's text and paints its title from custom properties that
    // ours sets (styles.css: --font-size 12px, --title-background-color #1c2027): both must apply.
    const root = page.locator('.lil-gui.lil-root').first();
    expect(await root.evaluate((el) => getComputedStyle(el).fontSize)).toBe('12px'); // the browser's default is 16px
    const title = await root.evaluate((el) => getComputedStyle(el.querySelector(':scope > .lil-title')!).backgroundColor);
    expect(title).toBe('rgb(28, 32, 39)');
    await page.locator('.panel-action', { hasText: 'Export' }).click();
    const dialog = page.locator('[role="dialog"]', { hasText: 'Export animation' });
    await expect.poll(() => dialog.isVisible()).toBe(true);
    expect(await page.locator('.billow-export-backdrop').evaluate((el) => getComputedStyle(el).position)).toBe('fixed');
    await dialog.locator('select').first().selectOption('pc2');
    await dialog.getByLabel('Frames', { exact: true }).fill('3');
    await dialog.getByRole('button', { name: 'Export', exact: true }).click();
    await expect.poll(() => dialog.textContent(), { timeout: 60_000 }).toMatch(/× 3 frames/);
  });
});

describe('the guard', () => {
  it('records a CSP violation and a request to another machine (aborted)', async () => {
    const { page, problems } = await newGuardedPage(browser);
    await page.goto(inject('baseUrl'));
    await page.waitForSelector('body[data-state="ready"]', { timeout: 60_000 });
    await page.evaluate(() => {
      const style = document.createElement('style');
      style.textContent = 'body { color: red; }';
      document.head.append(style);
    });
    // connect-src falls back to default-src 'self': the page itself refuses; the guard also aborts.
    await page.evaluate(() => fetch('https://example.com/').catch(() => undefined));
    await expect.poll(() => problems.some((p) => p.startsWith('CSP violation: style-src-elem blocked inline'))).toBe(true);
    await expect.poll(() => problems.some((p) => p.startsWith('CSP violation: connect-src blocked https://example.com'))).toBe(true);
    // From a page that is not under the policy, the request itself reaches the guard.
    const other = await newGuardedPage(browser);
    await other.page.goto('about:blank');
    await other.page.evaluate(() => fetch('https://example.com/').catch(() => undefined));
    // (Chromium also logs the aborted load as a console error, which the guard records as well.)
    expect(other.problems).toContain('request to another machine: https://example.com/');
    await Promise.all([page.close(), other.page.close()]);
  });
});

describe('a startup that fails', () => {
  it('shows a readable message and a link to the default scene, which opens', async () => {
    const { page, problems } = await newGuardedPage(browser);
    // A test build's fault: the App is not made (?failStartup), as when a link held what it cannot handle.
    await page.goto(`${inject('baseUrl')}?failStartup#v=1&seed=3`);
    await page.waitForSelector('body[data-state="failed"]', { timeout: 60_000 });
    expect(await page.locator('.fatal h1').textContent()).toBe('Billow could not open this page');
    expect(await page.locator('.fatal p').textContent()).toContain('startup failed on purpose');
    const back = page.locator('.fatal a', { hasText: 'Open the default scene' });
    expect(await back.getAttribute('href')).toBe(new URL(inject('baseUrl')).pathname);
    await back.click();
    await page.waitForSelector('body[data-state="ready"]', { timeout: 60_000 });
    const opened = new URL(page.url());
    expect(opened.search).toBe('');
    // The link the app writes for the default scene (seed 1), not the failed one's seed 3.
    expect(opened.hash).toMatch(/^#v=1&seed=1&/);
    // The page logs the error it caught, for whoever debugs it; nothing else went wrong.
    expect(problems).toEqual([expect.stringContaining('startup failed on purpose')]);
    await page.close();
  });
});

describe('the shipped build', () => {
  it('has no test hook', async () => {
    const outDir = mkdtempSync(join(tmpdir(), 'billow-build-'));
    try {
      await build({ configFile: CONFIG, logLevel: 'warn', mode: 'production', build: { outDir, emptyOutDir: true } });
      const scripts = readdirSync(join(outDir, 'assets')).filter((f) => f.endsWith('.js'));
      expect(scripts.length).toBeGreaterThan(0); // the app, its workers
      const hooked = scripts.filter((f) => /__billow|failStartup/.test(readFileSync(join(outDir, 'assets', f), 'utf8')));
      expect(hooked).toEqual([]);
    } finally {
      rmSync(outDir, { recursive: true, force: true });
    }
  });
});
