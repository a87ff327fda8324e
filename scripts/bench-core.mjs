#!/usr/bin/env node
// Runs the core's criterion benchmark (one frame at 10k and 100k vertices with about 16, 64 and 256
// peaks, at 16 and 256 without smoothing in time, and at 64 with ridged crests and with fill 1, beside a per-vertex sine displacement of the
// same vertices) and prints it as a table with the ratios the targets are stated in; then the
// paired measurement of 16 -> 256 peaks (benches/peak_ratio.rs), which keeps the machine's drift
// between criterion's separate runs out of that ratio; then a walking frame beside a standing one,
// paired the same way (benches/walk.rs). `npm run bench`.
import { spawnSync } from 'node:child_process';
import os from 'node:os';

/** Runs one of the core's benches and returns what it printed; exits if it failed. */
function cargoBench(bench, ...args) {
  const run = spawnSync('cargo', ['bench', '-p', 'billow-core', '--bench', bench, ...args], {
    encoding: 'utf8',
    stdio: ['ignore', 'pipe', 'inherit'],
  });
  if (run.status !== 0) {
    process.stderr.write(run.stdout ?? '');
    console.error(`bench: cargo bench --bench ${bench} failed with status ${run.status}`);
    process.exit(1);
  }
  return run.stdout;
}

const frameOutput = cargoBench('frame', '--', '--noplot');

const unit = { ps: 1e-6, ns: 1e-3, µs: 1, us: 1, ms: 1e3, s: 1e6 };
const rows = new Map();
let name = null;
for (const line of frameOutput.split('\n')) {
  const head = line.match(/^frame\/(\S+)/);
  if (head) name = head[1];
  const time = line.match(/time:\s+\[\S+ \S+ (\S+) (\S+) \S+ \S+\]/);
  if (time && name) {
    rows.set(name, Number(time[1]) * unit[time[2]]);
    name = null;
  }
}

const table = [];
for (const [key, micros] of rows) {
  const [kind, vertices, peaks] = key.split('/');
  if (!['billow', 'paper', 'unsmoothed', 'ridged', 'filled'].includes(kind)) continue;
  const floor = rows.get(`sine-floor/${vertices}/`);
  const floorNormals = rows.get(`sine-floor+normals/${vertices}/`);
  const base = [...rows.entries()].find(([k]) => k.startsWith(`${kind}/${vertices}/16p`))?.[1];
  table.push({
    profile: {
      billow: 'smooth',
      unsmoothed: 'smooth, no smoothing in time',
      paper: 'paper',
      ridged: 'smooth, crests ridged ×4',
      filled: 'smooth, fill 1',
    }[kind],
    vertices,
    peaks,
    'frame ms': (micros / 1000).toFixed(3),
    'sine ms': floor ? (floor / 1000).toFixed(3) : '?',
    '× sine': floor ? (micros / floor).toFixed(2) : '?',
    '× sine+normals': floorNormals ? (micros / floorNormals).toFixed(2) : '?',
    '× 16 peaks': base && kind !== 'paper' && kind !== 'ridged' && kind !== 'filled' ? (micros / base).toFixed(2) : '',
  });
}
console.log(`\n${os.cpus()[0]?.model ?? 'cpu'} × ${os.cpus().length}, ${new Date().toISOString().slice(0, 10)}`);
console.table(table);

console.log(`\n${cargoBench('peak_ratio').trim()}`);
console.log(`\n${cargoBench('walk', '--', '--paired-only').trim()}`);
