// Display options: what the editor draws and how the 3D view shows the cape. They change the
// picture, never the animation, so they are not Params (an export or a link ignores them).
import GUI from 'lil-gui';
import { EDITOR_LAYER_DEFAULTS } from '../editor/editor-layers';
import type { EditorLayers } from '../editor/editor-layers';

export interface ViewOptions extends EditorLayers {
  /** Colour the cape by its offset instead of the cloth colours. */
  offsetColours: boolean;
  showAvatar: boolean;
  shadows: boolean;
}

const VIEW_DEFAULTS: ViewOptions = {
  ...EDITOR_LAYER_DEFAULTS,
  offsetColours: false,
  showAvatar: true,
  shadows: true,
};

const LABELS: Record<keyof ViewOptions, string> = {
  mesh: 'Mesh',
  pinning: 'Pinning',
  cells: 'Power diagram',
  peaks: 'Peaks',
  valleys: 'Valleys',
  emitters: 'Emitters',
  keyedPaths: 'Keyed paths',
  offsetColours: 'Offset colours',
  showAvatar: 'Avatar',
  shadows: 'Shadows',
};

export function createViewPanel(container: HTMLElement, onChange: (options: ViewOptions) => void): GUI {
  const options: ViewOptions = { ...VIEW_DEFAULTS };
  const gui = new GUI({ container, title: 'View', width: container.clientWidth || 300, injectStyles: false });
  gui.domElement.classList.add('billow-gui');
  const pattern = gui.addFolder('Pattern');
  const cape = gui.addFolder('Cape');
  for (const key of Object.keys(LABELS) as (keyof ViewOptions)[]) {
    const folder = key in EDITOR_LAYER_DEFAULTS ? pattern : cape;
    const controller = folder.add(options, key).name(LABELS[key]);
    controller.domElement.dataset.field = `view.${key}`;
    controller.onChange(() => onChange({ ...options }));
  }
  gui.close(); // secondary: out of the way until wanted
  return gui;
}
