import './styles.css';
import { App } from './app';
import { findMissingFeature, showFatal } from './capabilities';
import { loadCore } from './core/billow';

function byId<T extends HTMLElement>(id: string): T {
  const el = document.getElementById(id);
  if (!el) throw new Error(`index.html lacks #${id}`);
  return el as T;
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
  new App({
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
  document.body.dataset.state = 'ready';
}

void main();
