// Importing the user's own cape and avatar through the Import… button's file input, as a user
// would: the generated fixtures (web/test/fixtures/make-fixtures.ts) go in with setInputFiles, the
// imported cape and avatar animate, and a corrupt file gets its message while the cape in place
// keeps animating. Each test has a fresh page and ends with no console or page errors.
import type { Browser, Page } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, inject, it } from 'vitest';
import { makeFixtures } from '../test/fixtures/make-fixtures';
import { launchChromium, pagePerTest, pause, settle, waitFrames } from './app-driver';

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

function deformability(page: Page): Promise<number[]> {
  return page.evaluate(() => window.__billow!.deformability());
}

function link(page: Page): Promise<string> {
  return page.evaluate(() => window.__billow!.link());
}

function frameHash(page: Page, frames: number): Promise<string> {
  return page.evaluate((n) => window.__billow!.frameHash(n), frames);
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
  let page: Page;
  const pages = pagePerTest(
    () => browser,
    (app) => (page = app.page),
  );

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

  it('fits the default cape to a humanoid avatar’s skeleton and says so; a mirrored skeleton gets the shape’s fit and why', async () => {
    await choose(page, 'avatar-humanoid.glb');
    expect(await importEnded(page)).toBe('picking');
    await page.locator('.mesh-picker li[data-mesh="Humanoid"] button', { hasText: 'as avatar' }).click();
    await expect.poll(async () => (await imports(page)).avatar).toBe('Humanoid');
    await expect
      .poll(() => page.locator('.notice-info').last().textContent())
      .toContain(
        "The cape is fitted to the avatar's skeleton: its neck (mixamorig:Neck) and shoulders (mixamorig:LeftArm, mixamorig:RightArm).",
      );
    await page.locator('.mesh-picker-close').click();
    await expectAnimating(page);
    await choose(page, 'avatar-humanoid-mirrored.glb');
    expect(await importEnded(page)).toBe('picking');
    await page.locator('.mesh-picker li[data-mesh="Humanoid"] button', { hasText: 'as avatar' }).click();
    await expect
      .poll(() => page.locator('.notice-info').last().textContent())
      .toContain(
        "The cape is fitted to the avatar's shape, not its skeleton: the joint mixamorig:LeftArm is on the wrong side of the neck",
      );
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

  it('keeps the imported cape and avatar across a reload, with the same frames', async () => {
    await choose(page, 'cape-and-avatar.glb');
    expect(await importEnded(page)).toBe('picking');
    await page.locator('.mesh-picker li[data-mesh="Cape"] button', { hasText: 'as cape' }).click();
    await expect.poll(async () => (await imports(page)).cape).toBe('Cape');
    await page.locator('.mesh-picker li[data-mesh="Avatar"] button', { hasText: 'as avatar' }).click();
    await expect.poll(async () => (await imports(page)).avatar).toBe('Avatar');
    await page.locator('.mesh-picker-close').click();
    await waitFrames(page, 2);
    // The link names both by hash once they are stored (both come from one file: one hash).
    await expect
      .poll(() => link(page))
      .toMatch(/&cape=[0-9a-f]{64}&capeMesh=\d+&capeName=cape-and-avatar\.glb&avatar=[0-9a-f]{64}&avatarMesh=\d+/);
    const before = { imports: await imports(page), link: await link(page), frames: await frameHash(page, 30) };
    await page.reload();
    await page.waitForSelector('body[data-state="ready"]', { timeout: 60_000 });
    await expect.poll(async () => (await imports(page)).avatar, { timeout: 60_000 }).toBe('Avatar');
    await expect.poll(async () => (await imports(page)).cape).toBe('Cape');
    expect(await imports(page)).toEqual(before.imports);
    expect(await link(page)).toBe(before.link);
    // The same cape, avatar, pins and parameters: the core computes the same 30 frames, bit for bit.
    expect(await frameHash(page, 30)).toBe(before.frames);
    await expectAnimating(page);
  });

  it('asks for a linked file this browser lacks by name, and loads it once supplied', async () => {
    await choose(page, 'cape-seams.glb');
    expect(await importEnded(page)).toBe('done');
    await expect.poll(() => link(page)).toContain('&capeName=cape-seams.glb');
    // The emitters placed for the cape are applied on the next frame; the link already has them.
    await waitFrames(page, 2);
    const shared = await link(page);
    const frames = await frameHash(page, 20);
    // A new page is a new browser context: its IndexedDB has never seen the file.
    const { page: other } = await pages.open(browser, `${inject('baseUrl')}#${shared}`);
    const prompt = other.locator('[data-testid="missing-imports"]');
    await expect.poll(() => prompt.textContent()).toContain('the cape “cape-seams.glb”');
    expect((await imports(other)).cape).toBeNull();
    await expectAnimating(other);
    await other.setInputFiles('[data-testid="missing-imports"] input[type="file"]', {
      name: 'cape-seams.glb',
      mimeType: 'application/octet-stream',
      buffer: Buffer.from(fixtures.get('cape-seams.glb')!),
    });
    await expect.poll(async () => (await imports(other)).cape, { timeout: 60_000 }).toBe('Cape');
    await expect.poll(() => prompt.count()).toBe(0);
    expect(await link(other)).toBe(shared);
    expect(await frameHash(other, 20)).toBe(frames);
  });

  it('paints a stroke that changes the deformability, and undo restores it exactly', async () => {
    await choose(page, 'cape-seams.glb');
    expect(await importEnded(page)).toBe('done');
    await pause(page);
    const before = await deformability(page);
    const paintGui = page.locator('.lil-gui.lil-root', { has: page.locator('[data-field="paint.painting"]') });
    await paintGui.locator('.lil-title').first().click();
    await paintGui.locator('[data-field="paint.painting"] input').check();
    // The default brush paints a response of 0 across the middle of the pattern, where the cape is free.
    const box = (await page.locator('#pattern-canvas').boundingBox())!;
    const y = box.y + box.height * 0.6;
    await page.mouse.move(box.x + box.width * 0.35, y);
    await page.mouse.down();
    for (let i = 1; i <= 10; i++) await page.mouse.move(box.x + box.width * (0.35 + 0.03 * i), y);
    await page.mouse.up();
    // The stroke reaches the core worker a frame at a time, and its deformability comes back
    // after it: once the worker has answered a request sent after the stroke's last paint (a
    // frame hash, behind it in the worker's queue), the page shows the whole stroke's.
    await settle(page);
    await frameHash(page, 1);
    await settle(page);
    const painted = await deformability(page);
    expect(painted).not.toEqual(before);
    expect(painted.length).toBe(before.length);
    await page.locator('button', { hasText: /^Undo$/ }).click();
    await expect.poll(() => deformability(page)).toEqual(before);
    await page.locator('button', { hasText: /^Redo$/ }).click();
    await expect.poll(() => deformability(page)).toEqual(painted);
  });

  it('keeps the imported cape and its link keys when a preset changes the wind', async () => {
    await choose(page, 'cape-seams.glb');
    expect(await importEnded(page)).toBe('done');
    await expect.poll(() => link(page)).toContain('&capeName=cape-seams.glb');
    const before = await link(page);
    const keys = before.slice(before.indexOf('&cape='));
    await page.locator('.panel-preset-select').selectOption({ label: 'Gale' });
    // The preset's wind is in the link (its own parameters), the cape's keys stay at its end.
    await expect.poll(() => link(page)).not.toBe(before);
    expect((await link(page)).endsWith(keys)).toBe(true);
    expect((await imports(page)).cape).toBe('Cape');
    await expectAnimating(page);
  });
});
