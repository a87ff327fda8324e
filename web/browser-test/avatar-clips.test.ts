// An imported avatar's own clips in the built app: the rig fixture (web/test/fixtures/make-rig.ts,
// written to a temporary file) imported as the avatar through the Import… input, the Character
// picker listing its clips, Walk picked and played on the avatar's mesh (its drawn vertices move
// from frame to frame), the link carrying clip=Walk, and a reload of that link (the avatar kept in
// IndexedDB) playing Walk on the avatar again.
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import type { Browser, Page } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { rigOfImported } from '../src/core/avatar-rig';
import { readGltf } from '../src/import/read-gltf';
import { makeRigGlb } from '../test/fixtures/make-rig';
import { loadTestCore } from '../test/load-core';
import { goTo, idle, largestChange, launchChromium, pagePerTest, pause } from './app-driver';

let browser: Browser;
const dir = mkdtempSync(join(tmpdir(), 'billow-avatar-clips-'));
const file = join(dir, 'walker.glb');
/** The fixture's Body skinned by the core's own Rig at clip `clip`'s time `t` (what the page must draw). */
let skinnedByCore: (clip: number, t: number) => Float32Array;

beforeAll(async () => {
  browser = await launchChromium();
  const glb = await makeRigGlb();
  writeFileSync(file, glb);
  loadTestCore();
  const body = (await readGltf(glb, 'walker.glb')).find((m) => m.name === 'Body')!;
  skinnedByCore = (clip, t) => {
    const rig = rigOfImported(body.rig!);
    const skinned = rig.skin(clip, t, body.positions).positions.slice();
    rig.dispose();
    return skinned;
  };
});

afterAll(async () => {
  await browser?.close();
  rmSync(dir, { recursive: true, force: true });
});

function avatarPositions(p: Page): Promise<number[] | null> {
  return p.evaluate(() => window.__billow!.avatarPositions());
}

function link(p: Page): Promise<string> {
  return p.evaluate(() => window.__billow!.link());
}

describe('an imported avatar’s clips', () => {
  let page: Page;
  pagePerTest(
    () => browser,
    (app) => (page = app.page),
  );

  it('lists the avatar’s clips, plays Walk on its mesh, links it, and plays it again after a reload', async () => {
    await page.setInputFiles('#import-input', file);
    await page.waitForSelector('.import-panel[data-state="picking"]', { timeout: 60_000 });
    await page.locator('.mesh-picker li[data-mesh="Body"] button', { hasText: 'as avatar' }).click();
    await expect.poll(() => page.evaluate(() => window.__billow!.imports().avatar)).toBe('Body');
    await page.locator('.mesh-picker-close').click();

    const select = page.locator('.panel-clip-select');
    await expect
      .poll(() => select.locator('option').allTextContents())
      .toEqual(['Standing', 'Walk (1.00 s, loops)', 'Idle (2.00 s, loops)']);
    await pause(page);
    await goTo(page, 5);
    const rest = (await avatarPositions(page))!;
    expect(rest.length).toBeGreaterThan(0);

    await select.selectOption('Walk');
    await expect.poll(() => link(page)).toContain('&clip=Walk');
    await idle(page);
    const at5 = (await avatarPositions(page))!;
    await goTo(page, 20);
    const at20 = (await avatarPositions(page))!;
    const moved = { fromRest: largestChange(at5, rest), between: largestChange(at20, at5) };
    console.log(
      `avatar mesh: ${rest.length / 3} vertices, frame 5 off rest by ${moved.fromRest.toFixed(3)} m, frame 20 off frame 5 by ${moved.between.toFixed(3)} m`,
    );
    expect(moved.fromRest).toBeGreaterThan(0.02);
    expect(moved.between).toBeGreaterThan(0.02);
    // What the page draws is the core's skin of the avatar at the frame's clip time (30 fps).
    const offCore = largestChange(at20, Array.from(skinnedByCore(0, 20 / 30)));
    console.log(`avatar mesh at frame 20 off the core's skin by ${offCore.toExponential(1)} m`);
    expect(offCore).toBeLessThan(1e-5);

    // The link names the avatar by hash once it is stored, and the clip.
    await expect.poll(() => link(page)).toMatch(/avatar=[0-9a-f]{64}/);
    const shared = await link(page);
    expect(shared).toContain('clip=Walk');
    await page.reload();
    await page.waitForSelector('body[data-state="ready"]', { timeout: 60_000 });
    await expect.poll(() => page.evaluate(() => window.__billow!.imports().avatar), { timeout: 60_000 }).toBe('Body');
    await expect.poll(() => select.inputValue()).toBe('Walk');
    await expect.poll(() => link(page)).toBe(shared);
    await pause(page);
    await goTo(page, 20);
    // The same pose at the same frame as before the reload.
    expect(largestChange((await avatarPositions(page))!, at20)).toBeLessThan(1e-6);
    await goTo(page, 5);
    expect(largestChange((await avatarPositions(page))!, at5)).toBeLessThan(1e-6);
    // No notice said the link's clip was refused.
    expect(await page.locator('.notices').textContent()).not.toContain('is not one of');

    // Idle, which the mannequin lacks: the link's clip is kept aside for the avatar's rig across a reload.
    await select.selectOption('Idle');
    await expect.poll(() => link(page)).toContain('&clip=Idle');
    const idling = await link(page);
    await page.reload();
    await page.waitForSelector('body[data-state="ready"]', { timeout: 60_000 });
    await expect.poll(() => page.evaluate(() => window.__billow!.imports().avatar), { timeout: 60_000 }).toBe('Body');
    await expect.poll(() => select.inputValue()).toBe('Idle');
    await expect.poll(() => link(page)).toBe(idling);
    await pause(page);
    await goTo(page, 15);
    expect(largestChange((await avatarPositions(page))!, Array.from(skinnedByCore(1, 15 / 30)))).toBeLessThan(1e-5);
    expect(await page.locator('.notices').textContent()).not.toMatch(/is not one of|could not be used/);
  });
});
