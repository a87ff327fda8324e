// `npm run bench:long-run [-- --frames N --every M --viewport WxH --no-shadows]`: plays the default
// scene in the built app (headless chromium, as the browser tests drive it) for N frames (100,000
// unless told) at the timeline's fastest speed, in a page of W × H CSS pixels (the browser tests'
// 1440 × 860 unless told), with the 3D view's shadows on unless told (software WebGL draws a
// small page's display frame about twice as fast without them), and prints, every M frames, what
// would show a leak or a slowdown: the core's WebAssembly memory, the page's JavaScript heap after
// a forced collection, the browser's resident memory, and the frame time (the display frame's interval, and the app's own readout of
// the core's, the upload's and the render's time). Playback wraps at the scene's end, so a long run
// also seeks back to frame 0 hundreds of times. RELIABILITY.md ("Long runs") records its figures.
import { execFileSync } from 'node:child_process';
import { launchChromium, openApp, pause, shadowsOff } from '../web/browser-test/app-driver';
import { serveBuiltApp } from '../web/browser-test/serve-app';

const MIB = 1024 * 1024;

interface Options {
  frames: number;
  every: number;
  viewport?: { width: number; height: number };
  /** The 3D view's shadows (the View panel's): software WebGL spends close to half of a display frame on them. */
  shadows: boolean;
}

function readOptions(argv: string[]): Options {
  const options: Options = { frames: 100_000, every: 10_000, shadows: true };
  for (let i = 0; i < argv.length; i++) {
    const flag = argv[i];
    if (flag === '--no-shadows') {
      options.shadows = false;
      continue;
    }
    const text = argv[++i] ?? '';
    if (flag === '--viewport') {
      const size = /^(\d{3,4})x(\d{3,4})$/.exec(text);
      if (!size) throw new Error(`--viewport needs a size in CSS pixels such as 480x320, not “${text}”`);
      options.viewport = { width: Number(size[1]), height: Number(size[2]) };
      continue;
    }
    const value = Number(text);
    if (flag !== '--frames' && flag !== '--every') {
      throw new Error(`unknown option ${flag} (use --frames N, --every M, --viewport WxH, --no-shadows)`);
    }
    if (!Number.isInteger(value) || value < 1) throw new Error(`${flag} needs a whole number of frames, not “${text}”`);
    if (flag === '--frames') options.frames = value;
    else options.every = value;
  }
  return options;
}

/** What the page keeps while it plays: frames played (forward steps, wraps included) and display-frame intervals. */
interface PageCounters {
  played: number;
  intervals: number[];
}

declare global {
  interface Window {
    __longRun?: PageCounters;
  }
}

/** The resident memory of every chromium process (the browser, its renderer, GPU and utility processes), in bytes. */
function chromiumResidentBytes(): number {
  const out = execFileSync('ps', ['-C', 'chromium', '-o', 'rss='], { encoding: 'utf8' });
  return out
    .split('\n')
    .map((line) => Number(line.trim()))
    .filter((kib) => Number.isFinite(kib) && kib > 0)
    .reduce((sum, kib) => sum + kib * 1024, 0);
}

/** Counts every frame the timeline shows (a forward move of d frames is d played; a wrap to frame f,
 * the scene's end seeking back to 0 and then stepping, is f + 1) and records display-frame intervals. */
const COUNTERS = `(() => {
  const timeline = document.getElementById('timeline');
  const counters = { played: 0, intervals: [] };
  window.__longRun = counters;
  let last = Number(timeline.dataset.frame);
  new MutationObserver(() => {
    const now = Number(timeline.dataset.frame);
    counters.played += now > last ? now - last : now < last ? now + 1 : 0;
    last = now;
  }).observe(timeline, { attributes: true, attributeFilter: ['data-frame'] });
  let previous = 0;
  const tick = (t) => {
    if (previous > 0) counters.intervals.push(t - previous);
    previous = t;
    requestAnimationFrame(tick);
  };
  requestAnimationFrame(tick);
})()`;

function quantile(sorted: number[], q: number): number {
  if (sorted.length === 0) return NaN;
  return sorted[Math.min(sorted.length - 1, Math.floor(q * sorted.length))];
}

async function main(): Promise<void> {
  const options = readOptions(process.argv.slice(2));
  const app = await serveBuiltApp();
  const browser = await launchChromium();
  try {
    const { page, problems } = await openApp(browser, app.url, options.viewport);
    const cdp = await page.context().newCDPSession(page);
    // A string, not a function: tsx names the functions it compiles with a helper the page lacks.
    await page.evaluate(COUNTERS);
    await pause(page);
    if (!options.shadows) await shadowsOff(page);
    await page.selectOption('.timeline-speed', '4');
    await page.locator('.topbar').click();
    await page.keyboard.press('Space');

    const started = Date.now();
    console.log(
      `long run: ${options.frames.toLocaleString('en')} frames of the default scene at 4×, a row every ${options.every.toLocaleString('en')}, ` +
        `page ${page.viewportSize()?.width ?? '?'} × ${page.viewportSize()?.height ?? '?'} CSS px, shadows ${options.shadows ? 'on' : 'off'}`,
    );
    console.log(
      '| frames played | wall s | wasm MiB | page heap MiB (after GC) | chromium RSS MiB | display frame ms, median (p99) | app readout |',
    );
    console.log('|---|---|---|---|---|---|---|');
    for (let next = options.every; next <= options.frames; next += options.every) {
      await page.waitForFunction((n) => (window.__longRun?.played ?? 0) >= n, next, { timeout: 0, polling: 500 });
      const intervals = await page.evaluate(() => window.__longRun!.intervals.splice(0));
      const played = await page.evaluate(() => window.__longRun!.played);
      const wasmBytes = await page.evaluate(async () => (await window.__billow!.memory()).wasmBytes);
      await cdp.send('HeapProfiler.collectGarbage');
      const heap = await cdp.send('Runtime.getHeapUsage');
      const readout = ((await page.textContent('#stats')) ?? '').split(' · ').slice(0, 3).join(' · ');
      const sorted = intervals.sort((a, b) => a - b);
      console.log(
        `| ${played.toLocaleString('en')} | ${((Date.now() - started) / 1000).toFixed(0)} | ${(wasmBytes / MIB).toFixed(1)} | ` +
          `${(heap.usedSize / MIB).toFixed(1)} | ${(chromiumResidentBytes() / MIB).toFixed(0)} | ` +
          `${quantile(sorted, 0.5).toFixed(1)} (${quantile(sorted, 0.99).toFixed(1)}) | ${readout} |`,
      );
    }
    if (problems.length > 0) throw new Error(`the app reported problems:\n${problems.join('\n')}`);
  } finally {
    await browser.close();
    await app.close();
  }
}

main().catch((error: unknown) => {
  console.error(`long run: ${error instanceof Error ? error.message : String(error)}`);
  process.exitCode = 1;
});
