#!/usr/bin/env node
// The core's fuzz targets (core-rs/fuzz) at a short fixed budget, as `npm test` runs them: always
// the stable runner (each target over a fixed set of seeded inputs, `cargo test` on stable), and
// libFuzzer too when this machine has a nightly toolchain and cargo-fuzz. The long runs are
// `cargo +nightly fuzz run TARGET -- -runs=1000000` (RELIABILITY.md, "Fuzzing").
import { spawnSync } from 'node:child_process';
import { dirname, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { capture } from './toolchain.mjs';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '..');
const core = resolve(root, 'core-rs');
const manifest = resolve(core, 'fuzz/Cargo.toml');
const TARGETS = ['params_json', 'template_mesh', 'cape_import', 'animation_ops'];
// Inputs per target for libFuzzer's short run: seconds each, on top of the stable runner's.
const LIBFUZZER_RUNS = 20000;

function run(cmd, args, cwd) {
  console.log(`> ${cmd} ${args.join(' ')}`);
  const result = spawnSync(cmd, args, { cwd, stdio: 'inherit' });
  if (result.error || result.status !== 0) {
    console.error(`fuzz: \`${cmd} ${args.join(' ')}\` failed${result.error ? `: ${result.error.message}` : ''}`);
    process.exit(result.status || 1);
  }
}

run('cargo', ['fmt', '--check', '--manifest-path', manifest], root);
run('cargo', ['clippy', '--manifest-path', manifest, '--no-default-features', '--all-targets', '--', '-D', 'warnings'], root);
run('cargo', ['test', '--manifest-path', manifest, '--no-default-features'], root);

const nightly = capture('cargo', ['+nightly', '--version']) !== undefined;
const cargoFuzz = capture('cargo', ['fuzz', '--version']) !== undefined;
if (!nightly || !cargoFuzz) {
  const missing = [!nightly && 'a nightly toolchain', !cargoFuzz && 'cargo-fuzz'].filter(Boolean).join(' and ');
  console.log(`fuzz: no ${missing}, so the stable runner's budget above is what ran (libFuzzer skipped)`);
  process.exit(0);
}
for (const target of TARGETS) {
  run('cargo', ['+nightly', 'fuzz', 'run', '-s', 'none', target, '--', `-runs=${LIBFUZZER_RUNS}`], core);
}
console.log(`fuzz: libFuzzer ran ${LIBFUZZER_RUNS} inputs on each of ${TARGETS.length} targets`);
