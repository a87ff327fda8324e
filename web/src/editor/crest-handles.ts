// Direct manipulation of one crest at the frame shown (docs/model.md §19): press a peak to select
// it; drag it to move it; Shift-drag it up or down to raise or lower it; drag the handle on its rim
// to widen or narrow it. A drag changes that peak's edit at this frame (made on its first move,
// with the blend the app gives), all of one drag one undo step. The peak is named by its emitter
// and its key in the stream, so a drag follows it however the frame's list of peaks is ordered.
//
// The geometry is pure (unit-tested); createCrestDragHandlers wires it to the editor's DragHandler
// hook and sends every change through the host, as the emitter handles do.
import type { Params } from '../core/billow';
import { PEAK_STRIDE } from '../core/core-readout';
import { addCrestChange, heightForRise } from './crest-edits';
import type { CrestChange, PeakRef } from './crest-edits';
import type { PatternFrame } from './pattern-data';
import type { DragHandler } from './pointer-input';
import type { ModelPoint } from './view-transform';

/** Metres a peak rises per pixel of a Shift-drag upward on screen (100 px: 5 cm). */
export const RISE_PER_PX = 0.0005;

/** A peak of the frame shown, as the gestures read it (after the free-edge rule, as drawn). */
export interface ShownPeak {
  ref: PeakRef;
  u: number;
  v: number;
  height: number;
  weight: number;
  /** 0–1: how far the peak has faded in (what an edit's height is scaled by). */
  life: number;
  /** The unit direction of the peak's travel (across its ridge). */
  travel: [number, number];
}

/** Peak `index` of `frame`, or undefined past the end. */
export function shownPeak(frame: PatternFrame, index: number): ShownPeak | undefined {
  const { peaks, peakKeys } = frame;
  const i = index * PEAK_STRIDE;
  if (index < 0 || i + PEAK_STRIDE > peaks.length || 2 * index + 1 >= peakKeys.length) return undefined;
  const [ridgeU, ridgeV] = [peaks[i + 5], peaks[i + 6]];
  const ridge = Math.hypot(ridgeU, ridgeV);
  return {
    ref: { emitter: Math.round(peaks[i + 4]), peak: peakKeys[2 * index] },
    u: peaks[i],
    v: peaks[i + 1],
    height: peaks[i + 2],
    weight: peaks[i + 3],
    life: peakKeys[2 * index + 1],
    // The ridge lies across the travel; a peak without one travels along +u.
    travel: ridge > 0 ? [-ridgeV / ridge, ridgeU / ridge] : [1, 0],
  };
}

/** The index in `frame` of the peak `ref` names, or -1 when it is not on the cloth there. */
export function findShownPeak(frame: PatternFrame, ref: PeakRef): number {
  const count = Math.min(frame.peaks.length / PEAK_STRIDE, frame.peakKeys.length / 2);
  for (let n = 0; n < count; n++) {
    if (Math.round(frame.peaks[n * PEAK_STRIDE + 4]) === ref.emitter && frame.peakKeys[2 * n] === ref.peak) return n;
  }
  return -1;
}

/**
 * The peak whose crest the material-space point (u, v) lies deepest inside: its distance from the
 * peak in units of the crest's outline (the weight across the travel, weight × ridge ratio along
 * the ridge), at most 1; -1 when the point is inside no crest's outline.
 */
export function peakUnder(frame: PatternFrame, u: number, v: number): number {
  let best = -1;
  let bestDepth = 1;
  for (let n = 0; ; n++) {
    const p = shownPeak(frame, n);
    if (!p) return best;
    const i = n * PEAK_STRIDE;
    const ratio = Math.max(1, Math.hypot(frame.peaks[i + 5], frame.peaks[i + 6]));
    const [du, dv] = [u - p.u, v - p.v];
    const along = du * p.travel[0] + dv * p.travel[1];
    const across = -du * p.travel[1] + dv * p.travel[0];
    const w = Math.max(p.weight, 1e-6);
    const depth = Math.hypot(along / w, across / (w * ratio));
    if (depth <= bestDepth) {
      best = n;
      bestDepth = depth;
    }
  }
}

export function samePeak(a: PeakRef | undefined, b: PeakRef | undefined): boolean {
  return a !== undefined && b !== undefined && a.emitter === b.emitter && a.peak === b.peak;
}

/** Where a peak's weight handle sits: on its crest's rim (its weight away), ahead along its travel. */
export function weightHandle(peak: ShownPeak): [number, number] {
  return [peak.u + peak.travel[0] * peak.weight, peak.v + peak.travel[1] * peak.weight];
}

/** The change a move drag makes: the peak follows the pointer from where it was grabbed. */
export function moveChange(grab: ModelPoint, at: ModelPoint): CrestChange {
  return { offset: [at.u - grab.u, at.v - grab.v] };
}

/** The change a Shift-drag makes: `upPx` pixels up on screen raise the peak RISE_PER_PX each. */
export function heightChange(peak: ShownPeak, upPx: number): CrestChange {
  return { height: heightForRise(upPx * RISE_PER_PX, peak.life) };
}

/** The change a drag of the weight handle makes: the crest's rim follows the pointer. */
export function weightChange(peak: ShownPeak, at: ModelPoint): CrestChange {
  return { weight: Math.hypot(at.u - peak.u, at.v - peak.v) - peak.weight };
}

/** What the drag handlers need from the app. */
interface CrestEditHost {
  /** The scene's parameters now (the edit is made in a copy). */
  params(): Params;
  /** The frame shown: the edit holds in full there. */
  frame(): number;
  /** Peak `index` of the frame shown. */
  peak(index: number): ShownPeak | undefined;
  /** The blend (frames) a new edit gets. */
  blend(): number;
  /** Selects a peak (and stops playback: an edit belongs to one frame). */
  select(ref: PeakRef): void;
  /** Applies an edit; all changes of one drag share `group` (one undo step). */
  requestParams(next: Params, group: string): void;
  /** The drag ended: its undo entry is complete. */
  endGesture(): void;
  /** The edit cannot be made (the scene holds the most edits it may). */
  refused(message: string): void;
}

type Gesture = 'move' | 'height' | 'weight';

/** Drag handlers for the editor's `peak` and `crest-weight` hit targets. */
export function createCrestDragHandlers(host: CrestEditHost): { peak: DragHandler; weight: DragHandler } {
  let drag:
    | { gesture: Gesture; start: Params; frame: number; peak: ShownPeak; grab: ModelPoint; y: number; group: string; changed: boolean }
    | undefined;
  let gestures = 0;

  const begin = (gesture: Gesture, index: number, at: ModelPoint, event: PointerEvent | undefined): void => {
    const peak = host.peak(index);
    if (!peak) return;
    host.select(peak.ref);
    drag = {
      gesture: gesture === 'move' && event?.shiftKey === true ? 'height' : gesture,
      start: host.params(),
      frame: host.frame(),
      peak,
      grab: at,
      y: event?.clientY ?? 0,
      group: `crest-drag-${++gestures}`,
      changed: false,
    };
  };

  const move = (at: ModelPoint, event: PointerEvent | undefined): void => {
    if (!drag) return;
    const { peak } = drag;
    const change =
      drag.gesture === 'move'
        ? moveChange(drag.grab, at)
        : drag.gesture === 'height'
          ? heightChange(peak, drag.y - (event?.clientY ?? drag.y))
          : weightChange(peak, at);
    // Each move restates the whole drag against the scene as it was at the press.
    const edited = addCrestChange(drag.start, { ...peak.ref, frame: drag.frame }, change, host.blend());
    if ('refused' in edited) {
      host.refused(edited.refused);
      drag = undefined;
      return;
    }
    drag.changed = true;
    host.requestParams(edited.params, drag.group);
  };

  const end = (): void => {
    const changed = drag?.changed === true;
    drag = undefined;
    if (changed) host.endGesture();
  };

  return {
    peak: { cursor: 'move', start: (target, at, event) => begin('move', target.index, at, event), move, end },
    weight: { cursor: 'ew-resize', start: (target, at, event) => begin('weight', target.index, at, event), move, end },
  };
}
