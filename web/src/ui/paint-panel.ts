// The paint brush's panel: painting on or off, what the brush paints (pins on, pins off, a
// response), its radius and softness, the response it paints, and what the overlay shows. Like the
// view options these are not Params: the paint itself travels with the imported cape
// (import-store.ts, scene-file.ts), never in the link.
import GUI from 'lil-gui';
import { BRUSH_DEFAULTS } from '../editor/paint-brush';
import type { BrushSettings, PaintMode } from '../editor/paint-brush';
import type { OverlayValue } from '../editor/paint-overlay';

export interface PaintOptions {
  /** Drags on the pattern paint instead of panning and moving emitters. */
  painting: boolean;
  brush: BrushSettings;
  overlay: OverlayValue;
}

export const PAINT_DEFAULTS: PaintOptions = { painting: false, brush: { ...BRUSH_DEFAULTS }, overlay: 'deformability' };

const MODES: Record<string, PaintMode> = { 'Pins on': 'pin', 'Pins off': 'unpin', Response: 'response' };
const OVERLAYS: Record<string, OverlayValue> = { Deformability: 'deformability', Response: 'response' };

/** The panel's fields as lil-gui edits them (radius in centimetres, softness in percent). */
interface PanelFields {
  painting: boolean;
  mode: PaintMode;
  radiusCm: number;
  value: number;
  softness: number;
  overlay: OverlayValue;
}

/** The panel's fields → the brush's options (pure, so the mapping is tested). */
export function optionsFromFields(fields: PanelFields): PaintOptions {
  return {
    painting: fields.painting,
    brush: {
      mode: fields.mode,
      radius: Math.min(1, Math.max(0.005, fields.radiusCm / 100)),
      value: Math.min(1, Math.max(0, fields.value)),
      falloff: Math.min(1, Math.max(0, fields.softness / 100)),
    },
    overlay: fields.overlay,
  };
}

export interface PaintPanel {
  gui: GUI;
  /** Turns painting on or off from elsewhere (a shortcut, or leaving the cape for the default one). */
  setPainting(on: boolean): void;
}

export function createPaintPanel(container: HTMLElement, onChange: (options: PaintOptions) => void): PaintPanel {
  const fields: PanelFields = {
    painting: PAINT_DEFAULTS.painting,
    mode: PAINT_DEFAULTS.brush.mode,
    radiusCm: PAINT_DEFAULTS.brush.radius * 100,
    value: PAINT_DEFAULTS.brush.value,
    softness: PAINT_DEFAULTS.brush.falloff * 100,
    overlay: PAINT_DEFAULTS.overlay,
  };
  const gui = new GUI({ container, title: 'Paint', width: container.clientWidth || 300, injectStyles: false });
  gui.domElement.classList.add('billow-gui');
  const changed = (): void => onChange(optionsFromFields(fields));
  const painting = gui.add(fields, 'painting').name('Paint on the pattern');
  const controllers = [
    painting,
    gui.add(fields, 'mode', MODES).name('Brush'),
    gui.add(fields, 'radiusCm', 0.5, 100, 0.5).name('Radius (cm)'),
    gui.add(fields, 'value', 0, 1, 0.01).name('Response'),
    gui.add(fields, 'softness', 0, 100, 1).name('Softness (%)'),
    gui.add(fields, 'overlay', OVERLAYS).name('Show'),
  ];
  const keys: (keyof PanelFields)[] = ['painting', 'mode', 'radiusCm', 'value', 'softness', 'overlay'];
  controllers.forEach((c, i) => {
    c.domElement.dataset.field = `paint.${keys[i]}`;
    c.onChange(changed);
  });
  gui.close();
  return {
    gui,
    setPainting(on: boolean): void {
      if (fields.painting === on) return;
      fields.painting = on;
      painting.updateDisplay();
      changed();
    },
  };
}
