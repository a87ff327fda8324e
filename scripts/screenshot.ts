// `npm run screenshot`: rewrites docs/screenshot.png, README's picture of the app, and
// docs/fill.png, its picture of ridged crests and the fill. It builds and serves the app as it
// ships, opens it in Debian's chromium like the browser tests do, lets the default cape play past
// its first crossing, pauses and hovers a peak so the picture shows its readout too; then opens
// the Rolling folds preset with the fill at 0.8 the same way. The app must already have its wasm
// build (`npm run screenshot` makes it first).
import { statSync, writeFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { hoverAPeak, launchChromium, openApp, pause, shot, waitFrames } from '../web/browser-test/app-driver';
import { serveBuiltApp } from '../web/browser-test/serve-app';
import { loadCore, presets } from '../web/src/core/billow.js';
import { linkTo } from '../web/src/links/link-v1.js';

const DOCS_SCREENSHOT = fileURLToPath(new URL('../docs/screenshot.png', import.meta.url));
const DOCS_FILL = fileURLToPath(new URL('../docs/fill.png', import.meta.url));
/** README's picture must stay small enough to load quickly in a repository page. */
const MAX_BYTES = 500 * 1024;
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
  } finally {
    await browser.close();
    await app.close();
  }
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
