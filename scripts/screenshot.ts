// `npm run screenshot`: rewrites docs/screenshot.png, README's picture of the app. It builds and
// serves the app as it ships, opens it in Debian's chromium like the browser tests do, lets the
// default cape play past its first crossing, pauses and hovers a peak so the picture shows its
// readout too. The app must already have its wasm build (`npm run screenshot` makes it first).
import { statSync, writeFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { hoverAPeak, launchChromium, openApp, pause, shot, waitFrames } from '../web/browser-test/app-driver';
import { serveBuiltApp } from '../web/browser-test/serve-app';

const DOCS_SCREENSHOT = fileURLToPath(new URL('../docs/screenshot.png', import.meta.url));
/** README's picture must stay small enough to load quickly in a repository page. */
const MAX_BYTES = 500 * 1024;
/** Frames played before the picture: past the first crests' crossing, so the cape has waves. */
const WARM_UP_FRAMES = 40;

async function main(): Promise<void> {
  const app = await serveBuiltApp();
  const browser = await launchChromium();
  try {
    const { page, problems } = await openApp(browser, app.url);
    await waitFrames(page, WARM_UP_FRAMES);
    await pause(page);
    if (!(await hoverAPeak(page, await shot(page, '#pattern-pane')))) throw new Error('no drawn peak shows its readout on hover');
    const png = await page.screenshot();
    if (problems.length > 0) throw new Error(`the app reported problems:\n${problems.join('\n')}`);
    if (png.length >= MAX_BYTES) throw new Error(`the screenshot is ${png.length} bytes, above ${MAX_BYTES}`);
    writeFileSync(DOCS_SCREENSHOT, png);
    console.log(`wrote ${DOCS_SCREENSHOT} (${statSync(DOCS_SCREENSHOT).size} bytes)`);
  } finally {
    await browser.close();
    await app.close();
  }
}

main().catch((error: unknown) => {
  console.error(`screenshot: ${error instanceof Error ? error.message : String(error)}`);
  process.exitCode = 1;
});
