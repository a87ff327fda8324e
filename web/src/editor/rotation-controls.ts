// Turning the pattern view: quarter turns either way and a free angle. A UV layout is not always
// upright; the view shows the pins at the top by default (pinsUpRotation) and the user can turn it.
import type { PatternEditor } from './pattern-editor';

const DEGREES = 180 / Math.PI;

/** The controls' handle: the app sets the angle when a new pattern comes in. */
export interface RotationControls {
  show(angle: number): void;
}

export function createRotationControls(pane: HTMLElement, editor: PatternEditor): RotationControls {
  const box = document.createElement('div');
  box.className = 'rotation-controls';
  box.setAttribute('aria-label', 'Turn the pattern view');
  const slider = document.createElement('input');
  slider.type = 'range';
  slider.min = '-180';
  slider.max = '180';
  slider.step = '1';
  slider.title = 'Turn the pattern view';
  slider.dataset.field = 'view.rotation';
  const label = document.createElement('span');
  label.className = 'rotation-label';
  const set = (degrees: number): void => {
    const wrapped = ((((degrees + 180) % 360) + 360) % 360) - 180;
    editor.setRotation(wrapped / DEGREES);
    show(wrapped / DEGREES);
  };
  const show = (angle: number): void => {
    const degrees = Math.round(angle * DEGREES);
    slider.value = String(degrees);
    label.textContent = `${degrees}°`;
  };
  const button = (text: string, title: string, quarter: number): HTMLButtonElement => {
    const b = document.createElement('button');
    b.type = 'button';
    b.textContent = text;
    b.title = title;
    // Quarter turns land on multiples of 90°, so repeated presses never drift.
    b.addEventListener('click', () => set(Math.round((editor.rotation * DEGREES) / 90 + quarter) * 90));
    return b;
  };
  slider.addEventListener('input', () => set(Number(slider.value)));
  box.append(button('⟲', 'Turn 90° counter-clockwise', 1), slider, button('⟳', 'Turn 90° clockwise', -1), label);
  pane.append(box);
  show(editor.rotation);
  return { show };
}
