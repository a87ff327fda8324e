// The paint brush in the running app: the panel, the editor's paint mode and overlay, and the
// controller, so that the app itself only forwards four things (a new cape, each frame, undo/redo
// to a revision, and the stroke's end as an undo step). The brush works on an imported cape; on the
// default cape the app keeps it off (its pins come from the pin radius).
import type { PaintOptions } from '../ui/paint-panel';
import { createPaintPanel, PAINT_DEFAULTS } from '../ui/paint-panel';
import type { PaintPanel } from '../ui/paint-panel';
import { PaintController } from './paint-controller';
import type { PaintCore } from './paint-controller';
import type { PatternEditor } from './pattern-editor';
import type { DragHandler } from './pointer-input';

export interface PaintSessionHost {
  /** A stroke changed the paint: one undo step, recording `revision` (the app's entry: { params, paint }). */
  strokeEnded(revision: number): void;
  /** The core refused the paint (its message) or storage failed: shown to the user. */
  problem(message: string): void;
  /** The paint changed (stroke, undo, redo): the app stores it with the import (import-store.ts). */
  paintChanged?(paint: { pins: Uint8Array; response: Float32Array }): void;
}

export class PaintSession {
  private readonly controller = new PaintController();
  private readonly panel: PaintPanel;
  private options: PaintOptions = structuredClone(PAINT_DEFAULTS);
  private core: PaintCore | undefined;
  private deformability: Float32Array | undefined;
  private readonly handler: DragHandler;

  constructor(
    private readonly editor: PatternEditor,
    panelContainer: HTMLElement,
    private readonly host: PaintSessionHost,
  ) {
    this.panel = createPaintPanel(panelContainer, (options) => this.setOptions(options));
    this.handler = {
      cursor: 'crosshair',
      start: (_target, at) => this.controller.beginStroke(at, this.options.brush),
      move: (at) => this.controller.moveStroke(at),
      end: () => {
        const revision = this.controller.endStroke();
        if (revision === undefined) return;
        this.host.strokeEnded(revision);
        const paint = this.controller.paint;
        if (paint) this.host.paintChanged?.(paint);
      },
    };
  }

  /** The revision the next undo entry records. */
  get revision(): number {
    return this.controller.revision;
  }

  /** A new imported cape (`uvs`: the core's material-space uvs), or undefined for the default cape. */
  setCape(core: PaintCore | undefined, uvs?: Float32Array): void {
    this.core = core;
    if (core && uvs) {
      this.controller.setTemplate(uvs, core);
      this.deformability = core.deformability();
    } else {
      this.deformability = undefined;
      this.panel.setPainting(false);
    }
    this.showOverlay();
  }

  /** Undo/redo moved to an entry recording `revision`. */
  goTo(revision: number): void {
    const before = this.controller.revision;
    this.controller.goTo(revision);
    const paint = this.controller.paint;
    if (before !== this.controller.revision && paint) this.host.paintChanged?.(paint);
  }

  /**
   * Once per animation frame, before the cape is drawn: gives the core the paint if it changed and
   * returns the core's new deformability (the app hands it to the editor and the 3D view as it does
   * after a pin-radius change), else undefined.
   */
  frame(): Float32Array | undefined {
    if (!this.core) return undefined;
    const k = this.controller.frame(this.core, (error) => this.host.problem(error instanceof Error ? error.message : String(error)));
    if (k) {
      this.deformability = k;
      this.showOverlay();
    }
    return k;
  }

  /** The core's deformability after it took the paint (its answer comes after frame() sent it). */
  setDeformability(k: Float32Array): void {
    if (!this.core || k === this.deformability) return;
    this.deformability = k;
    this.showOverlay();
  }

  private setOptions(options: PaintOptions): void {
    if (options.painting && !this.core) {
      this.host.problem('The brush paints an imported cape: import one first (Import…).');
      this.panel.setPainting(false);
      return;
    }
    this.options = options;
    this.editor.setPaintHandler(options.painting ? this.handler : undefined, options.brush.radius);
    this.showOverlay();
  }

  private showOverlay(): void {
    const paint = this.controller.paint;
    if (!this.options.painting || !paint) {
      this.editor.setPaintOverlay(undefined);
      return;
    }
    const values = this.options.overlay === 'response' ? paint.response : this.deformability;
    this.editor.setPaintOverlay(values, paint.pins);
  }
}
