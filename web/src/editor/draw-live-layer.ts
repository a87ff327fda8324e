// The editor's live layer, drawn every frame over the cached static one: the power diagram's edges,
// the peaks as circles whose radius is their weight (ringed where a crest edit acts, the selected
// one with its weight handle), the valleys, the keyed trails and the emitter arrows. Whatever can
// be pointed at registers itself in the HitLayer while it is drawn, so hit tests always match the
// picture.
import type { CrestEdit } from '../core/billow';
import { crestEditActs } from './crest-edits';
import { samePeak, shownPeak, weightHandle } from './crest-handles';
import type { PeakRef } from './crest-edits';
import { EDITOR_COLOURS } from './editor-colours';
import type { EditorLayers } from './editor-layers';
import { drawEmitterArrow } from './draw-emitter-arrow';
import type { ArrowHandles } from './draw-emitter-arrow';
import type { HitLayer, HitTarget } from './hit-layer';
import type { KeyedTrail } from './keyed-trails';
import type { PatternFrame } from './pattern-data';
import { PEAK_STRIDE } from '../core/core-readout';
import type { ViewTransform } from './view-transform';

/** How close (px) the pointer must be to a peak's centre to hover it. */
const PEAK_HOVER_RADIUS_PX = 10;

/** The weight handle's half side (px), and how close the pointer must be to grab it. */
const WEIGHT_HANDLE_PX = 4;
const WEIGHT_HANDLE_HIT_PX = 8;

/** The radius (px) of the ring round an edited peak's centre. */
const CREST_RING_PX = 8;

/** What the peaks' rings show: the scene's crest edits at the frame shown, and the selected peak. */
export interface CrestState {
  edits: readonly CrestEdit[];
  frame: number;
  /** The seamless loop's length in frames, 0 for none (an edit's blend wraps round it). */
  loopFrames: number;
  selected: PeakRef | undefined;
}

/** What the live layer shows besides the frame: the visible parts, the hovered and the selected. */
interface LiveLayerState {
  layers: EditorLayers;
  hovered: HitTarget | undefined;
  /** The selected emitter's index, or -1 for none. */
  selectedEmitter: number;
  /** Where keyed emitters go over their keys (keyed-trails.ts). */
  trails: readonly KeyedTrail[];
  crests: CrestState;
}

/** Draws the frame and returns where each emitter's handles are (indexed by emitter). */
export function drawLiveLayer(
  ctx: CanvasRenderingContext2D,
  t: ViewTransform,
  hits: HitLayer,
  frame: PatternFrame,
  state: LiveLayerState,
): ArrowHandles[] {
  const { layers, hovered } = state;
  const handles: ArrowHandles[] = [];
  if (layers.cells) drawCellEdges(ctx, t, frame);
  if (layers.peaks) drawPeaks(ctx, t, hits, frame, hovered, state.crests);
  if (layers.valleys) drawValleys(ctx, t, frame);
  if (layers.keyedPaths) drawKeyedTrails(ctx, t, state.trails);
  if (layers.emitters) {
    frame.emitters.forEach((emitter, index) => {
      handles[index] = drawEmitterArrow(ctx, t, hits, emitter, index, frame.frameRate, hovered, index === state.selectedEmitter);
    });
  }
  return handles;
}

/** Length (px) of a trail's direction ticks, and the radius (px) of its key dots. */
const TRAIL_TICK_PX = 9;
const TRAIL_DOT_PX = 2.5;

/** Each keyed trail faintly: its origin's path, a tick along the direction every tenth, a dot per key frame. */
function drawKeyedTrails(ctx: CanvasRenderingContext2D, t: ViewTransform, trails: readonly KeyedTrail[]): void {
  ctx.strokeStyle = EDITOR_COLOURS.keyedTrail;
  ctx.fillStyle = EDITOR_COLOURS.keyedTrail;
  ctx.lineWidth = 1.5;
  for (const trail of trails) {
    ctx.beginPath();
    for (let i = 0; i + 1 < trail.points.length; i += 2) {
      const p = t.toScreen(trail.points[i], trail.points[i + 1]);
      if (i === 0) ctx.moveTo(p.x, p.y);
      else ctx.lineTo(p.x, p.y);
    }
    for (const [u, v, x, y] of trail.ticks) {
      const a = t.toScreen(u, v);
      const d = t.toScreenDirection(x, y);
      const len = Math.hypot(d.x, d.y) || 1;
      ctx.moveTo(a.x, a.y);
      ctx.lineTo(a.x + (d.x / len) * TRAIL_TICK_PX, a.y + (d.y / len) * TRAIL_TICK_PX);
    }
    ctx.stroke();
    ctx.beginPath();
    for (const [u, v] of trail.keyDots) {
      const p = t.toScreen(u, v);
      ctx.moveTo(p.x + TRAIL_DOT_PX, p.y);
      ctx.arc(p.x, p.y, TRAIL_DOT_PX, 0, 2 * Math.PI);
    }
    ctx.fill();
  }
}

function drawCellEdges(ctx: CanvasRenderingContext2D, t: ViewTransform, frame: PatternFrame): void {
  ctx.lineWidth = 1.5;
  ctx.strokeStyle = EDITOR_COLOURS.cellEdge;
  ctx.beginPath();
  const edges = frame.cellEdges;
  for (let i = 0; i + 3 < edges.length; i += 4) {
    const a = t.toScreen(edges[i], edges[i + 1]);
    const b = t.toScreen(edges[i + 2], edges[i + 3]);
    ctx.moveTo(a.x, a.y);
    ctx.lineTo(b.x, b.y);
  }
  ctx.stroke();
}

function drawPeaks(
  ctx: CanvasRenderingContext2D,
  t: ViewTransform,
  hits: HitLayer,
  frame: PatternFrame,
  hovered: HitTarget | undefined,
  crests: CrestState,
): void {
  // Outlines first, centres last: a later crest's fill must not veil an earlier peak's centre.
  const peaks = frame.peaks;
  const hoveredPeak = hovered?.kind === 'peak' || hovered?.kind === 'crest-weight' ? hovered.index : -1;
  for (let i = 0; i + PEAK_STRIDE - 1 < peaks.length; i += PEAK_STRIDE) {
    ctx.beginPath();
    crestOutline(ctx, t, peaks, i);
    ctx.fillStyle = EDITOR_COLOURS.peakFill;
    ctx.fill();
    ctx.lineWidth = 1.5;
    ctx.strokeStyle = EDITOR_COLOURS.peak;
    ctx.stroke();
  }
  drawCrestRings(ctx, t, hits, frame, crests);
  for (let i = 0, n = 0; i + PEAK_STRIDE - 1 < peaks.length; i += PEAK_STRIDE, n++) {
    const { x, y } = t.toScreen(peaks[i], peaks[i + 1]);
    if (n === hoveredPeak) {
      ctx.beginPath();
      crestOutline(ctx, t, peaks, i);
      ctx.lineWidth = 2.5;
      ctx.strokeStyle = EDITOR_COLOURS.hover;
      ctx.stroke();
    }
    ctx.beginPath();
    ctx.arc(x, y, n === hoveredPeak ? 5 : 3.5, 0, Math.PI * 2);
    ctx.fillStyle = n === hoveredPeak ? EDITOR_COLOURS.hover : EDITOR_COLOURS.peak;
    ctx.fill();
    hits.addCircle(x, y, PEAK_HOVER_RADIUS_PX, { kind: 'peak', index: n }, 0);
  }
}

/**
 * A ring round each peak a crest edit acts on at this frame (solid at the edit's own frame, dashed
 * within its blend), and the selected peak's outline with its weight handle.
 */
function drawCrestRings(ctx: CanvasRenderingContext2D, t: ViewTransform, hits: HitLayer, frame: PatternFrame, crests: CrestState): void {
  const count = Math.min(frame.peaks.length / PEAK_STRIDE, frame.peakKeys.length / 2);
  for (let n = 0; n < count; n++) {
    const peak = shownPeak(frame, n);
    if (!peak) continue;
    let acts: 'full' | 'blend' | undefined;
    for (const edit of crests.edits) {
      if (edit.emitter !== peak.ref.emitter || edit.peak !== peak.ref.peak) continue;
      const here = crestEditActs(edit, crests.frame, crests.loopFrames);
      if (here === 'full' || (here === 'blend' && acts === undefined)) acts = here;
    }
    const selected = samePeak(peak.ref, crests.selected);
    if (acts === undefined && !selected) continue;
    if (acts !== undefined) {
      // The crest's outline and a ring round its centre, which shows however small the crest is.
      const at = t.toScreen(peak.u, peak.v);
      ctx.beginPath();
      crestOutline(ctx, t, frame.peaks, n * PEAK_STRIDE);
      ctx.moveTo(at.x + CREST_RING_PX, at.y);
      ctx.arc(at.x, at.y, CREST_RING_PX, 0, Math.PI * 2);
      ctx.setLineDash(acts === 'full' ? [] : [5, 4]);
      ctx.lineWidth = 2;
      ctx.strokeStyle = EDITOR_COLOURS.crestEdit;
      ctx.stroke();
      ctx.setLineDash([]);
    }
    if (selected) {
      ctx.beginPath();
      crestOutline(ctx, t, frame.peaks, n * PEAK_STRIDE);
      ctx.lineWidth = 2;
      ctx.strokeStyle = EDITOR_COLOURS.crestSelected;
      ctx.stroke();
      const [hu, hv] = weightHandle(peak);
      const h = t.toScreen(hu, hv);
      ctx.fillStyle = EDITOR_COLOURS.crestSelected;
      ctx.fillRect(h.x - WEIGHT_HANDLE_PX, h.y - WEIGHT_HANDLE_PX, 2 * WEIGHT_HANDLE_PX, 2 * WEIGHT_HANDLE_PX);
      hits.addCircle(h.x, h.y, WEIGHT_HANDLE_HIT_PX, { kind: 'crest-weight', index: n }, 5);
    }
  }
}

function drawValleys(ctx: CanvasRenderingContext2D, t: ViewTransform, frame: PatternFrame): void {
  const valleys = frame.valleys;
  ctx.fillStyle = EDITOR_COLOURS.valley;
  for (let i = 0; i + 3 < valleys.length; i += 4) {
    ctx.beginPath();
    const at = t.toScreen(valleys[i], valleys[i + 1]);
    ctx.arc(at.x, at.y, 2.5, 0, Math.PI * 2);
    ctx.fill();
  }
}

/** Below this ridge ratio a crest is round (a unit ridge vector, up to float rounding). */
export const ROUND_RATIO = 1.001;

/**
 * The path of the crest of the peak at `peaks[i]`: a circle of its weight, or, for a ridged crest,
 * the ellipse reaching weight × ratio across its travel (the ridge vector's direction and length).
 */
export function crestOutline(ctx: CanvasRenderingContext2D, t: ViewTransform, peaks: Float32Array, i: number): void {
  const [u, v, weight, ridgeU, ridgeV] = [peaks[i], peaks[i + 1], peaks[i + 3], peaks[i + 5], peaks[i + 6]];
  const at = t.toScreen(u, v);
  const radius = Math.max(0, t.toScreenLength(weight));
  const ratio = Math.hypot(ridgeU, ridgeV);
  if (!(ratio > ROUND_RATIO)) {
    ctx.arc(at.x, at.y, radius, 0, Math.PI * 2);
    return;
  }
  const across = t.toScreen(u + ridgeU, v + ridgeV);
  const angle = Math.atan2(across.y - at.y, across.x - at.x);
  ctx.ellipse(at.x, at.y, radius * ratio, radius, angle, 0, Math.PI * 2);
}
