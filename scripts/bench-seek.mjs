#!/usr/bin/env node
// How long a seek takes in WebAssembly (Node) for scenes near the core's cost budget: each scene's
// estimate (operations, the budget's unit) beside its measured seek and step, so the budget's
// seconds can be read off. Run after `node scripts/setup.mjs`: `node scripts/bench-seek.mjs`.
import { readFileSync } from 'node:fs';
import { dirname, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { performance } from 'node:perf_hooks';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '..');
const wasm = await import(resolve(root, 'web/pkg/billow_wasm.js'));
wasm.initSync({ module: readFileSync(resolve(root, 'web/pkg/billow_wasm_bg.wasm')) });

const defaults = JSON.parse(wasm.defaultParamsJson());
const slowEmitters = (count, spacing) =>
  Array.from({ length: count }, (_, i) => ({
    ...defaults.emitters[0],
    origin: [0.1 + 0.15 * i, 1.2],
    speed: 0.0005,
    spacing,
  }));
const SCENES = {
  default: {},
  'paper, 200k vertices, smoothing 0.17': { profile: 'paper', resolution: 200000, timeSmoothing: 0.17 },
  'smooth, 200k, 8 slow emitters (spacing 0.05), smoothing 0.25': {
    resolution: 200000,
    timeSmoothing: 0.25,
    emitters: slowEmitters(8, 0.05),
  },
  'paper, 20k, 8 slow emitters (spacing 0.05), smoothing 0.08': {
    profile: 'paper',
    resolution: 20000,
    timeSmoothing: 0.08,
    emitters: slowEmitters(8, 0.05),
  },
  'paper, 100k, 8 slow emitters (spacing 0.05), no smoothing': {
    profile: 'paper',
    resolution: 100000,
    timeSmoothing: 0,
    emitters: slowEmitters(8, 0.05),
  },
};

for (const [name, change] of Object.entries(SCENES)) {
  const json = JSON.stringify({ ...defaults, ...change });
  const problem = wasm.validateParams(json);
  if (problem !== undefined) {
    console.log(`${name}: refused (${problem.field}): ${problem.message}`);
    continue;
  }
  const handle = new wasm.BillowHandle(json);
  let start = performance.now();
  handle.seek(500);
  const seek = performance.now() - start;
  start = performance.now();
  for (let i = 0; i < 5; i++) handle.step();
  const step = (performance.now() - start) / 5;
  console.log(`${name}: ${handle.vertexCount()} vertices, seek ${seek.toFixed(0)} ms, step ${step.toFixed(1)} ms`);
  handle.free();
}
