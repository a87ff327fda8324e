import { fileURLToPath } from 'node:url';
import { defineConfig } from 'vite';
import type { Plugin } from 'vite';
import { contentSecurityPolicy } from './src/content-security-policy.js';

const here = (p: string): string => fileURLToPath(new URL(p, import.meta.url));

/**
 * The policy as a meta tag right after the charset (a meta policy covers only what follows it), in
 * the built index.html, so a copy served without the header keeps it. Not in dev: see below.
 */
function cspMetaTag(): Plugin {
  const charset = '<meta charset="utf-8" />';
  return {
    name: 'billow-csp-meta',
    apply: 'build',
    transformIndexHtml(html) {
      if (!html.includes(charset)) throw new Error(`index.html lacks ${charset}, after which the CSP meta tag goes`);
      const tag = `<meta http-equiv="Content-Security-Policy" content="${contentSecurityPolicy({ meta: true })}" />`;
      return html.replace(charset, `${charset}\n    ${tag}`);
    },
  };
}

// The app lives in web/, static files in public/, the build goes to dist/ (git-ignored).
// `npm start` expects exactly port 5173 (the README links it), so a busy port is an error, not a
// silent move to another port. The Content-Security-Policy (src/content-security-policy.ts) is a
// header in dev and preview (frame-ancestors works only as a header) and a meta tag in the build.
export default defineConfig({
  root: here('.'),
  publicDir: here('../public'),
  base: './',
  plugins: [cspMetaTag()],
  // lil-gui ships its stylesheet but does not export it; the app imports it by this path (its
  // panels inject no <style>, which the policy would block).
  resolve: { alias: [{ find: /^lil-gui\/dist\/lil-gui\.css$/, replacement: here('../node_modules/lil-gui/dist/lil-gui.css') }] },
  build: {
    outDir: here('../dist'),
    emptyOutDir: true,
    target: 'es2022',
    // three.js alone is ~700 kB minified; one chunk for it is expected, not a mistake.
    chunkSizeWarningLimit: 1200,
  },
  server: { port: 5173, strictPort: true, headers: { 'Content-Security-Policy': contentSecurityPolicy({ dev: true }) } },
  preview: { port: 4173, strictPort: false, headers: { 'Content-Security-Policy': contentSecurityPolicy() } },
});
