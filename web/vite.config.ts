import { fileURLToPath } from 'node:url';
import { defineConfig } from 'vite';

const here = (p: string): string => fileURLToPath(new URL(p, import.meta.url));

// The app lives in web/, static files in public/, the build goes to dist/ (git-ignored).
// `npm start` expects exactly port 5173 (the README links it), so a busy port is an error, not a
// silent move to another port.
export default defineConfig({
  root: here('.'),
  publicDir: here('../public'),
  base: './',
  build: {
    outDir: here('../dist'),
    emptyOutDir: true,
    target: 'es2022',
    // three.js alone is ~700 kB minified; one chunk for it is expected, not a mistake.
    chunkSizeWarningLimit: 1200,
  },
  server: { port: 5173, strictPort: true },
  preview: { port: 4173, strictPort: false },
});
