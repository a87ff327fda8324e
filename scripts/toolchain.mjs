// Shared by setup.mjs and build-wasm.mjs: what the wasm build needs and what is installed.
import { spawnSync } from 'node:child_process';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';

/** The exact wasm-bindgen version pinned (`=x.y.z`) in core-rs/wasm/Cargo.toml. */
export function pinnedWasmBindgenVersion(root) {
  const manifest = readFileSync(join(root, 'core-rs', 'wasm', 'Cargo.toml'), 'utf8');
  const match = /^\s*wasm-bindgen\s*=\s*(?:\{[^}]*version\s*=\s*)?"=\s*([0-9]+\.[0-9]+\.[0-9]+)"/m.exec(manifest);
  if (!match) {
    throw new Error('core-rs/wasm/Cargo.toml must pin wasm-bindgen exactly, e.g. wasm-bindgen = "=0.2.130"');
  }
  return match[1];
}

/** The installed wasm-bindgen CLI version, or undefined when it is not on the PATH. */
export function installedWasmBindgenVersion() {
  const out = capture('wasm-bindgen', ['--version']);
  return out ? /([0-9]+\.[0-9]+\.[0-9]+)/.exec(out)?.[1] : undefined;
}

/** stdout of a command, or undefined when it cannot run or fails. */
export function capture(cmd, args) {
  const result = spawnSync(cmd, args, { encoding: 'utf8' });
  return result.status === 0 ? result.stdout : undefined;
}
