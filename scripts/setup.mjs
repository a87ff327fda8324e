#!/usr/bin/env node
// Prepares a fresh machine for `npm start` / `npm test`: installs what the wasm build needs when it is
// missing (the wasm32 Rust target, rustfmt/clippy, the wasm-bindgen CLI at the pinned version), then
// builds the core to WebAssembly. Idempotent: on a prepared machine it only rebuilds (cargo is
// incremental, so that takes seconds).
import { spawnSync } from 'node:child_process';
import { dirname, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { capture, installedWasmBindgenVersion, pinnedWasmBindgenVersion } from './toolchain.mjs';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '..');

function run(cmd, args) {
  console.log(`> ${cmd} ${args.join(' ')}`);
  const result = spawnSync(cmd, args, { cwd: root, stdio: 'inherit' });
  if (result.error || result.status !== 0) {
    console.error(`setup: \`${cmd} ${args.join(' ')}\` failed${result.error ? `: ${result.error.message}` : ''}`);
    process.exit(result.status || 1);
  }
}

if (!capture('cargo', ['--version'])) {
  console.error('setup: cargo is not installed. Install Rust with rustup (https://rustup.rs), then rerun.');
  process.exit(1);
}

const targets = capture('rustup', ['target', 'list', '--installed']);
if (targets === undefined) {
  console.warn('setup: rustup not found; assuming this Rust already has the wasm32-unknown-unknown target.');
} else if (!targets.split('\n').includes('wasm32-unknown-unknown')) {
  run('rustup', ['target', 'add', 'wasm32-unknown-unknown']);
}

// `npm test` runs `cargo fmt --check` and `cargo clippy`; minimal rustup profiles lack them.
const components = [];
if (!capture('cargo', ['fmt', '--version'])) components.push('rustfmt');
if (!capture('cargo', ['clippy', '--version'])) components.push('clippy');
if (components.length > 0 && targets !== undefined) run('rustup', ['component', 'add', ...components]);

const pinned = pinnedWasmBindgenVersion(root);
const installed = installedWasmBindgenVersion();
if (installed !== pinned) {
  console.log(`setup: wasm-bindgen CLI ${installed ?? 'missing'}, need ${pinned} (takes a few minutes once)`);
  // Not --locked: the CLI's lock file pins versions the registry no longer serves.
  run('cargo', ['install', 'wasm-bindgen-cli', '--version', pinned, '--force']);
}

run(process.execPath, [resolve(root, 'scripts', 'build-wasm.mjs')]);
