// The page's Content-Security-Policy, in one place: vite.config.ts writes it into the built
// index.html (a meta tag) and serves it as a header in preview and dev; the browser tests check the
// app runs under it. Every script, style, worker and wasm module is a file of the app's own origin.

/** The directives, in the order they are written. */
const DIRECTIVES: [string, string][] = [
  ['default-src', "'self'"],
  // 'wasm-unsafe-eval' lets WebAssembly compile (the core) without allowing eval of JavaScript.
  ['script-src', "'self' 'wasm-unsafe-eval'"],
  ['worker-src', "'self'"],
  ['style-src', "'self'"],
  // lil-gui's stylesheet carries its icon font as a data: URL.
  ['font-src', "'self' data:"],
  ['object-src', "'none'"],
  ['base-uri', "'none'"],
  ['form-action', "'none'"],
  ['frame-ancestors', "'none'"],
];

/**
 * The policy as a header value. `meta`: for a meta tag, which cannot carry frame-ancestors (browsers
 * ignore it there, with a console warning). `dev`: for Vite's dev server, whose client injects each
 * stylesheet as a `<style>` element for hot reload, so styles may be inline there (the built app
 * has no inline style).
 */
export function contentSecurityPolicy(options: { meta?: boolean; dev?: boolean } = {}): string {
  return DIRECTIVES.filter(([name]) => !(options.meta && name === 'frame-ancestors'))
    .map(([name, value]) => `${name} ${options.dev && name === 'style-src' ? `${value} 'unsafe-inline'` : value}`)
    .join('; ');
}
