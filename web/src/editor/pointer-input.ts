// The editor's pointer input: hover, drags and the view's pan and zoom. A press on a hit target
// whose kind has a DragHandler (the emitter handles, the peaks) goes to that handler as model
// points; a press anywhere else pans, and one released without moving is a click on nothing; the
// wheel zooms about the pointer; a double click frames the pattern again.
// While a paint handler is set (the brush is on), every left-button drag paints instead: the middle
// button still pans and the wheel still zooms, so the view can move between strokes.
import type { HitLayer, HitTarget } from './hit-layer';
import type { ModelPoint, ViewTransform } from './view-transform';

/** A drag that belongs to a kind of hit target (e.g. an emitter handle). */
export interface DragHandler {
  /** `event` carries the modifier keys at the press and where it was on screen. */
  start(target: HitTarget, at: ModelPoint, event?: PointerEvent): void;
  /** `event` carries the modifier keys (e.g. Shift snaps an angle). */
  move(at: ModelPoint, event?: PointerEvent): void;
  end(): void;
  cursor: string;
}

/** What the input tells the editor. */
interface PointerInputHost {
  /** The user panned or zoomed: the view is no longer the fitted one, and both layers must redraw. */
  viewMoved(): void;
  /** The hovered target changed: its highlight must redraw. */
  hoverChanged(): void;
  /** A double click: frame the pattern again. */
  fit(): void;
  /** A left click (a press that did not move) on nothing that can be pointed at. */
  clickedEmpty(): void;
}

/** A press that moves less than this (px) before it is released is a click, not a pan. */
const CLICK_PX = 3;

export class PointerInput {
  private hoveredTarget: HitTarget | undefined;
  private pointerAt: { x: number; y: number } | undefined;
  private pan: { pointerId: number; x: number; y: number; moved: boolean; button: number; start: { x: number; y: number } } | undefined;
  private drag: { pointerId: number; handler: DragHandler } | undefined;
  private readonly dragHandlers = new Map<string, DragHandler>();
  private paintHandler: DragHandler | undefined;

  constructor(
    private readonly canvas: HTMLCanvasElement,
    private readonly transform: ViewTransform,
    private readonly hits: HitLayer,
    private readonly host: PointerInputHost,
  ) {
    canvas.addEventListener('pointerdown', (e) => this.onPointerDown(e));
    canvas.addEventListener('pointermove', (e) => this.onPointerMove(e));
    canvas.addEventListener('pointerup', (e) => this.onPointerUp(e));
    canvas.addEventListener('pointercancel', (e) => this.onPointerUp(e));
    canvas.addEventListener('pointerleave', () => {
      this.pointerAt = undefined;
      if (this.paintHandler) this.host.hoverChanged();
      this.setHovered(undefined);
    });
    canvas.addEventListener('wheel', (e) => this.onWheel(e), { passive: false });
    canvas.addEventListener('dblclick', () => this.host.fit());
    canvas.addEventListener('contextmenu', (e) => e.preventDefault());
  }

  /** What the pointer is over. */
  get hovered(): HitTarget | undefined {
    return this.hoveredTarget;
  }

  /** Where the pointer is, in CSS pixels from the canvas's top left; undefined when outside. */
  get pointer(): { x: number; y: number } | undefined {
    return this.pointerAt;
  }

  /** Lets a kind of hit target own pointer drags. */
  setDragHandler(kind: string, handler: DragHandler): void {
    this.dragHandlers.set(kind, handler);
  }

  /** Makes left-button drags paint (a handler) or behave as usual again (undefined). */
  setPaintHandler(handler: DragHandler | undefined): void {
    if (this.drag && this.drag.handler === this.paintHandler) {
      this.drag.handler.end();
      this.drag = undefined;
    }
    this.paintHandler = handler;
    this.updateCursor();
  }

  /**
   * Hovers what is under a still pointer now. Peaks move and come and go under it, so the editor
   * calls this after each redraw of the hit targets; during a pan or a drag the hover stays.
   */
  pickAgain(): void {
    if (this.pointerAt && !this.pan && !this.drag) {
      this.setHovered(this.hits.pick(this.pointerAt.x, this.pointerAt.y));
    }
  }

  private local(e: PointerEvent | WheelEvent): { x: number; y: number } {
    const rect = this.canvas.getBoundingClientRect();
    return { x: e.clientX - rect.left, y: e.clientY - rect.top };
  }

  private onPointerDown(e: PointerEvent): void {
    const p = this.local(e);
    const target = e.button === 0 && !this.paintHandler ? this.hits.pick(p.x, p.y) : undefined;
    const handler = target ? this.dragHandlers.get(target.kind) : undefined;
    if (e.button === 0 && this.paintHandler) {
      this.drag = { pointerId: e.pointerId, handler: this.paintHandler };
      this.paintHandler.start({ kind: 'paint', index: -1 }, this.transform.toModel(p.x, p.y));
    } else if (target && handler) {
      this.drag = { pointerId: e.pointerId, handler };
      this.setHovered(target);
      handler.start(target, this.transform.toModel(p.x, p.y), e);
    } else if (e.button === 0 || e.button === 1) {
      this.pan = { pointerId: e.pointerId, x: p.x, y: p.y, moved: false, button: e.button, start: p };
      this.canvas.style.cursor = 'grabbing';
    } else {
      return;
    }
    this.canvas.setPointerCapture(e.pointerId);
    e.preventDefault();
  }

  private onPointerMove(e: PointerEvent): void {
    const p = this.local(e);
    this.pointerAt = p;
    // The brush's outline follows the pointer.
    if (this.paintHandler) this.host.hoverChanged();
    if (this.drag?.pointerId === e.pointerId) {
      this.drag.handler.move(this.transform.toModel(p.x, p.y), e);
      return;
    }
    if (this.pan?.pointerId === e.pointerId) {
      if (Math.hypot(p.x - this.pan.start.x, p.y - this.pan.start.y) >= CLICK_PX) this.pan.moved = true;
      this.transform.panBy(p.x - this.pan.x, p.y - this.pan.y);
      this.pan.x = p.x;
      this.pan.y = p.y;
      this.host.viewMoved();
      return;
    }
    this.setHovered(this.hits.pick(p.x, p.y));
  }

  private onPointerUp(e: PointerEvent): void {
    if (this.drag?.pointerId === e.pointerId) {
      this.drag.handler.end();
      this.drag = undefined;
    }
    if (this.pan?.pointerId === e.pointerId) {
      const click = !this.pan.moved && this.pan.button === 0 && !this.hits.pick(this.pan.start.x, this.pan.start.y);
      this.pan = undefined;
      if (click) this.host.clickedEmpty();
    }
    if (this.canvas.hasPointerCapture(e.pointerId)) this.canvas.releasePointerCapture(e.pointerId);
    this.updateCursor();
  }

  private onWheel(e: WheelEvent): void {
    e.preventDefault();
    const p = this.local(e);
    // Pixel-mode wheels and trackpads report in px; line-mode mice in lines (~16 px each).
    const delta = e.deltaMode === 1 ? e.deltaY * 16 : e.deltaY;
    this.transform.zoomAt(p.x, p.y, Math.exp(-delta * 0.0015));
    this.host.viewMoved();
  }

  private setHovered(target: HitTarget | undefined): void {
    if (target?.kind === this.hoveredTarget?.kind && target?.index === this.hoveredTarget?.index) return;
    this.hoveredTarget = target;
    this.host.hoverChanged();
    this.updateCursor();
  }

  private updateCursor(): void {
    if (this.pan) return;
    if (this.paintHandler) {
      this.canvas.style.cursor = this.paintHandler.cursor;
      return;
    }
    const handler = this.hoveredTarget ? this.dragHandlers.get(this.hoveredTarget.kind) : undefined;
    this.canvas.style.cursor = handler ? handler.cursor : this.hoveredTarget ? 'help' : 'grab';
  }
}
