// The 2D pattern editor: the cape's flattened pattern (material space) with the live state of the
// model drawn over it, as in the paper's Figure 1(a): the mesh wireframe (orange), the peaks as
// circles whose radius is their weight (blue), the power-diagram edges (green), the valleys (blue
// dots) and the emitter arrows (green).
//
// Structure: one ViewTransform maps model→screen; the static layer (pattern, wireframe, pinning
// shade) is cached in an offscreen canvas and redrawn only on pan/zoom/resize/template change; the
// live layer is drawn every frame and registers what can be pointed at in a HitLayer. Dragging on
// empty space pans; targets with a registered DragHandler (issue 4: emitter handles) get the drag.
import type { Billow, EmitterParams } from '../core/billow';
import { HitLayer } from './hit-layer';
import type { HitTarget } from './hit-layer';
import { unionBounds, ViewTransform } from './view-transform';
import type { Bounds, ModelPoint } from './view-transform';
import { uniqueEdges } from './wireframe';

/** An emitter arrow is as long as the distance its peaks travel in this many seconds. */
export const EMITTER_ARROW_SECONDS = 1;
/** Shortest arrow drawn (px), so a calm emitter stays visible and grabbable. */
export const MIN_ARROW_PX = 18;
/** How close (px) the pointer must be to a peak's centre to hover it. */
const PEAK_HOVER_RADIUS_PX = 10;

export const EDITOR_COLOURS = {
  background: '#14161b',
  grid: 'rgba(255,255,255,0.045)',
  patternFill: 'rgba(255,255,255,0.035)',
  pinned: 'rgba(110,150,255,0.38)',
  wire: 'rgba(255,148,56,0.34)',
  outline: '#ff9438',
  cellEdge: '#3ddc84',
  peak: '#4ea1ff',
  peakFill: 'rgba(78,161,255,0.09)',
  valley: '#8cc4ff',
  emitter: '#3ddc84',
  emitterSelected: '#b6ffd6',
  hover: '#ffffff',
  text: '#c9ced8',
};

/** Which parts of the figure are drawn. Hidden parts cannot be hovered either. */
export interface EditorLayers {
  mesh: boolean;
  pinning: boolean;
  cells: boolean;
  peaks: boolean;
  valleys: boolean;
  emitters: boolean;
}

export const EDITOR_LAYER_DEFAULTS: EditorLayers = {
  mesh: true,
  pinning: true,
  cells: true,
  peaks: true,
  valleys: true,
  emitters: true,
};

/** A drag that belongs to a kind of hit target (e.g. an emitter handle). */
export interface DragHandler {
  start(target: HitTarget, at: ModelPoint): void;
  /** `event` carries the modifier keys (e.g. Shift snaps an angle). */
  move(at: ModelPoint, event?: PointerEvent): void;
  end(): void;
  cursor: string;
}

interface TemplateData {
  uvs: Float32Array;
  edges: Uint32Array;
  boundary: Float32Array[];
  bounds: Bounds;
  deformability: Float32Array;
  indices: Uint32Array;
}

interface FrameData {
  peaks: Float32Array;
  cellEdges: Float32Array;
  valleys: Float32Array;
  emitters: EmitterParams[];
  frameRate: number;
}

export class PatternEditor {
  readonly transform = new ViewTransform();
  readonly hits = new HitLayer();
  private layers: EditorLayers = { ...EDITOR_LAYER_DEFAULTS };
  private readonly ctx: CanvasRenderingContext2D;
  private readonly staticLayer = document.createElement('canvas');
  private staticDirty = true;
  private dirty = true;
  private dpr = 1;
  private template: TemplateData | undefined;
  private frame: FrameData | undefined;
  private hovered: HitTarget | undefined;
  private pointer: { x: number; y: number } | undefined;
  private pan: { pointerId: number; x: number; y: number } | undefined;
  private drag: { pointerId: number; handler: DragHandler } | undefined;
  private readonly dragHandlers = new Map<string, DragHandler>();
  private fitted = false;
  private readonly resizeObserver: ResizeObserver;
  private selectedEmitter = -1;
  private handlePositions: { origin: [number, number]; tip: [number, number] }[] = [];

  constructor(
    readonly canvas: HTMLCanvasElement,
    private readonly container: HTMLElement,
    private readonly tooltip: HTMLElement,
  ) {
    const ctx = canvas.getContext('2d');
    if (!ctx) throw new Error('This browser cannot draw 2D canvases.');
    this.ctx = ctx;
    this.resizeObserver = new ResizeObserver(() => this.resize());
    this.resizeObserver.observe(container);
    this.resize();
    this.bindInput();
  }

  /** Shows or hides parts of the figure. */
  setLayers(layers: Partial<EditorLayers>): void {
    this.layers = { ...this.layers, ...layers };
    this.staticDirty = true;
    this.dirty = true;
  }

  /** Lets a kind of hit target own pointer drags (issue 4's emitter handles). */
  setDragHandler(kind: string, handler: DragHandler): void {
    this.dragHandlers.set(kind, handler);
  }

  /** Marks one emitter as selected (drawn highlighted); -1 for none. */
  setSelectedEmitter(index: number): void {
    if (index === this.selectedEmitter) return;
    this.selectedEmitter = index;
    this.dirty = true;
  }

  /** The shortest arrow drawn, in metres at the current zoom. */
  minArrowLength(): number {
    return MIN_ARROW_PX / this.transform.scale;
  }

  /** Where each emitter's handles were last drawn, in CSS pixels from the canvas's top left. */
  emitterHandles(): { origin: [number, number]; tip: [number, number] }[] {
    return this.handlePositions.map((h) => ({ origin: [...h.origin], tip: [...h.tip] }));
  }

  /** Takes the template's pattern from the core (after construction or a template rebuild). */
  setTemplate(billow: Billow): void {
    const indices = billow.indices();
    this.template = {
      uvs: billow.uvs(),
      indices,
      edges: uniqueEdges(indices, billow.vertexCount),
      boundary: billow.boundary(),
      bounds: billow.patternBounds(),
      deformability: billow.deformability(),
    };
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

  /** Takes the current frame's peaks, power diagram and valleys. */
  setFrame(billow: Billow, emitters: EmitterParams[], frameRate: number): void {
    this.frame = {
      peaks: billow.peaks(),
      cellEdges: billow.cellEdges(),
      valleys: billow.valleys(),
      emitters,
      frameRate,
    };
    this.dirty = true;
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

  /** Draws if anything changed. */
  render(): void {
    if (!this.dirty) return;
    this.dirty = false;
    if (this.staticDirty) this.drawStatic();
    const { ctx, dpr } = this;
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.drawImage(this.staticLayer, 0, 0);
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    this.hits.clear();
    this.handlePositions = [];
    this.drawFrame();
    this.drawScaleBar();
    // Peaks move and come and go under a still pointer: hover what is under it now (drawn
    // highlighted from the next frame on).
    if (this.pointer && !this.pan && !this.drag) {
      this.setHovered(this.hits.pick(this.pointer.x, this.pointer.y));
    }
    this.updateTooltip();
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

  // --- static layer ---------------------------------------------------------------------------

  private drawStatic(): void {
    this.staticDirty = false;
    const ctx = this.staticLayer.getContext('2d');
    if (!ctx) return;
    const { transform: t, dpr } = this;
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.fillStyle = EDITOR_COLOURS.background;
    ctx.fillRect(0, 0, this.staticLayer.width, this.staticLayer.height);
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    this.drawGrid(ctx);
    const template = this.template;
    if (!template) return;

    // Work in metres for the mesh: one path, one stroke, whatever the vertex count.
    const [a, b, c, d, e, f] = t.canvasMatrix(dpr);
    ctx.setTransform(a, b, c, d, e, f);
    const px = 1 / (t.scale * dpr);

    const outline = new Path2D();
    for (const loop of template.boundary) {
      for (let i = 0; i + 1 < loop.length; i += 2) {
        if (i === 0) outline.moveTo(loop[i], loop[i + 1]);
        else outline.lineTo(loop[i], loop[i + 1]);
      }
      outline.closePath();
    }
    ctx.fillStyle = EDITOR_COLOURS.patternFill;
    ctx.fill(outline, 'evenodd');

    // Pinned cloth (k < 1) is tinted: the cape cannot move there (SPEC §5).
    const { uvs, indices, deformability: k } = template;
    ctx.fillStyle = EDITOR_COLOURS.pinned;
    for (let i = 0; this.layers.pinning && i + 2 < indices.length; i += 3) {
      const i0 = indices[i];
      const i1 = indices[i + 1];
      const i2 = indices[i + 2];
      const stiffness = 1 - (k[i0] + k[i1] + k[i2]) / 3;
      if (stiffness <= 0.02) continue;
      ctx.globalAlpha = Math.min(1, stiffness);
      ctx.beginPath();
      ctx.moveTo(uvs[2 * i0], uvs[2 * i0 + 1]);
      ctx.lineTo(uvs[2 * i1], uvs[2 * i1 + 1]);
      ctx.lineTo(uvs[2 * i2], uvs[2 * i2 + 1]);
      ctx.fill();
    }
    ctx.globalAlpha = 1;

    const wire = new Path2D();
    const { edges } = template;
    for (let i = 0; i + 1 < edges.length; i += 2) {
      const p = edges[i];
      const q = edges[i + 1];
      wire.moveTo(uvs[2 * p], uvs[2 * p + 1]);
      wire.lineTo(uvs[2 * q], uvs[2 * q + 1]);
    }
    ctx.strokeStyle = EDITOR_COLOURS.wire;
    ctx.lineWidth = 0.75 * px;
    if (this.layers.mesh) ctx.stroke(wire);

    ctx.strokeStyle = EDITOR_COLOURS.outline;
    ctx.lineWidth = 1.6 * px;
    ctx.stroke(outline);
  }

  private drawGrid(ctx: CanvasRenderingContext2D): void {
    const t = this.transform;
    // 10 cm grid, or 1 m when zoomed far out, so lines never crowd closer than ~12 px.
    const spacing = t.scale * 0.1 >= 12 ? 0.1 : 1;
    const topLeft = t.toModel(0, 0);
    const bottomRight = t.toModel(t.width, t.height);
    ctx.strokeStyle = EDITOR_COLOURS.grid;
    ctx.lineWidth = 1;
    ctx.beginPath();
    for (let u = Math.ceil(topLeft.u / spacing) * spacing; u <= bottomRight.u; u += spacing) {
      const x = Math.round(t.toScreenX(u)) + 0.5;
      ctx.moveTo(x, 0);
      ctx.lineTo(x, t.height);
    }
    for (let v = Math.ceil(bottomRight.v / spacing) * spacing; v <= topLeft.v; v += spacing) {
      const y = Math.round(t.toScreenY(v)) + 0.5;
      ctx.moveTo(0, y);
      ctx.lineTo(t.width, y);
    }
    ctx.stroke();
  }

  // --- live layer -------------------------------------------------------------------------------

  private drawFrame(): void {
    const frame = this.frame;
    if (!frame) return;
    const { layers } = this;
    if (layers.cells) this.drawCellEdges(frame);
    if (layers.peaks) this.drawPeaks(frame);
    if (layers.valleys) this.drawValleys(frame);
    if (layers.emitters) frame.emitters.forEach((emitter, index) => this.drawEmitter(emitter, index, frame.frameRate));
  }

  private drawCellEdges(frame: FrameData): void {
    const { ctx, transform: t } = this;
    ctx.lineWidth = 1.5;
    ctx.strokeStyle = EDITOR_COLOURS.cellEdge;
    ctx.beginPath();
    const edges = frame.cellEdges;
    for (let i = 0; i + 3 < edges.length; i += 4) {
      ctx.moveTo(t.toScreenX(edges[i]), t.toScreenY(edges[i + 1]));
      ctx.lineTo(t.toScreenX(edges[i + 2]), t.toScreenY(edges[i + 3]));
    }
    ctx.stroke();
  }

  private drawPeaks(frame: FrameData): void {
    const { ctx, transform: t } = this;
    // Circles first, centres last: a later circle's fill must not veil an earlier peak's centre.
    const peaks = frame.peaks;
    const hoveredPeak = this.hovered?.kind === 'peak' ? this.hovered.index : -1;
    for (let i = 0, n = 0; i + 4 < peaks.length; i += 5, n++) {
      ctx.beginPath();
      ctx.arc(t.toScreenX(peaks[i]), t.toScreenY(peaks[i + 1]), Math.max(0, t.toScreenLength(peaks[i + 3])), 0, Math.PI * 2);
      ctx.fillStyle = EDITOR_COLOURS.peakFill;
      ctx.fill();
      ctx.lineWidth = 1.5;
      ctx.strokeStyle = EDITOR_COLOURS.peak;
      ctx.stroke();
    }
    for (let i = 0, n = 0; i + 4 < peaks.length; i += 5, n++) {
      const x = t.toScreenX(peaks[i]);
      const y = t.toScreenY(peaks[i + 1]);
      if (n === hoveredPeak) {
        ctx.beginPath();
        ctx.arc(x, y, Math.max(0, t.toScreenLength(peaks[i + 3])), 0, Math.PI * 2);
        ctx.lineWidth = 2.5;
        ctx.strokeStyle = EDITOR_COLOURS.hover;
        ctx.stroke();
      }
      ctx.beginPath();
      ctx.arc(x, y, n === hoveredPeak ? 5 : 3.5, 0, Math.PI * 2);
      ctx.fillStyle = n === hoveredPeak ? EDITOR_COLOURS.hover : EDITOR_COLOURS.peak;
      ctx.fill();
      this.hits.addCircle(x, y, PEAK_HOVER_RADIUS_PX, { kind: 'peak', index: n }, 0);
    }
  }

  private drawValleys(frame: FrameData): void {
    const { ctx, transform: t } = this;
    const valleys = frame.valleys;
    ctx.fillStyle = EDITOR_COLOURS.valley;
    for (let i = 0; i + 3 < valleys.length; i += 4) {
      ctx.beginPath();
      ctx.arc(t.toScreenX(valleys[i]), t.toScreenY(valleys[i + 1]), 2.5, 0, Math.PI * 2);
      ctx.fill();
    }
  }

  private drawEmitter(emitter: EmitterParams, index: number, frameRate: number): void {
    const { ctx, transform: t } = this;
    const [dx, dy] = emitter.direction;
    const norm = Math.hypot(dx, dy) || 1;
    const length = Math.max(MIN_ARROW_PX, t.toScreenLength(emitter.step * frameRate * EMITTER_ARROW_SECONDS));
    const x0 = t.toScreenX(emitter.origin[0]);
    const y0 = t.toScreenY(emitter.origin[1]);
    // Screen y points down, model v up.
    const ux = dx / norm;
    const uy = -dy / norm;
    const x1 = x0 + ux * length;
    const y1 = y0 + uy * length;
    const head = 11;
    const hoveredHere = this.hovered?.index === index && this.hovered.kind.startsWith('emitter');
    const hoveredPart = hoveredHere ? this.hovered?.kind : undefined;
    const selected = index === this.selectedEmitter;
    const colour = selected ? EDITOR_COLOURS.emitterSelected : EDITOR_COLOURS.emitter;

    if (selected) {
      // A soft halo along the selected arrow, under it.
      ctx.strokeStyle = 'rgba(61,220,132,0.28)';
      ctx.lineWidth = 10;
      ctx.lineCap = 'round';
      ctx.beginPath();
      ctx.moveTo(x0, y0);
      ctx.lineTo(x1, y1);
      ctx.stroke();
    }
    ctx.strokeStyle = colour;
    ctx.fillStyle = hoveredPart === 'emitter-tip' ? EDITOR_COLOURS.hover : colour;
    ctx.lineWidth = hoveredHere ? 3.5 : 2.5;
    ctx.lineCap = 'round';
    ctx.beginPath();
    ctx.moveTo(x0, y0);
    ctx.lineTo(x1 - ux * head * 0.6, y1 - uy * head * 0.6);
    ctx.stroke();
    ctx.beginPath();
    ctx.moveTo(x1, y1);
    ctx.lineTo(x1 - ux * head - uy * head * 0.5, y1 - uy * head + ux * head * 0.5);
    ctx.lineTo(x1 - ux * head + uy * head * 0.5, y1 - uy * head - ux * head * 0.5);
    ctx.closePath();
    ctx.fill();
    ctx.beginPath();
    ctx.arc(x0, y0, hoveredPart === 'emitter-origin' ? 6.5 : 5, 0, Math.PI * 2);
    ctx.fillStyle = hoveredPart === 'emitter-origin' ? EDITOR_COLOURS.hover : EDITOR_COLOURS.background;
    ctx.fill();
    ctx.stroke();

    ctx.fillStyle = colour;
    ctx.font = selected ? '700 12px system-ui, sans-serif' : '600 11px system-ui, sans-serif';
    ctx.textAlign = 'left';
    ctx.textBaseline = 'middle';
    ctx.fillText(`E${index + 1}`, x0 + 9, y0 - 10);

    // Handles; above peaks so they win when both are under the pointer. The shaft moves the arrow
    // like its base does, so a long arrow can be grabbed anywhere.
    this.hits.addCircle(x0, y0, 10, { kind: 'emitter-origin', index }, 10);
    this.hits.addCircle(x1, y1, 11, { kind: 'emitter-tip', index }, 11);
    for (let along = 18; along < length - 18; along += 12) {
      this.hits.addCircle(x0 + ux * along, y0 + uy * along, 6, { kind: 'emitter-origin', index }, 9);
    }
    this.handlePositions[index] = { origin: [x0, y0], tip: [x1, y1] };
  }

  private drawScaleBar(): void {
    const { ctx, transform: t } = this;
    const candidates = [0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1, 2, 5];
    const metres = candidates.find((m) => t.toScreenLength(m) >= 60) ?? 5;
    const px = t.toScreenLength(metres);
    // Top right: the legend takes the bottom left, and narrow panes have no room beside it.
    const x1 = t.width - 14;
    const x0 = x1 - px;
    const y = 30;
    ctx.strokeStyle = EDITOR_COLOURS.text;
    ctx.lineWidth = 1.5;
    ctx.beginPath();
    ctx.moveTo(x0, y - 4);
    ctx.lineTo(x0, y);
    ctx.lineTo(x1, y);
    ctx.lineTo(x1, y - 4);
    ctx.stroke();
    ctx.fillStyle = EDITOR_COLOURS.text;
    ctx.font = '11px system-ui, sans-serif';
    ctx.textAlign = 'center';
    ctx.textBaseline = 'bottom';
    ctx.fillText(metres < 1 ? `${Math.round(metres * 100)} cm` : `${metres} m`, (x0 + x1) / 2, y - 5);
  }

  // --- input ------------------------------------------------------------------------------------

  private bindInput(): void {
    const c = this.canvas;
    c.addEventListener('pointerdown', (e) => this.onPointerDown(e));
    c.addEventListener('pointermove', (e) => this.onPointerMove(e));
    c.addEventListener('pointerup', (e) => this.onPointerUp(e));
    c.addEventListener('pointercancel', (e) => this.onPointerUp(e));
    c.addEventListener('pointerleave', () => {
      this.pointer = undefined;
      this.setHovered(undefined);
    });
    c.addEventListener('wheel', (e) => this.onWheel(e), { passive: false });
    c.addEventListener('dblclick', () => this.fitView());
    c.addEventListener('contextmenu', (e) => e.preventDefault());
  }

  private local(e: PointerEvent | WheelEvent): { x: number; y: number } {
    const rect = this.canvas.getBoundingClientRect();
    return { x: e.clientX - rect.left, y: e.clientY - rect.top };
  }

  private onPointerDown(e: PointerEvent): void {
    const p = this.local(e);
    const target = e.button === 0 ? this.hits.pick(p.x, p.y) : undefined;
    const handler = target ? this.dragHandlers.get(target.kind) : undefined;
    if (target && handler) {
      this.drag = { pointerId: e.pointerId, handler };
      this.setHovered(target);
      handler.start(target, this.transform.toModel(p.x, p.y));
    } else if (e.button === 0 || e.button === 1) {
      this.pan = { pointerId: e.pointerId, x: p.x, y: p.y };
      this.canvas.style.cursor = 'grabbing';
    } else {
      return;
    }
    this.canvas.setPointerCapture(e.pointerId);
    e.preventDefault();
  }

  private onPointerMove(e: PointerEvent): void {
    const p = this.local(e);
    this.pointer = p;
    if (this.drag?.pointerId === e.pointerId) {
      this.drag.handler.move(this.transform.toModel(p.x, p.y), e);
      return;
    }
    if (this.pan?.pointerId === e.pointerId) {
      this.transform.panBy(p.x - this.pan.x, p.y - this.pan.y);
      this.pan.x = p.x;
      this.pan.y = p.y;
      this.fitted = false;
      this.staticDirty = true;
      this.dirty = true;
      return;
    }
    this.setHovered(this.hits.pick(p.x, p.y));
  }

  private onPointerUp(e: PointerEvent): void {
    if (this.drag?.pointerId === e.pointerId) {
      this.drag.handler.end();
      this.drag = undefined;
    }
    if (this.pan?.pointerId === e.pointerId) this.pan = undefined;
    if (this.canvas.hasPointerCapture(e.pointerId)) this.canvas.releasePointerCapture(e.pointerId);
    this.updateCursor();
  }

  private onWheel(e: WheelEvent): void {
    e.preventDefault();
    const p = this.local(e);
    // Pixel-mode wheels and trackpads report in px; line-mode mice in lines (~16 px each).
    const delta = e.deltaMode === 1 ? e.deltaY * 16 : e.deltaY;
    this.transform.zoomAt(p.x, p.y, Math.exp(-delta * 0.0015));
    this.fitted = false;
    this.staticDirty = true;
    this.dirty = true;
  }

  private setHovered(target: HitTarget | undefined): void {
    if (target?.kind === this.hovered?.kind && target?.index === this.hovered?.index) return;
    this.hovered = target;
    this.dirty = true;
    this.updateCursor();
  }

  private updateCursor(): void {
    if (this.pan) return;
    const handler = this.hovered ? this.dragHandlers.get(this.hovered.kind) : undefined;
    this.canvas.style.cursor = handler ? handler.cursor : this.hovered ? 'help' : 'grab';
  }

  private updateTooltip(): void {
    const frame = this.frame;
    const hovered = this.hovered;
    const pointer = this.pointer;
    const rows = frame && hovered ? tooltipRows(frame, hovered) : undefined;
    if (!rows || !pointer) {
      this.tooltip.hidden = true;
      return;
    }
    this.tooltip.replaceChildren(...rows);
    this.tooltip.hidden = false;
    const x = Math.min(pointer.x + 14, this.transform.width - this.tooltip.offsetWidth - 6);
    const y = Math.min(pointer.y + 14, this.transform.height - this.tooltip.offsetHeight - 6);
    this.tooltip.style.transform = `translate(${Math.round(x)}px, ${Math.round(y)}px)`;
  }

  /** Redraw on the next render() (e.g. after the emitters changed). */
  invalidate(): void {
    this.dirty = true;
  }

  dispose(): void {
    this.resizeObserver.disconnect();
  }
}

function tooltipRows(frame: FrameData, target: HitTarget): HTMLElement[] | undefined {
  if (target.kind === 'peak') {
    const i = target.index * 5;
    if (i + 4 >= frame.peaks.length) return undefined;
    return [
      row('Peak', `emitter ${Math.round(frame.peaks[i + 4]) + 1}`),
      row('Height', formatLength(frame.peaks[i + 2])),
      row('Weight', formatLength(frame.peaks[i + 3])),
    ];
  }
  if (target.kind.startsWith('emitter')) {
    const e = frame.emitters[target.index];
    if (!e) return undefined;
    return [
      row('Emitter', `${target.index + 1}`),
      row('Speed', `${formatLength(e.step * frame.frameRate)}/s`),
      row('Spacing', formatLength(e.spacing)),
    ];
  }
  return undefined;
}

function row(label: string, value: string): HTMLElement {
  const div = document.createElement('div');
  const l = document.createElement('span');
  l.className = 'tooltip-label';
  l.textContent = label;
  const v = document.createElement('span');
  v.className = 'tooltip-value';
  v.textContent = value;
  div.append(l, v);
  return div;
}

/** Metres as centimetres with one decimal ("4.2 cm"): the scale of crests on a cape. */
export function formatLength(metres: number): string {
  return `${(metres * 100).toFixed(1)} cm`;
}
