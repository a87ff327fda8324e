// Importing the user's own cape and avatar through the Import… button's file input, as a user
// would: the generated fixtures (web/test/fixtures/make-fixtures.ts) go in with setInputFiles, the
// imported cape and avatar animate, and a corrupt file gets its message while the cape in place
// keeps animating. Each test has a fresh page and ends with no console or page errors.
import type { Browser, Page } from 'playwright-core';
import { afterAll, afterEach, beforeAll, beforeEach, describe, expect, inject, it } from 'vitest';
import { makeFixtures } from '../test/fixtures/make-fixtures';
import { launchChromium, OpenedPages, waitFrames } from './app-driver';

let browser: Browser;
let fixtures: Map<string, Uint8Array>;

beforeAll(async () => {
  browser = await launchChromium();
  fixtures = await makeFixtures();
});

afterAll(async () => {
  await browser?.close();
});

interface Imports {
  cape: string | null;
  avatar: string | null;
  vertexCount: number;
  uvScale: number | null;
}

function imports(page: Page): Promise<Imports> {
  return page.evaluate(() => window.__billow!.imports());
}

function positionsSum(page: Page): Promise<number> {
  return page.evaluate(() => window.__billow!.positionsSum());
}

/** Chooses fixture files in the Import… button's file input. */
async function choose(page: Page, ...names: string[]): Promise<void> {
  await page.setInputFiles(
    '#import-input',
    names.map((name) => ({ name, mimeType: 'application/octet-stream', buffer: Buffer.from(fixtures.get(name)!) })),
  );
}

/** Waits for the import to end (done or refused) and returns the section's state. */
async function importEnded(page: Page): Promise<string> {
  await page.waitForSelector('.import-panel[data-state="done"], .import-panel[data-state="error"], .import-panel[data-state="picking"]', {
    timeout: 60_000,
  });
  return (await page.getAttribute('.import-panel', 'data-state')) ?? '';
}

/** The cape moves: its positions differ between two frames some frames apart. */
async function expectAnimating(page: Page): Promise<void> {
  const before = await positionsSum(page);
  await waitFrames(page, 3);
  await expect.poll(() => positionsSum(page)).not.toBe(before);
}

describe('import', () => {
  const pages = new OpenedPages();
  let page: Page;

  beforeEach(async () => {
    ({ page } = await pages.open(browser, inject('baseUrl')));
  });

  afterEach(async () => {
    expect(await pages.closeAll(), 'console errors, page errors and dialogs').toEqual([]);
  });

  it('imports a cape with UV seams and animates it', async () => {
    await choose(page, 'cape-seams.glb');
    expect(await importEnded(page)).toBe('done');
    const state = await imports(page);
    expect(state.cape).toBe('Cape');
    // The seam cape: 9 × 11 grid vertices, its middle column twice (two UV islands).
    expect(state.vertexCount).toBe(9 * 11 + 11);
    expect(state.uvScale).toBeGreaterThan(0);
    await expectAnimating(page);
  });

  it('imports a cape and an avatar from one file through the mesh picker, and both animate', async () => {
    await choose(page, 'cape-and-avatar.glb');
    expect(await importEnded(page)).toBe('picking');
    await page.locator('.mesh-picker li[data-mesh="Cape"] button', { hasText: 'as cape' }).click();
    await expect.poll(async () => (await imports(page)).cape).toBe('Cape');
    await page.locator('.mesh-picker li[data-mesh="Avatar"] button', { hasText: 'as avatar' }).click();
    await expect.poll(async () => (await imports(page)).avatar).toBe('Avatar');
    await page.locator('.mesh-picker-close').click();
    await expectAnimating(page);
    await expect.poll(() => page.locator('.import-avatar').textContent()).toContain('Avatar: Avatar');
  });

  it('fits the default cape to an avatar imported alone, and goes back to the mannequin', async () => {
    const defaultVertices = (await imports(page)).vertexCount;
    await choose(page, 'avatar-skinned.glb');
    expect(await importEnded(page)).toBe('picking');
    await page.locator('.mesh-picker li[data-mesh="SkinnedAvatar"] button', { hasText: 'as avatar' }).click();
    await expect.poll(async () => (await imports(page)).avatar).toBe('SkinnedAvatar');
    await page.locator('.mesh-picker-close').click();
    expect((await imports(page)).cape).toBeNull();
    await expectAnimating(page);
    await page.locator('.import-avatar button', { hasText: 'Mannequin' }).click();
    await expect.poll(async () => (await imports(page)).avatar).toBeNull();
    expect((await imports(page)).vertexCount).toBe(defaultVertices);
  });

  it('names what is wrong with a corrupt file and keeps the default cape animating', async () => {
    const before = await imports(page);
    await choose(page, 'bad-garbage.glb');
    await page.waitForSelector('.import-panel[data-state="error"]', { timeout: 60_000 });
    await expect.poll(() => page.locator('.notice-error').last().textContent()).toContain('bad-garbage.glb is not a mesh file');
    expect(await imports(page)).toEqual(before);
    await expectAnimating(page);
  });

  it('names what is wrong with a corrupt file and keeps the imported cape animating', async () => {
    await choose(page, 'cape-seams.glb');
    expect(await importEnded(page)).toBe('done');
    const before = await imports(page);
    await choose(page, 'bad-truncated.glb');
    await page.waitForSelector('.import-panel[data-state="error"]', { timeout: 60_000 });
    await expect.poll(() => page.locator('.notice-error').last().textContent()).toContain('bad-truncated.glb is truncated');
    expect(await imports(page)).toEqual(before);
    await expectAnimating(page);
  });

  it('refuses a cape without UVs by name, the default cape still animating', async () => {
    await choose(page, 'bad-no-uvs.glb');
    // A mesh without UVs is not obviously a cape: the picker offers it as an avatar only.
    expect(await importEnded(page)).toBe('picking');
    await expect.poll(() => page.locator('.mesh-picker li button', { hasText: 'as cape' }).getAttribute('title')).toContain('has no UVs');
    expect(await page.locator('.mesh-picker li button', { hasText: 'as cape' }).isDisabled()).toBe(true);
    await page.locator('.mesh-picker-close').click();
    expect((await imports(page)).cape).toBeNull();
    await expectAnimating(page);
  });
});
