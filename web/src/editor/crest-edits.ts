// Crest edits as the app makes them (docs/model.md §19): a peak, named by its emitter and its key
// in the stream, moved, raised or widened at a frame, easing in and out over a blend. Pure
// functions on Params: they never change the Params they are given, and the app only applies what
// they return. How an edit shapes the peaks is the core's.
import type { CrestEdit, Params } from '../core/billow';

/**
 * The limits the core checks an edit against (core-rs/src/crest_edit.rs), kept here so that these
 * functions need no core; a test holds them equal to the core's `paramLimits().crestEdits`.
 */
export const CREST_EDIT_LIMITS = {
  maxEdits: 256,
  maxBlend: 1000,
  maxOffset: 2,
  maxHeight: 0.5,
  maxWeight: 3,
} as const;

/** The blend (frames) a new edit eases in and out over, until the panel says otherwise. */
export const DEFAULT_CREST_EDIT_BLEND = 12;

/** A peak as a crest edit names it: its emitter's index and its key in that emitter's stream. */
export interface PeakRef {
  emitter: number;
  peak: number;
}

/** Which peak an edit is for, and the frame it holds at. */
export interface CrestEditPlace extends PeakRef {
  frame: number;
}

/** What a gesture adds to a peak at a frame: a move in material space, a height, a weight. */
export interface CrestChange {
  offset?: readonly [number, number];
  height?: number;
  weight?: number;
}

/** The scene's crest edits (none when the field is absent). */
export function crestEditsOf(params: Params): readonly CrestEdit[] {
  return params.crestEdits ?? [];
}

/** `params` with these edits; the field left out when there are none, as the core writes it. */
export function withCrestEdits(params: Params, edits: readonly CrestEdit[]): Params {
  const next = structuredClone(params);
  if (edits.length === 0) delete next.crestEdits;
  else next.crestEdits = structuredClone(edits) as CrestEdit[];
  return next;
}

/** The index of the edit of this peak at this frame, or -1. */
export function findCrestEdit(params: Params, place: CrestEditPlace): number {
  return crestEditsOf(params).findIndex((e) => e.emitter === place.emitter && e.peak === place.peak && e.frame === place.frame);
}

/**
 * `params` with `change` added to the edit of this peak at this frame, made (with `blend`) when
 * there is none; each amount clamped to the core's limits. Refused when a new edit would pass the
 * most a scene may hold.
 */
export function addCrestChange(
  params: Params,
  place: CrestEditPlace,
  change: CrestChange,
  blend: number,
): { params: Params; index: number } | { refused: string } {
  return changeCrestEdit(params, place, blend, (edit) => {
    const { maxOffset, maxHeight, maxWeight } = CREST_EDIT_LIMITS;
    if (change.offset) {
      edit.offset = [clamp(edit.offset[0] + change.offset[0], maxOffset), clamp(edit.offset[1] + change.offset[1], maxOffset)];
    }
    if (change.height !== undefined) edit.height = clamp(edit.height + change.height, maxHeight);
    if (change.weight !== undefined) edit.weight = clamp(edit.weight + change.weight, maxWeight);
  });
}

/** An edit's amounts as the panel states them: each one given replaces the edit's own. */
export interface CrestEditValues {
  blend?: number;
  offset?: readonly [number, number];
  height?: number;
  weight?: number;
}

/**
 * `params` with the edit of this peak at this frame holding `values` (made, with `blend`, when
 * there is none), each clamped to the core's limits; refused as addCrestChange refuses.
 */
export function setCrestEditValues(
  params: Params,
  place: CrestEditPlace,
  values: CrestEditValues,
  blend: number,
): { params: Params; index: number } | { refused: string } {
  return changeCrestEdit(params, place, blend, (edit) => {
    const { maxOffset, maxHeight, maxWeight } = CREST_EDIT_LIMITS;
    if (values.blend !== undefined) edit.blend = clampBlend(values.blend);
    if (values.offset) edit.offset = [clamp(values.offset[0], maxOffset), clamp(values.offset[1], maxOffset)];
    if (values.height !== undefined) edit.height = clamp(values.height, maxHeight);
    if (values.weight !== undefined) edit.weight = clamp(values.weight, maxWeight);
  });
}

/**
 * `params` with `change` made to a copy of the edit of this peak at this frame, made (with
 * `blend`, no move, no height, no weight) when there is none; refused when a new edit would pass
 * the most a scene may hold.
 */
function changeCrestEdit(
  params: Params,
  place: CrestEditPlace,
  blend: number,
  change: (edit: CrestEdit) => void,
): { params: Params; index: number } | { refused: string } {
  const edits = crestEditsOf(params).map((e) => structuredClone(e));
  let index = findCrestEdit(params, place);
  if (index < 0) {
    if (edits.length >= CREST_EDIT_LIMITS.maxEdits) {
      return { refused: `A scene has at most ${CREST_EDIT_LIMITS.maxEdits} crest edits; delete one to edit another peak.` };
    }
    edits.push({ ...place, blend: clampBlend(blend), offset: [0, 0], height: 0, weight: 0 });
    index = edits.length - 1;
  }
  change(edits[index]);
  return { params: withCrestEdits(params, edits), index };
}

/** The height to add so that a peak of this life rises by `rise` (the core scales an edit's height by life). */
export function heightForRise(rise: number, life: number): number {
  return life > 1e-3 ? rise / life : 0;
}

/** `params` with edit `index`'s blend set (clamped to 1..the core's most). */
export function setCrestEditBlend(params: Params, index: number, blend: number): Params {
  const edits = crestEditsOf(params).map((e, i) => (i === index ? { ...e, blend: clampBlend(blend) } : e));
  return withCrestEdits(params, edits);
}

/** `params` without edit `index`. */
export function removeCrestEdit(params: Params, index: number): Params {
  return withCrestEdits(
    params,
    crestEditsOf(params).filter((_, i) => i !== index),
  );
}

/** The edits once emitter `index` is removed: its own go, those of later emitters follow them down. */
export function crestEditsWithoutEmitter(edits: readonly CrestEdit[], index: number): CrestEdit[] {
  return edits.flatMap((e) => {
    if (e.emitter < index) return [structuredClone(e)];
    if (e.emitter === index) return [];
    return [{ ...structuredClone(e), emitter: e.emitter - 1 }];
  });
}

/**
 * Whether an edit acts at timeline frame `frame`: 'full' at its own frame, 'blend' within its blend
 * either side (round the loop when `loopFrames` > 0), undefined elsewhere. How much it holds inside
 * the blend is the core's.
 */
export function crestEditActs(edit: CrestEdit, frame: number, loopFrames: number): 'full' | 'blend' | undefined {
  const distance = frameDistance(frame, edit.frame, loopFrames);
  if (distance === 0) return 'full';
  return distance < edit.blend ? 'blend' : undefined;
}

/**
 * The frame of this peak's edit nearest to `frame` whose blend reaches it (its own frame included),
 * or undefined.
 */
export function nearestActingEdit(params: Params, peak: PeakRef, frame: number, loopFrames: number): number | undefined {
  let best: { frame: number; distance: number } | undefined;
  for (const e of crestEditsOf(params)) {
    if (e.emitter !== peak.emitter || e.peak !== peak.peak || crestEditActs(e, frame, loopFrames) === undefined) continue;
    const distance = frameDistance(frame, e.frame, loopFrames);
    if (!best || distance < best.distance) best = { frame: e.frame, distance };
  }
  return best?.frame;
}

/** How an edit is named to the user: "frame 120 (emitter 1, peak 37)", emitters counted from 1. */
export function crestEditName(edit: CrestEditPlace): string {
  return `frame ${edit.frame} (emitter ${edit.emitter + 1}, peak ${edit.peak})`;
}

/** The timeline mark's tooltip: "Frame 120: crest edit, emitter 1 peak 37 (blend 12)". */
export function crestEditTitle(edit: CrestEdit): string {
  return `Frame ${edit.frame}: crest edit, emitter ${edit.emitter + 1} peak ${edit.peak} (blend ${edit.blend})`;
}

/** The notice for edits whose peak is not alive at their frame (the core's missingCrestEdits). */
export function missingCrestEditsNotice(params: Params, missing: ArrayLike<number>): string | undefined {
  const edits = crestEditsOf(params);
  const names = Array.from(missing, (i) => edits[i])
    .filter((e) => e !== undefined)
    .map((e) => `crest edit at ${crestEditName(e)}`);
  if (names.length === 0) return undefined;
  const verb = names.length === 1 ? 'edits nothing: its peak is' : 'edit nothing: their peaks are';
  return `${names.join(', ')} ${verb} not alive at that frame under these parameters`;
}

/** Frames between `a` and `b`, the shorter way round a loop of `loopFrames` (0: no loop). */
function frameDistance(a: number, b: number, loopFrames: number): number {
  const distance = Math.abs(a - b);
  return loopFrames > 0 ? Math.min(distance, loopFrames - distance) : distance;
}

/** Amounts are kept to this many decimals of a metre (a micrometre): exact enough, short in a link. */
const AMOUNT_DECIMALS = 6;

/** `x` within ±`limit`, to AMOUNT_DECIMALS; a value that is not a number counts as none (0). */
function clamp(x: number, limit: number): number {
  if (!Number.isFinite(x)) return 0;
  const scale = 10 ** AMOUNT_DECIMALS;
  // Dividing by the integer scale gives the double nearest the decimal, and no "-0".
  return Math.round(Math.min(limit, Math.max(-limit, x)) * scale) / scale + 0;
}

function clampBlend(blend: number): number {
  return Math.min(CREST_EDIT_LIMITS.maxBlend, Math.max(1, Math.round(Number.isFinite(blend) ? blend : DEFAULT_CREST_EDIT_BLEND)));
}
