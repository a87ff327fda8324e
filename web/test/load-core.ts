// Loads the real wasm core into Node for tests, from the bytes that `npm run build:wasm` wrote.
import { existsSync, readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { loadCoreSync } from '../src/core/billow';

export const WASM_PATH = fileURLToPath(new URL('../pkg/billow_wasm_bg.wasm', import.meta.url));

export function loadTestCore(): void {
  if (!existsSync(WASM_PATH)) {
    throw new Error(`${WASM_PATH} is missing: run \`npm run build:wasm\` first.`);
  }
  loadCoreSync(readFileSync(WASM_PATH));
}
