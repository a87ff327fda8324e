#!/usr/bin/env node
// Times the WebAssembly core the app runs (web/pkg) in Node: one `step()` of the default scene at
// the default resolution and at 100k vertices, through BillowHandle, and the wasm memory it holds.
// Prints a table. `npm run bench:wasm` (it builds web/pkg first if needed).
import { readFileSync } from 'node:fs';
import os from 'node:os';
import { fileURLToPath } from 'node:url';
import { BillowHandle, defaultParamsJson, initSync } from '../web/pkg/billow_wasm.js';

const wasmPath = fileURLToPath(new URL('../web/pkg/billow_wasm_bg.wasm', import.meta.url));
const exports = initSync({ module: readFileSync(wasmPath) });

const WARM_UP = 60;
const BATCHES = 5;
const STEPS = 40;

function measure(resolution) {
  const params = { ...JSON.parse(defaultParamsJson()), resolution };
  const handle = new BillowHandle(JSON.stringify(params));
  const vertices = handle.vertexCount();
  for (let i = 0; i < WARM_UP; i++) handle.step();
  const perStep = [];
  for (let b = 0; b < BATCHES; b++) {
    const start = performance.now();
    for (let i = 0; i < STEPS; i++) handle.step();
    perStep.push((performance.now() - start) / STEPS);
  }
  handle.free();
  perStep.sort((a, b) => a - b);
  return { resolution, vertices, best: perStep[0], median: perStep[BATCHES >> 1] };
}

const rows = [6000, 100000].map(measure);
const memory = exports.memory.buffer.byteLength / 2 ** 20;

console.log(`wasm core (web/pkg) in Node ${process.version}, ${os.cpus()[0]?.model ?? 'cpu'} × ${os.cpus().length}`);
console.log(`default scene; ${BATCHES} batches of ${STEPS} steps after ${WARM_UP} warm-up steps\n`);
console.log('| resolution | vertices | step (best) | step (median) |');
console.log('|---|---|---|---|');
for (const r of rows) {
  console.log(
    `| ${r.resolution.toLocaleString('en')} | ${r.vertices.toLocaleString('en')} | ${r.best.toFixed(2)} ms | ${r.median.toFixed(2)} ms |`,
  );
}
console.log(`\nwasm memory after both: ${memory.toFixed(1)} MiB (the high-water mark: memory never shrinks)`);
