// The selected peak's crest edit at the frame shown, as numbers: its blend, its move, its height
// and its weight, and Delete. Shown while a peak is selected in the pattern editor; a value typed
// here makes the edit when there is none yet. It only reports what the user asked for; the app
// owns the edits and calls show() with them.
import GUI from 'lil-gui';
import type { CrestEdit } from '../core/billow';
import { crestEditName } from '../editor/crest-edits';
import type { CrestEditValues, PeakRef } from '../editor/crest-edits';

/** What the panel shows: the selected peak, the frame, its edit there, and the blend of a new edit. */
export interface CrestPanelState {
  peak: PeakRef;
  frame: number;
  /** The peak's edit at this frame, if it has one. */
  edit: CrestEdit | undefined;
  /** Without one: the frame of the peak's nearest edit whose blend reaches this frame, if any. */
  easedBy: number | undefined;
  /** Whether the peak is on the cloth at this frame (an edit of a peak that is not edits nothing). */
  alive: boolean;
  /** The blend a new edit gets. */
  blend: number;
}

interface CrestPanelHandlers {
  /** Sets the edit's values (making the edit when there is none). */
  set(values: CrestEditValues): void;
  /** The blend of the edits made from now on (while the peak has no edit here). */
  setNewBlend(blend: number): void;
  remove(): void;
  deselect(): void;
}

/** The panel's fields as lil-gui edits them: lengths in centimetres. */
interface PanelFields {
  blend: number;
  moveU: number;
  moveV: number;
  height: number;
  weight: number;
  remove: () => void;
  deselect: () => void;
}

const CM = 100;

export class CrestEditPanel {
  private readonly gui: GUI;
  private readonly fields: PanelFields;
  private readonly removeButton: ReturnType<GUI['add']>;
  private state: CrestPanelState | undefined;

  constructor(container: HTMLElement, handlers: CrestPanelHandlers) {
    this.gui = new GUI({ container, title: 'Crest edit', width: container.clientWidth || 300, injectStyles: false });
    this.gui.domElement.classList.add('billow-gui', 'crest-edit-panel');
    // First in the side panel: it opens when a peak is clicked, and belongs where the eye goes.
    container.prepend(this.gui.domElement);
    this.fields = {
      blend: 12,
      moveU: 0,
      moveV: 0,
      height: 0,
      weight: 0,
      remove: () => handlers.remove(),
      deselect: () => handlers.deselect(),
    };
    const f = this.fields;
    const add = (key: keyof PanelFields, name: string, title: string) => {
      const c = this.gui.add(f, key).name(name);
      c.domElement.dataset.field = `crest.${key}`;
      c.domElement.title = title;
      return c;
    };
    add('blend', 'Blend (frames)', 'Frames over which the edit eases in before its frame and out after it')
      .min(1)
      .max(1000)
      .step(1)
      .onFinishChange((blend: number) => {
        if (!Number.isFinite(blend)) return;
        if (this.state?.edit) handlers.set({ blend });
        else handlers.setNewBlend(blend);
      });
    const number = (key: 'moveU' | 'moveV' | 'height' | 'weight', name: string, title: string, values: (x: number) => CrestEditValues) =>
      add(key, name, title)
        .step(0.01)
        .onFinishChange((x: number) => {
          if (Number.isFinite(x)) handlers.set(values(x / CM));
        });
    number('moveU', 'Move u (cm)', 'How far the edit moves the peak along u', (u) => ({ offset: [u, this.state?.edit?.offset[1] ?? 0] }));
    number('moveV', 'Move v (cm)', 'How far the edit moves the peak along v', (v) => ({ offset: [this.state?.edit?.offset[0] ?? 0, v] }));
    number('height', 'Height (cm)', 'What the edit adds to the peak’s height (times its life)', (height) => ({ height }));
    number('weight', 'Weight (cm)', 'What the edit adds to the peak’s weight (its crest’s radius)', (weight) => ({ weight }));
    this.removeButton = add('remove', 'Delete edit', 'Delete this peak’s edit at this frame');
    add('deselect', 'Done', 'Deselect the peak (or click the pattern away from the peaks)');
    this.gui.hide();
  }

  /** Shows the selected peak's edit at the frame shown; undefined hides the panel. */
  show(state: CrestPanelState | undefined): void {
    this.state = state;
    if (!state) {
      this.gui.hide();
      return;
    }
    const { edit } = state;
    const name = crestEditName({ ...state.peak, frame: state.frame });
    const status = edit
      ? 'edited'
      : !state.alive
        ? 'not on the cloth at this frame'
        : state.easedBy !== undefined
          ? `eased by its edit at frame ${state.easedBy}; drag it to edit it here`
          : 'drag it, or type a value';
    this.gui.title(`Crest at ${name}: ${status}`);
    const f = this.fields;
    f.blend = edit?.blend ?? state.blend;
    f.moveU = round((edit?.offset[0] ?? 0) * CM);
    f.moveV = round((edit?.offset[1] ?? 0) * CM);
    f.height = round((edit?.height ?? 0) * CM);
    f.weight = round((edit?.weight ?? 0) * CM);
    for (const c of this.gui.controllers) c.updateDisplay();
    this.removeButton.enable(edit !== undefined);
    this.gui.show();
  }
}

/** Centimetres to a hundredth of a millimetre, so float noise does not show. */
function round(cm: number): number {
  return Math.round(cm * 1000) / 1000 + 0;
}
