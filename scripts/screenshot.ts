// `npm run screenshot`: rewrites docs/screenshot.png, README's picture of the app,
// docs/fill.png, its picture of ridged crests and the fill, and docs/keyed-*.png, the keyed shot
// docs/keyframes.md walks through. It builds and serves the app as it ships, opens it in Debian's
// chromium like the browser tests do, lets the default cape play past its first crossing, pauses
// and hovers a peak so the picture shows its readout too; then opens the Rolling folds preset with
// the fill at 0.8 the same way; then the keyed shot (KEYED_SHOT) at three frames. The app must
// already have its wasm build (`npm run screenshot` makes it first).
import { statSync, writeFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import type { Page } from 'playwright-core';
import { frame, hoverAPeak, idle, launchChromium, openApp, pause, shot, waitFrames } from '../web/browser-test/app-driver';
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
/** Frames played before the picture: past the first crests' crossing, so the cape has waves. */
const WARM_UP_FRAMES = 40;

async function main(): Promise<void> {
  await loadCore();
  const app = await serveBuiltApp();
  const browser = await launchChromium();
  try {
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
