#!/usr/bin/env node
// Builds the Rust core to WebAssembly and generates the JS binding into web/pkg (git-ignored).
//
//   cargo build --release --target wasm32-unknown-unknown -p billow-wasm
//   wasm-bindgen --target web --out-dir web/pkg target/wasm32-unknown-unknown/release/billow_wasm.wasm
//
// The wasm-bindgen CLI must match the version the binding crate pins (`=x.y.z` in
// core-rs/wasm/Cargo.toml): a mismatched CLI produces glue that does not fit the module.
// scripts/setup.mjs installs the target and the CLI when missing, then calls this script.
import { execFileSync, spawnSync } from 'node:child_process';
import { existsSync, mkdirSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { pinnedWasmBindgenVersion, installedWasmBindgenVersion } from './toolchain.mjs';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '..');
const outDir = join(root, 'web', 'pkg');

/** Where cargo puts build output: honours CARGO_TARGET_DIR and .cargo/config, like cargo itself. */
function cargoTargetDir() {
  try {
    const metadata = execFileSync('cargo', ['metadata', '--format-version', '1', '--no-deps'], {
      cwd: root,
      encoding: 'utf8',
      stdio: ['ignore', 'pipe', 'inherit'],
      maxBuffer: 64 * 1024 * 1024,
    });
    return JSON.parse(metadata).target_directory;
  } catch {
    return process.env.CARGO_TARGET_DIR ? resolve(root, process.env.CARGO_TARGET_DIR) : join(root, 'target');
  }
}

function run(cmd, args) {
  console.log(`> ${cmd} ${args.join(' ')}`);
  const result = spawnSync(cmd, args, { cwd: root, stdio: 'inherit' });
  if (result.error) {
    console.error(`build-wasm: could not run ${cmd}: ${result.error.message}`);
    process.exit(1);
  }
  if (result.status !== 0) process.exit(result.status ?? 1);
}

const pinned = pinnedWasmBindgenVersion(root);
const installed = installedWasmBindgenVersion();
if (installed !== pinned) {
  console.error(
    `build-wasm: wasm-bindgen CLI ${installed ?? '(not installed)'} does not match the pinned ` +
      `${pinned} in core-rs/wasm/Cargo.toml. Run \`npm run setup\`.`,
  );
  process.exit(1);
}

run('cargo', ['build', '--release', '--target', 'wasm32-unknown-unknown', '-p', 'billow-wasm']);
const wasmFile = join(cargoTargetDir(), 'wasm32-unknown-unknown', 'release', 'billow_wasm.wasm');
if (!existsSync(wasmFile)) {
  console.error(`build-wasm: cargo did not produce ${wasmFile}`);
  process.exit(1);
}
mkdirSync(outDir, { recursive: true });
run('wasm-bindgen', ['--target', 'web', '--out-dir', outDir, wasmFile]);
console.log(`build-wasm: wrote ${outDir}`);
