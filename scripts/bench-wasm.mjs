#!/usr/bin/env node
// Times the WebAssembly core the app runs (web/pkg) in Node: one `step()` of the default scene at
// the default resolution and at 100k vertices, through BillowHandle; a `seek()` to a frame far
// away (scrubbing the timeline); a `setParams()` that moves an emitter (what a drag sends each
// frame); and the wasm memory it holds. Prints a table. `npm run bench:wasm` (it builds web/pkg
// first if needed).
import { readFileSync } from 'node:fs';
import os from 'node:os';
import { fileURLToPath } from 'node:url';
import { BillowHandle, defaultParamsJson, initSync } from '../web/pkg/billow_wasm.js';

const wasmPath = fileURLToPath(new URL('../web/pkg/billow_wasm_bg.wasm', import.meta.url));
const exports = initSync({ module: readFileSync(wasmPath) });

const WARM_UP = 60;
const BATCHES = 5;
const STEPS = 40;

const EDITS = 10;

/// Best and median of BATCHES batches of `count` calls of `call(i)`, in ms per call.
function time(count, call) {
  const per = [];
  for (let b = 0; b < BATCHES; b++) {
    const start = performance.now();
    for (let i = 0; i < count; i++) call(b * count + i);
    per.push((performance.now() - start) / count);
  }
  per.sort((a, b) => a - b);
  return { best: per[0], median: per[BATCHES >> 1] };
}

function measure(resolution) {
  const params = { ...JSON.parse(defaultParamsJson()), resolution };
  const handle = new BillowHandle(JSON.stringify(params));
  const vertices = handle.vertexCount();
  for (let i = 0; i < WARM_UP; i++) handle.step();
  const step = time(STEPS, () => handle.step());
  const seek = time(EDITS, (i) => handle.seek(i % 2 ? 40 : 200));
  // An emitter's origin moving by a millimetre a call, as under a drag.
  const setParams = time(EDITS, (i) => {
    const origin = params.emitters[0].origin;
    const moved = { ...params.emitters[0], origin: [origin[0] + 0.001 * ((i % 20) - 10), origin[1]] };
    handle.setParams(JSON.stringify({ ...params, emitters: [moved, ...params.emitters.slice(1)] }));
  });
  handle.free();
  return { resolution, vertices, step, seek, setParams };
}

const rows = [6000, 100000].map(measure);
const memory = exports.memory.buffer.byteLength / 2 ** 20;

console.log(`wasm core (web/pkg) in Node ${process.version}, ${os.cpus()[0]?.model ?? 'cpu'} × ${os.cpus().length}`);
console.log(
  `default scene; steps: ${BATCHES} batches of ${STEPS} after ${WARM_UP} warm-up steps; seeks and ` +
    `parameter changes: ${BATCHES} batches of ${EDITS}; best / median ms\n`,
);
console.log('| resolution | vertices | step | seek | setParams (an emitter moved) |');
console.log('|---|---|---|---|---|');
const ms = (t) => `${t.best.toFixed(2)} / ${t.median.toFixed(2)}`;
for (const r of rows) {
  console.log(
    `| ${r.resolution.toLocaleString('en')} | ${r.vertices.toLocaleString('en')} | ${ms(r.step)} | ${ms(r.seek)} | ${ms(r.setParams)} |`,
  );
}
console.log(`\nwasm memory after both: ${memory.toFixed(1)} MiB (the high-water mark: memory never shrinks)`);
