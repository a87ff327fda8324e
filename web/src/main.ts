// lil-gui's own stylesheet (its panels inject none: injectStyles is off under the page's CSP), then ours.
import 'lil-gui/dist/lil-gui.css';
import './styles.css';
import { App } from './app';
import { findMissingFeature, showFatal } from './capabilities';
import { loadCore } from './core/billow';

function byId<T extends HTMLElement>(id: string): T {
  const el = document.getElementById(id);
  if (!el) throw new Error(`index.html lacks #${id}`);
  return el as T;
}

/** This page without its query and hash: the default scene, the way out of a link that cannot open. */
function defaultSceneHref(): string {
  return location.pathname;
}

async function main(): Promise<void> {
  const root = byId('app');
  const missing = findMissingFeature();
  if (missing) {
    showFatal(root, missing.title, missing.detail);
    return;
  }
  try {
    await loadCore();
  } catch (error) {
    showFatal(root, 'The Billow core could not start', error instanceof Error ? error.message : String(error));
    return;
  }
  try {
    // Test builds only: the browser tests make startup fail here to see the message below.
    if (import.meta.env.MODE === 'test' && new URLSearchParams(location.search).has('failStartup')) {
      throw new Error('startup failed on purpose (?failStartup, a test build)');
    }
    await App.start({
      patternPane: byId('pattern-pane'),
      patternCanvas: byId<HTMLCanvasElement>('pattern-canvas'),
      tooltip: byId('pattern-tooltip'),
      capePane: byId('cape-pane'),
      capeCanvas: byId<HTMLCanvasElement>('cape-canvas'),
      stats: byId('stats'),
      panel: byId('panel'),
      timeline: byId('timeline'),
      notices: byId('notices'),
      offsetLegend: byId('offset-legend'),
    });
  } catch (error) {
    // Whatever the link or the stored imports held, the page says so instead of staying on "loading".
    const reason = error instanceof Error ? error.message : String(error);
    console.error(error);
    showFatal(root, 'Billow could not open this page', `${reason}. The default scene opens without this link.`, {
      action: { label: 'Open the default scene', href: defaultSceneHref() },
      state: 'failed',
    });
    return;
  }
  document.body.dataset.state = 'ready';
}

void main();
