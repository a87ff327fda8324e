// What Billow needs from the browser, checked before anything else runs, so a missing feature gives
// a clear message instead of a blank page.

export interface MissingFeature {
  title: string;
  detail: string;
}

export function findMissingFeature(): MissingFeature | undefined {
  if (typeof WebAssembly !== 'object' || typeof WebAssembly.instantiate !== 'function') {
    return {
      title: 'This browser cannot run WebAssembly',
      detail:
        'Billow computes the cape with a WebAssembly core. Use a current Chrome, Edge, Firefox or Safari, ' +
        'and check that WebAssembly is not disabled by a policy or an extension.',
    };
  }
  if (!supportsWasmSimd()) {
    return {
      title: 'This browser cannot run WebAssembly SIMD',
      detail:
        'Billow computes the cape with a WebAssembly core that uses SIMD (Chrome and Edge 91 or later, ' +
        'Firefox 89 or later, Safari 16.4 or later). Update the browser, or use a current Chrome, Edge, ' +
        'Firefox or Safari.',
    };
  }
  const gl = tryWebGL2();
  if (!gl) {
    return {
      title: 'This browser cannot show WebGL2',
      detail:
        'The 3D view needs WebGL2. Turn on hardware acceleration in the browser settings, update the ' +
        'graphics driver, or try a current Chrome, Edge, Firefox or Safari.',
    };
  }
  gl.getExtension('WEBGL_lose_context')?.loseContext();
  return undefined;
}

/**
 * Whether WebAssembly SIMD validates: a module whose one function splats an i8x16 and counts its
 * bits (the probe of wasm-feature-detect).
 */
export function supportsWasmSimd(): boolean {
  const probe = new Uint8Array([
    0, 97, 115, 109, 1, 0, 0, 0, 1, 5, 1, 96, 0, 1, 123, 3, 2, 1, 0, 10, 10, 1, 8, 0, 65, 0, 253, 15, 253, 98, 11,
  ]);
  try {
    return WebAssembly.validate(probe);
  } catch {
    return false;
  }
}

function tryWebGL2(): WebGL2RenderingContext | null {
  try {
    return document.createElement('canvas').getContext('webgl2');
  } catch {
    return null;
  }
}

/** A way out of a page that could not start: a link and its label. */
export interface FatalAction {
  label: string;
  href: string;
}

/**
 * Replaces the app with a message. Text only. `state` is the body's data-state afterwards:
 * `unsupported` (the browser lacks a feature) or `failed` (the app could not start).
 */
export function showFatal(
  root: HTMLElement,
  title: string,
  detail: string,
  options: { action?: FatalAction; state?: 'unsupported' | 'failed' } = {},
): void {
  const box = document.createElement('div');
  box.className = 'fatal';
  box.setAttribute('role', 'alert');
  const h = document.createElement('h1');
  h.textContent = title;
  const p = document.createElement('p');
  p.textContent = detail;
  box.append(h, p);
  if (options.action) {
    const a = document.createElement('a');
    a.className = 'fatal-action';
    a.href = options.action.href;
    a.textContent = options.action.label;
    box.append(a);
  }
  root.replaceChildren(box);
  document.body.dataset.state = options.state ?? 'unsupported';
}
