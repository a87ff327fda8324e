// The 2D pattern editor: the cape's flattened pattern (material space) with the live state of the
// model drawn over it, as in the paper's Figure 1(a): the mesh wireframe (orange), the peaks as
// circles whose radius is their weight (blue), the power-diagram edges (green), the valleys (blue
// dots) and the emitter arrows (green).
//
// Structure: one ViewTransform maps model→screen; the static layer (pattern, wireframe, pinning
// shade) is cached in an offscreen canvas and redrawn only on pan/zoom/resize/template change; the
// live layer is drawn every frame and registers what can be pointed at in a HitLayer, which
// PointerInput reads to hover, drag (targets with a DragHandler: the emitter handles, the peaks
// and the selected peak's weight handle) or pan.
import type { EmitterParams } from '../core/billow';
import type { FrameReadout, TemplateReadout } from '../core/core-readout';
import { MIN_ARROW_PX } from './draw-emitter-arrow';
import type { ArrowHandles } from './draw-emitter-arrow';
import { shownPeak, weightHandle } from './crest-handles';
import type { ShownPeak } from './crest-handles';
import { drawLiveLayer } from './draw-live-layer';
import type { CrestState } from './draw-live-layer';
import { drawScaleBar } from './draw-scale-bar';
import { drawStaticLayer } from './draw-static-layer';
import { EDITOR_LAYER_DEFAULTS } from './editor-layers';
import type { EditorLayers } from './editor-layers';
import type { KeyedTrail } from './keyed-trails';
import { HitLayer } from './hit-layer';
import { drawPaintOverlay } from './paint-overlay';
import { readPatternFrame, readPatternTemplate } from './pattern-data';
import type { PatternFrame, PatternTemplate } from './pattern-data';
import { showTooltip } from './pattern-tooltip';
import { PointerInput } from './pointer-input';
import type { DragHandler } from './pointer-input';
import { unionBounds, ViewTransform } from './view-transform';
import type { Bounds } from './view-transform';

export class PatternEditor {
  private readonly transform = new ViewTransform();
  private readonly hits = new HitLayer();
  private readonly input: PointerInput;
  private layers: EditorLayers = { ...EDITOR_LAYER_DEFAULTS };
  private trails: readonly KeyedTrail[] = [];
  private readonly ctx: CanvasRenderingContext2D;
  private readonly staticLayer = document.createElement('canvas');
  private staticDirty = true;
  private dirty = true;
  private dpr = 1;
  private template: PatternTemplate | undefined;
  private frame: PatternFrame | undefined;
  private fitted = false;
  private readonly resizeObserver: ResizeObserver;
  private selectedEmitter = -1;
  private crests: CrestState = { edits: [], frame: 0, loopFrames: 0, selected: undefined };
  private emptyClick: () => void = () => {};
  private handlePositions: ArrowHandles[] = [];
  /** While the brush is on: the values the overlay colours, the pins it dots, the brush's radius (m). */
  private paintOverlay: { values: Float32Array; pins: Uint8Array | undefined } | undefined;
  private brushRadius: number | undefined;

  constructor(
    private readonly canvas: HTMLCanvasElement,
    private readonly container: HTMLElement,
    private readonly tooltip: HTMLElement,
  ) {
    const ctx = canvas.getContext('2d');
    if (!ctx) throw new Error('This browser cannot draw 2D canvases.');
    this.ctx = ctx;
    this.input = new PointerInput(canvas, this.transform, this.hits, {
      viewMoved: () => {
        this.fitted = false;
        this.staticDirty = true;
        this.dirty = true;
      },
      hoverChanged: () => {
        this.dirty = true;
      },
      fit: () => this.fitView(),
      clickedEmpty: () => this.emptyClick(),
    });
    this.resizeObserver = new ResizeObserver(() => this.resize());
    this.resizeObserver.observe(container);
    this.resize();
  }

  /** Shows or hides parts of the figure. */
  setLayers(layers: Partial<EditorLayers>): void {
    this.layers = { ...this.layers, ...layers };
    this.staticDirty = true;
    this.dirty = true;
  }

  /** Lets a kind of hit target own pointer drags (the emitter handles). */
  setDragHandler(kind: string, handler: DragHandler): void {
    this.input.setDragHandler(kind, handler);
  }

  /** What a click on nothing that can be pointed at does (it deselects). */
  setEmptyClickHandler(handler: () => void): void {
    this.emptyClick = handler;
  }

  /**
   * Turns the brush on (drags paint through `handler`, the brush's outline of `radius` metres
   * follows the pointer) or off (undefined).
   */
  setPaintHandler(handler: DragHandler | undefined, radius?: number): void {
    this.input.setPaintHandler(handler);
    this.brushRadius = handler ? radius : undefined;
    this.dirty = true;
  }

  /** Colours the pattern by `values` (0–1 per vertex) with `pins` dotted; undefined hides it. */
  setPaintOverlay(values: Float32Array | undefined, pins?: Uint8Array): void {
    this.paintOverlay = values ? { values, pins } : undefined;
    this.staticDirty = true;
    this.dirty = true;
  }

  /** Marks one emitter as selected (drawn highlighted); -1 for none. */
  setSelectedEmitter(index: number): void {
    if (index === this.selectedEmitter) return;
    this.selectedEmitter = index;
    this.dirty = true;
  }

  /** The scene's crest edits at the frame shown and the selected peak, which the rings show. */
  setCrestState(crests: CrestState): void {
    const now = this.crests;
    if (
      now.edits === crests.edits &&
      now.frame === crests.frame &&
      now.loopFrames === crests.loopFrames &&
      now.selected === crests.selected
    ) {
      return;
    }
    this.crests = crests;
    this.dirty = true;
  }

  /** The frame shown as the editor keeps it (undefined before the first). */
  frameShown(): PatternFrame | undefined {
    return this.frame;
  }

  /** Peak `index` of the frame shown, as the crest gestures read it. */
  peak(index: number): ShownPeak | undefined {
    return this.frame ? shownPeak(this.frame, index) : undefined;
  }

  /**
   * The peaks of the frame shown with where they and their weight handles are drawn (CSS pixels
   * from the canvas's top left).
   */
  shownPeaks(): (ShownPeak & { x: number; y: number; handle: { x: number; y: number } })[] {
    const frame = this.frame;
    if (!frame) return [];
    const out: (ShownPeak & { x: number; y: number; handle: { x: number; y: number } })[] = [];
    for (let n = 0; ; n++) {
      const peak = shownPeak(frame, n);
      if (!peak) return out;
      const [hu, hv] = weightHandle(peak);
      out.push({ ...peak, ...this.transform.toScreen(peak.u, peak.v), handle: this.transform.toScreen(hu, hv) });
    }
  }

  /** The shortest arrow drawn, in metres at the current zoom. */
  minArrowLength(): number {
    return MIN_ARROW_PX / this.transform.scale;
  }

  /** Where each emitter's handles were last drawn, in CSS pixels from the canvas's top left. */
  emitterHandles(): ArrowHandles[] {
    return this.handlePositions.map((h) => ({ origin: [...h.origin], tip: [...h.tip] }));
  }

  /** The pattern's turn on screen (radians, counter-clockwise). */
  get rotation(): number {
    return this.transform.rotation;
  }

  /** Turns the pattern on screen (radians, counter-clockwise) and frames it again. */
  setRotation(angle: number): void {
    this.transform.setRotation(angle);
    this.fitView();
  }

  /** Takes the template's pattern from the core (after construction or a template rebuild). */
  setTemplate(billow: TemplateReadout): void {
    this.template = readPatternTemplate(billow);
    this.staticDirty = true;
    this.dirty = true;
    if (!this.fitted) this.fitView();
  }

  /** Deformability changes with the pin radius without a new template. */
  setDeformability(deformability: Float32Array): void {
    if (!this.template) return;
    this.template.deformability = deformability;
    this.staticDirty = true;
    this.dirty = true;
  }

  /** Takes the keyed trails to draw under the arrows (computed again by the app only when params change). */
  setKeyedTrails(trails: readonly KeyedTrail[]): void {
    if (trails === this.trails) return;
    this.trails = trails;
    this.dirty = true;
  }

  /** Takes the current frame's peaks, power diagram and valleys. */
  setFrame(billow: FrameReadout, emitters: EmitterParams[], frameRate: number): void {
    this.frame = readPatternFrame(billow, emitters, frameRate);
    this.dirty = true;
  }

  /** Draws if anything changed. */
  render(): void {
    if (!this.dirty) return;
    this.dirty = false;
    if (this.staticDirty) {
      this.staticDirty = false;
      drawStaticLayer(this.staticLayer, this.transform, this.dpr, this.template, this.layers);
      this.drawOverlay();
    }
    const { ctx, dpr } = this;
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.drawImage(this.staticLayer, 0, 0);
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    this.hits.clear();
    this.handlePositions = this.frame
      ? drawLiveLayer(ctx, this.transform, this.hits, this.frame, {
          layers: this.layers,
          hovered: this.input.hovered,
          selectedEmitter: this.selectedEmitter,
          trails: this.trails,
          crests: this.crests,
        })
      : [];
    drawScaleBar(ctx, this.transform);
    this.drawBrush(ctx);
    // What is under a still pointer now is drawn highlighted from the next frame on.
    this.input.pickAgain();
    showTooltip(this.tooltip, this.frame, this.input.hovered, this.input.pointer, this.transform.width, this.transform.height);
  }

  private drawOverlay(): void {
    const overlay = this.paintOverlay;
    const template = this.template;
    const ctx = this.staticLayer.getContext('2d');
    if (!overlay || !template || !ctx || overlay.values.length !== template.uvs.length / 2) return;
    const [a, b, c, d, e, f] = this.transform.canvasMatrix(this.dpr);
    ctx.setTransform(a, b, c, d, e, f);
    drawPaintOverlay(ctx, template.uvs, template.indices, overlay.values, overlay.pins, 1 / (this.transform.scale * this.dpr));
    ctx.setTransform(1, 0, 0, 1, 0, 0);
  }

  private drawBrush(ctx: CanvasRenderingContext2D): void {
    const at = this.input.pointer;
    if (this.brushRadius === undefined || !at) return;
    ctx.beginPath();
    ctx.arc(at.x, at.y, this.transform.toScreenLength(this.brushRadius), 0, 2 * Math.PI);
    ctx.strokeStyle = 'rgba(255, 255, 255, 0.9)';
    ctx.lineWidth = 1.5;
    ctx.stroke();
  }

  dispose(): void {
    this.resizeObserver.disconnect();
  }

  /** Frames the pattern and the emitters. */
  fitView(): void {
    if (!this.template) return;
    const boxes: Bounds[] = [this.template.bounds];
    for (const e of this.frame?.emitters ?? []) boxes.push([e.origin[0], e.origin[1], e.origin[0], e.origin[1]]);
    this.transform.fit(unionBounds(...boxes), 36);
    this.fitted = true;
    this.staticDirty = true;
    this.dirty = true;
  }

  private resize(): void {
    const width = Math.max(1, this.container.clientWidth);
    const height = Math.max(1, this.container.clientHeight);
    this.dpr = Math.min(window.devicePixelRatio || 1, 2);
    for (const c of [this.canvas, this.staticLayer]) {
      c.width = Math.round(width * this.dpr);
      c.height = Math.round(height * this.dpr);
    }
    this.canvas.style.width = `${width}px`;
    this.canvas.style.height = `${height}px`;
    const wasFitted = this.fitted;
    this.transform.setSize(width, height);
    if (wasFitted && this.template) this.fitView();
    this.staticDirty = true;
    this.dirty = true;
    this.render();
  }
}
