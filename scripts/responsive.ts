// `npm run bench:responsive [-- --runs N]`: how the page answers while the core worker computes.
// For each scene (the default one, and a valid costly one whose seek takes seconds), it opens the
// built app in headless chromium (as the browser tests drive it; a small page without shadows, so
// the software WebGL's drawing does not stand for the page's own work), pauses, and enters a new
// seed N times. Each edit makes the worker re-seek the frame shown; meanwhile the page runs a timer
// every 4 ms and records the longest gap between two of its runs: how long any input would have
// waited for the main thread. It prints the edit's round trip (Enter to the new frame shown), the
// longest gap and the longest display-frame interval. RELIABILITY.md ("The page never blocks")
// records the figures.
import { launchChromium, newGuardedPage, pause, shadowsOff } from '../web/browser-test/app-driver';
import { serveBuiltApp } from '../web/browser-test/serve-app';

/** A valid scene whose seek takes seconds: the paper profile at 20k vertices, six emitters of small spacing and slow speed, the widest smoothing in time. */
const COSTLY = `#v=1&res=20000&profile=paper&timeSmooth=0.25&${[0.38, 0.43, 0.48, 0.53, 0.58, 0.63]
  .map((x) => `e=o:${x},1.2;d:0,-1;s:0.003;sp:0.06;h:0.035,0.06;w:0.2,0.3;j:0.04`)
  .join('&')}`;

const SCENES: { name: string; hash: string }[] = [
  { name: 'default scene', hash: '' },
  { name: 'costly: paper profile, 20k vertices, 6 emitters, smoothing 0.25', hash: COSTLY },
];

/** Minutes: a costly scene's first frame waits for a seek in the worker, slow under software WebGL. */
const TIMEOUT_MS = 600_000;

function readRuns(argv: string[]): number {
  if (argv.length === 0) return 3;
  const runs = Number(argv[1]);
  if (argv[0] !== '--runs' || argv.length !== 2 || !Number.isInteger(runs) || runs < 1 || runs > 100) {
    throw new Error('usage: npm run bench:responsive [-- --runs N] (N from 1 to 100)');
  }
  return runs;
}

/** The page's probes, as a string: tsx names the functions it compiles with a helper the page lacks. */
const PROBES = `(() => {
  const probe = { running: false, last: 0, maxGap: 0, lastFrame: 0, maxFrame: 0 };
  window.__probe = probe;
  const beat = () => {
    const now = performance.now();
    if (probe.running) probe.maxGap = Math.max(probe.maxGap, now - probe.last);
    probe.last = now;
    setTimeout(beat, 4);
  };
  setTimeout(beat, 4);
  const frame = (t) => {
    if (probe.running && probe.lastFrame > 0) probe.maxFrame = Math.max(probe.maxFrame, t - probe.lastFrame);
    probe.lastFrame = t;
    requestAnimationFrame(frame);
  };
  requestAnimationFrame(frame);
})()`;

interface Probe {
  running: boolean;
  last: number;
  maxGap: number;
  maxFrame: number;
}

declare global {
  interface Window {
    __probe?: Probe;
  }
}

async function main(): Promise<void> {
  const runs = readRuns(process.argv.slice(2));
  const app = await serveBuiltApp();
  const browser = await launchChromium();
  try {
    console.log(`responsiveness: ${runs} seed edits per scene, page 640 × 400 CSS px, shadows off`);
    console.log('| scene | vertices | edit round trip s, median (max) | longest main-thread gap ms | longest display frame ms |');
    console.log('|---|---|---|---|---|');
    for (const scene of SCENES) {
      const { page, problems } = await newGuardedPage(browser, { width: 640, height: 400 });
      await page.goto(`${app.url}${scene.hash}`);
      await page.waitForSelector('body[data-state="ready"]', { timeout: TIMEOUT_MS });
      await shadowsOff(page);
      await pause(page);
      await page.evaluate(PROBES);
      const seed = page.locator('[data-field="seed"] input');
      const trips: number[] = [];
      let maxGap = 0;
      let maxFrame = 0;
      for (let run = 0; run < runs; run++) {
        await page.evaluate(() => Object.assign(window.__probe!, { running: true, last: performance.now(), maxGap: 0, maxFrame: 0 }));
        const started = Date.now();
        await seed.fill(String(1000 + run));
        await seed.press('Enter');
        await page.waitForFunction((s) => window.__billow!.idle() && window.__billow!.link().includes(`seed=${s}&`), 1000 + run, {
          timeout: TIMEOUT_MS,
          polling: 20,
        });
        trips.push((Date.now() - started) / 1000);
        const probe = await page.evaluate(() => Object.assign(window.__probe!, { running: false }));
        maxGap = Math.max(maxGap, probe.maxGap);
        maxFrame = Math.max(maxFrame, probe.maxFrame);
      }
      const vertices = await page.evaluate(() => window.__billow!.imports().vertexCount);
      const sorted = trips.sort((a, b) => a - b);
      console.log(
        `| ${scene.name} | ${vertices.toLocaleString('en')} | ${sorted[Math.floor(sorted.length / 2)].toFixed(2)} (${sorted[sorted.length - 1].toFixed(2)}) | ` +
          `${maxGap.toFixed(0)} | ${maxFrame.toFixed(0)} |`,
      );
      await page.close();
      if (problems.length > 0) throw new Error(`the app reported problems:\n${problems.join('\n')}`);
    }
  } finally {
    await browser.close();
    await app.close();
  }
}

main().catch((error: unknown) => {
  console.error(`responsiveness: ${error instanceof Error ? error.message : String(error)}`);
  process.exitCode = 1;
});
