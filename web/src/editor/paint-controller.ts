// The paint brush's glue between the pointer, the paint history and the core: a stroke starts on
// pointer down, paints on every move, and becomes one revision on pointer up; the core hears of the
// paint at most once per animation frame (its setPaint recomputes the deformability ramp, which is
// too costly per pointer event on a large cape), so the ramp follows the brush live.
//
// No DOM and no wasm of its own: the core is whatever has the contract's calls (`PaintCore`), so it
// is tested with a stand-in.
import { PaintStroke, VertexGrid, WeldGroups } from './paint-brush';
import type { BrushSettings, Paint, PatternPoint } from './paint-brush';
import { PaintHistory } from './paint-history';

/** The core's calls the brush needs (billow-wasm's setPaint, pinned, response, welds, deformability). */
export interface PaintCore {
  setPaint(pins: Uint8Array, response: Float32Array): void;
  pinned(): Uint8Array;
  response(): Float32Array;
  welds(): Uint32Array;
  deformability(): Float32Array;
}

export class PaintController {
  private grid: VertexGrid | undefined;
  private welds: WeldGroups | undefined;
  private history: PaintHistory | undefined;
  private stroke: PaintStroke | undefined;
  /** The paint differs from what the core was last given. */
  private pending = false;

  /**
   * Takes a new template's pattern (`uvs`, the core's material-space uvs) and the core's paint and
   * welds. The paint's history starts over: revisions of another mesh mean nothing on this one.
   */
  setTemplate(uvs: Float32Array, core: PaintCore): void {
    this.grid = new VertexGrid(uvs);
    this.welds = new WeldGroups(core.welds());
    this.history = new PaintHistory({ pins: core.pinned(), response: core.response() });
    this.stroke = undefined;
    this.pending = false;
  }

  /** The paint shown: the stroke's while one is under way, else the history's current revision. */
  get paint(): Paint | undefined {
    return this.stroke?.paint ?? this.history?.paint;
  }

  /** The history's revision (what the app's undo entries record next to the params). */
  get revision(): number {
    return this.history?.revision ?? 0;
  }

  get painting(): boolean {
    return this.stroke !== undefined;
  }

  beginStroke(at: PatternPoint, settings: BrushSettings): void {
    if (!this.grid || !this.history) return;
    this.stroke = new PaintStroke(this.grid, this.history.paint, settings, this.welds);
    this.moveStroke(at);
  }

  moveStroke(at: PatternPoint): void {
    if (!this.stroke) return;
    this.stroke.addSample(at);
    if (this.stroke.takeChanged()) this.pending = true;
  }

  /**
   * Ends the stroke: returns the new revision when it changed the paint (the app commits one undo
   * step with it), undefined when it changed nothing.
   */
  endStroke(): number | undefined {
    const stroke = this.stroke;
    this.stroke = undefined;
    if (!stroke || !this.history) return undefined;
    const change = stroke.change();
    if (!change) return undefined;
    return this.history.commit(change);
  }

  /** Moves the paint to an undo entry's revision; the core hears of it on the next frame. */
  goTo(revision: number): void {
    if (this.history?.goTo(revision)) this.pending = true;
  }

  /**
   * Once per animation frame: gives the core the paint if it changed, and returns the core's new
   * deformability then (for the overlay and the editor's pinning shade), else undefined. A core that
   * refuses the paint (it throws with a message) is reported through `onError` and stays as it was.
   */
  frame(core: PaintCore, onError: (error: unknown) => void): Float32Array | undefined {
    if (!this.pending) return undefined;
    this.pending = false;
    const paint = this.paint;
    if (!paint) return undefined;
    try {
      core.setPaint(paint.pins, paint.response);
    } catch (error) {
      onError(error);
      return undefined;
    }
    return core.deformability();
  }
}
