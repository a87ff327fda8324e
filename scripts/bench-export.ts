// `npm run bench:export`: export time and file size of 240 frames of the default cape in each
// format, through the same library call the app's worker and the bake CLI use. A benchmark, not a
// test: it prints a table (Markdown) for BENCHMARKS.md and asserts nothing.
import { cpus, totalmem } from 'node:os';
import { Billow, defaultParams, loadCore } from '../web/src/core/billow.js';
import { exportAnimation } from '../web/src/export/export-animation.js';
import type { ExportFormat, ExportProgress } from '../web/src/export/types.js';

const FRAMES = Number(process.env.BENCH_FRAMES ?? 240);
const ROWS: { label: string; format: ExportFormat; quantize: boolean }[] = [
  { label: 'glb (exact, 16/8-bit)', format: 'glb', quantize: true },
  { label: 'glb (exact, float)', format: 'glb', quantize: false },
  { label: 'compact (SVD, 16/8-bit)', format: 'compact', quantize: true },
  { label: 'pc2 + obj', format: 'pc2', quantize: true },
  { label: 'usd (.usda)', format: 'usd', quantize: true },
  { label: 'vat (glb + 16-bit PNGs + float32 EXRs; error of the PNG)', format: 'vat', quantize: true },
];
// BENCH_ROWS=usd,pc2 measures only the rows of those formats.
const only = process.env.BENCH_ROWS?.split(',');
await loadCore();
const params = defaultParams();
const mm = (m: number) => (m * 1000).toFixed(3);
const mb = (b: number) => (b / 1024 / 1024).toFixed(2);

console.log(`Billow export benchmark: default scene (profile ${params.profile}, resolution ${params.resolution}), ${FRAMES} frames`);
console.log(
  `Machine: ${cpus()[0]?.model ?? 'unknown CPU'} × ${cpus().length}, ${(totalmem() / 2 ** 30).toFixed(1)} GB, Node ${process.version}, ${process.platform}/${process.arch}\n`,
);
console.log('| format | vertices | morph targets | size (MB) | bake (s) | encode (s) | total (s) | RMS error (mm) | max error (mm) |');
console.log('|---|---|---|---|---|---|---|---|---|');
for (const row of ROWS.filter((r) => !only || only.includes(r.format))) {
  const billow = new Billow(params);
  const start = performance.now();
  let bakeEnd = start;
  const onProgress = (p: ExportProgress) => {
    if (p.phase === 'bake') bakeEnd = performance.now();
  };
  const result = await exportAnimation(billow, { format: row.format, frameCount: FRAMES, quantize: row.quantize, params, onProgress });
  const end = performance.now();
  billow.dispose();
  console.log(
    `| ${row.label} | ${result.vertexCount} | ${result.morphTargets ?? '–'} | ${mb(result.byteLength)} | ${((bakeEnd - start) / 1000).toFixed(2)} | ` +
      `${((end - bakeEnd) / 1000).toFixed(2)} | ${((end - start) / 1000).toFixed(2)} | ${mm(result.error.rms)} | ${mm(result.error.max)} |`,
  );
}
