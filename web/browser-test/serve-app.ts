// Builds the app as it ships (vite build, in mode 'test') and serves it with `vite preview` on a free local
// port: what the browser tests drive and what `npm run screenshot` photographs. Needs web/pkg (the
// wasm build), which `npm test` and `npm run screenshot` make first.
import { existsSync } from 'node:fs';
import { createServer } from 'node:net';
import { fileURLToPath } from 'node:url';
import { build, preview } from 'vite';

const CONFIG = fileURLToPath(new URL('../vite.config.ts', import.meta.url));
const WASM = fileURLToPath(new URL('../pkg/billow_wasm_bg.wasm', import.meta.url));

export interface ServedApp {
  /** The app's address, ending in `/`. */
  url: string;
  close(): Promise<void>;
}

function freePort(): Promise<number> {
  return new Promise((resolve, reject) => {
    const server = createServer();
    server.unref();
    server.on('error', reject);
    server.listen(0, '127.0.0.1', () => {
      const address = server.address();
      const port = typeof address === 'object' && address ? address.port : 0;
      server.close(() => resolve(port));
    });
  });
}

export async function serveBuiltApp(): Promise<ServedApp> {
  if (!existsSync(WASM)) throw new Error(`${WASM} is missing: run \`npm run build:wasm\` first.`);
  // Mode 'test' keeps the app's test hook (window.__billow); the shipped build has none.
  await build({ configFile: CONFIG, logLevel: 'warn', mode: 'test' });
  const port = await freePort();
  const server = await preview({
    configFile: CONFIG,
    logLevel: 'warn',
    preview: { host: '127.0.0.1', port, strictPort: true, open: false },
  });
  return { url: `http://127.0.0.1:${port}/`, close: () => server.close() };
}
