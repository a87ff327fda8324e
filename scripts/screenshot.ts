// `npm run screenshot`: rewrites docs/screenshot.png, README's picture of the app,
// docs/fill.png, its picture of ridged crests and the fill, docs/keyed-*.png, the keyed shot
// docs/keyframes.md walks through, and docs/crest-*.png, the crest edit docs/crest-edits.md
// walks through. It builds and serves the app as it ships, opens it in Debian's
// chromium like the browser tests do, lets the default cape play past its first crossing, pauses
// and hovers a peak so the picture shows its readout too; then opens the Rolling folds preset with
// the fill at 0.8 the same way; then the keyed shot (KEYED_SHOT) at three frames; then a crest
// edited by hand with the mouse, as docs/crest-edits.md tells (crestEdit); then docs/walk.gif,
// README's loop of the mannequin walking: one cycle of the built-in walk in the 3D view
// (walkLoop). The app must already have its wasm build (`npm run screenshot` makes it first).
import { statSync, writeFileSync } from 'node:fs';
import gifenc from 'gifenc';
import { fileURLToPath } from 'node:url';
import type { Browser, Page } from 'playwright-core';
import { boxOf, frame, hoverAPeak, idle, launchChromium, openApp, pause, shot, waitFrames } from '../web/browser-test/app-driver';
import type { Image } from '../web/browser-test/png';
import { serveBuiltApp } from '../web/browser-test/serve-app';
import { defaultParams, loadCore, presets } from '../web/src/core/billow.js';
import type { Params, Track } from '../web/src/core/billow.js';
import { linkTo } from '../web/src/links/link-v1.js';

const DOCS_SCREENSHOT = fileURLToPath(new URL('../docs/screenshot.png', import.meta.url));
const DOCS_FILL = fileURLToPath(new URL('../docs/fill.png', import.meta.url));
/** README's picture must stay small enough to load quickly in a repository page. */
const MAX_BYTES = 500 * 1024;
/** The keyed shot's pictures: the frame each shows, and where it goes. */
const KEYED_FRAMES: [number, string][] = [
  [60, '../docs/keyed-1-calm.png'],
  [130, '../docs/keyed-2-gust.png'],
  [280, '../docs/keyed-3-turned.png'],
];
/** The frame the crest is edited at, and how far either side its edit blends. */
const CREST_FRAME = 120;
const CREST_BLEND = 24;
/** Frames played before the picture: past the first crests' crossing, so the cape has waves. */
const WARM_UP_FRAMES = 40;

async function main(): Promise<void> {
  await loadCore();
  const app = await serveBuiltApp();
  const browser = await launchChromium();
  try {
    // `npm run screenshot -- walk` rewrites docs/walk.gif alone.
    if (process.argv.includes('walk')) return await walkLoop(browser, app.url);
    const { page, problems } = await openApp(browser, app.url);
    await waitFrames(page, WARM_UP_FRAMES);
    await pause(page);
    if (!(await hoverAPeak(page, await shot(page, '#pattern-pane')))) throw new Error('no drawn peak shows its readout on hover');
    write(DOCS_SCREENSHOT, await page.screenshot(), problems);

    const folds = presets().find((p) => p.name === 'Rolling folds');
    if (!folds) throw new Error('the core has no Rolling folds preset');
    const filled = await openApp(browser, linkTo(app.url, { ...folds.params, fill: 0.8 }));
    await waitFrames(filled.page, WARM_UP_FRAMES);
    await pause(filled.page);
    write(DOCS_FILL, await filled.page.screenshot(), filled.problems);

    const keyed = await openApp(browser, linkTo(app.url, keyedShot()));
    await pause(keyed.page);
    for (const [at, path] of KEYED_FRAMES) {
      await seek(keyed.page, at);
      write(fileURLToPath(new URL(path, import.meta.url)), await keyed.page.screenshot(), keyed.problems);
    }

    await crestEdit(browser, app.url);
    await walkLoop(browser, app.url);
  } finally {
    await browser.close();
    await app.close();
  }
}

/**
 * A shot an animator might key: a calm start, a gust that speeds both streams up and fills the cape
 * from frame 90 to 130, and the first stream turning towards the pattern's right edge from frame 200 to 260.
 */
function keyedShot(): Params {
  const key = (frame: number, value: number[], ease: 'constant' | 'linear' | 'smooth' = 'smooth') => ({ frame, value, ease });
  const tracks: Track[] = [
    { field: 'emitters[0].speed', keys: [key(90, [0.005]), key(130, [0.012]), key(220, [0.007])] },
    { field: 'emitters[1].speed', keys: [key(90, [0.005]), key(130, [0.012]), key(220, [0.007])] },
    { field: 'fill', keys: [key(90, [0]), key(130, [0.7]), key(240, [0.3])] },
    { field: 'emitters[0].direction', keys: [key(200, [0, -1]), key(260, [0.6, -1])] },
  ];
  return { ...defaultParams(), tracks };
}

/**
 * The default scene at CREST_FRAME: the grown peak nearest the middle of the pattern clicked
 * (selected, its handle showing) and its blend set; then the peak dragged, Shift-dragged up and its
 * handle dragged out; then a frame inside the blend, where the edit holds in part.
 */
async function crestEdit(browser: Browser, url: string): Promise<void> {
  const { page, problems } = await openApp(browser, url);
  await pause(page);
  await seek(page, CREST_FRAME);
  const canvas = await boxOf(page, '#pattern-canvas');
  const shown = await page.evaluate(() => window.__billow!.peaks());
  const grown = shown.filter((q) => q.life > 0.99);
  if (grown.length === 0) throw new Error(`no grown peak at frame ${CREST_FRAME}`);
  const middle = { x: canvas.width / 2, y: canvas.height / 2 };
  const peak = grown.reduce((a, b) => (Math.hypot(b.x - middle.x, b.y - middle.y) < Math.hypot(a.x - middle.x, a.y - middle.y) ? b : a));
  const at = { x: canvas.x + peak.x, y: canvas.y + peak.y };
  const blend = page.locator('[data-field="crest.blend"] input');
  await page.mouse.click(at.x, at.y);
  await idle(page);
  await blend.fill(String(CREST_BLEND));
  await blend.press('Enter');
  await idle(page);
  write(fileURLToPath(new URL('../docs/crest-1-selected.png', import.meta.url)), await page.screenshot(), problems);

  // Towards the middle of the pattern, 6 cm higher, and 40 px wider.
  const to = { x: at.x + (middle.x - peak.x) * 0.5 - 30, y: at.y + 40 };
  await dragBy(page, at, { x: to.x - at.x, y: to.y - at.y });
  await page.keyboard.down('Shift');
  await dragBy(page, to, { x: 0, y: -120 });
  await page.keyboard.up('Shift');
  const edited = (await page.evaluate(() => window.__billow!.peaks())).find(
    (q) => q.ref.emitter === peak.ref.emitter && q.ref.peak === peak.ref.peak,
  );
  if (!edited) throw new Error('the edited peak is gone');
  const out = { x: edited.handle.x - edited.x, y: edited.handle.y - edited.y };
  const len = Math.hypot(out.x, out.y) || 1;
  await dragBy(page, { x: canvas.x + edited.handle.x, y: canvas.y + edited.handle.y }, { x: (out.x / len) * 40, y: (out.y / len) * 40 });
  await page.mouse.move(canvas.x + 20, canvas.y + canvas.height - 20);
  await idle(page);
  write(fileURLToPath(new URL('../docs/crest-2-edited.png', import.meta.url)), await page.screenshot(), problems);

  await seek(page, CREST_FRAME + CREST_BLEND / 2);
  write(fileURLToPath(new URL('../docs/crest-3-blending.png', import.meta.url)), await page.screenshot(), problems);
}

/** Presses at `from` (page pixels), moves by `by` in steps, releases, and waits for the core. */
async function dragBy(p: Page, from: { x: number; y: number }, by: { x: number; y: number }): Promise<void> {
  await p.mouse.move(from.x, from.y);
  await p.mouse.down();
  for (let i = 1; i <= 10; i++) await p.mouse.move(from.x + (by.x * i) / 10, from.y + (by.y * i) / 10);
  await p.mouse.up();
  await idle(p);
}

/** Frames of the walk's loop (one 1 s cycle at 30 fps), and every how many the GIF shows. */
const WALK_FRAMES = 30;
const WALK_STEP = 2;
/** The GIF's size bound: it loads in a repository page. */
const MAX_GIF_BYTES = 3 * 1024 * 1024;

/**
 * docs/walk.gif: the default wind on the mannequin playing its walk, in a loop of one cycle, seen
 * in the 3D view from the side, every WALK_STEP-th frame of the cycle, so the GIF loops as the
 * scene does.
 */
async function walkLoop(browser: Browser, url: string): Promise<void> {
  const viewport = { width: 1100, height: 620 };
  const { page, problems } = await openApp(browser, linkTo(url, { ...defaultParams(), clip: 'Walk', loopFrames: WALK_FRAMES }), viewport);
  await pause(page);
  const frames: Image[] = [];
  for (let f = 0; f < WALK_FRAMES; f += WALK_STEP) {
    await seek(page, f);
    frames.push(await shot(page, '#cape-pane'));
  }
  if (problems.length > 0) throw new Error(`the app reported problems:\n${problems.join('\n')}`);
  const { width, height } = frames[0];
  // One palette for every frame (quantised from all of them), so colours do not flicker.
  const all = new Uint8Array(frames.length * width * height * 4);
  frames.forEach((image, i) => all.set(image.data, i * width * height * 4));
  const { GIFEncoder, applyPalette, quantize } = gifenc;
  const palette = quantize(all, 256);
  const gif = GIFEncoder();
  for (const image of frames) {
    gif.writeFrame(applyPalette(image.data, palette), width, height, { palette, delay: Math.round((1000 * WALK_STEP) / 30) });
  }
  gif.finish();
  const bytes = gif.bytes();
  if (bytes.length >= MAX_GIF_BYTES) throw new Error(`the walk's GIF is ${bytes.length} bytes, above ${MAX_GIF_BYTES}`);
  const path = fileURLToPath(new URL('../docs/walk.gif', import.meta.url));
  writeFileSync(path, bytes);
  console.log(`wrote ${path} (${statSync(path).size} bytes)`);
}

/** Moves the playhead to frame `f` with the scrub bar, and waits until the page shows it. */
async function seek(p: Page, f: number): Promise<void> {
  await p.locator('.timeline-scrub').fill(String(f));
  for (let tries = 0; (await frame(p)) !== f; tries++) {
    if (tries > 200) throw new Error(`the app did not go to frame ${f}`);
    await p.waitForTimeout(50);
  }
  await idle(p);
}

function write(path: string, png: Buffer, problems: string[]): void {
  if (problems.length > 0) throw new Error(`the app reported problems:\n${problems.join('\n')}`);
  if (png.length >= MAX_BYTES) throw new Error(`the screenshot is ${png.length} bytes, above ${MAX_BYTES}`);
  writeFileSync(path, png);
  console.log(`wrote ${path} (${statSync(path).size} bytes)`);
}

main().catch((error: unknown) => {
  console.error(`screenshot: ${error instanceof Error ? error.message : String(error)}`);
  process.exitCode = 1;
});
