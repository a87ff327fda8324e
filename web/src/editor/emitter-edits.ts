// Adding, duplicating and deleting emitters, as functions from (Params, selection) to new Params
// and a new selection. The panel's buttons and the keys call them through the app, which only
// applies the result; they never change the Params they are given.
import type { EmitterParams, Params } from '../core/billow';
import { tracksWithCopy, tracksWithoutEmitter } from '../keys/track-edits';
import { crestEditsOf, crestEditsWithoutEmitter, withCrestEdits } from './crest-edits';
import type { Bounds } from './view-transform';

/** How far (m) a new or duplicated emitter sits from another's origin, so both arrows can be grabbed. */
export const DUPLICATE_OFFSET = 0.1;

/** Origins closer than this (m) count as the same place when placing a new emitter. */
const SAME_PLACE = 0.05;

/** The new Params and which emitter is selected in them; or why the edit was refused. */
export type EmitterEdit = { params: Params; selected: number } | { refused: string };

/** Adds an emitter like `newEmitter` above the middle of the pattern, moved along until no other arrow starts there. */
export function addEmitter(
  params: Params,
  options: { newEmitter: EmitterParams; patternBounds: Bounds; maxEmitters: number },
): EmitterEdit {
  const { maxEmitters } = options;
  if (params.emitters.length >= maxEmitters) return { refused: tooMany(maxEmitters) };
  const next = structuredClone(params);
  const emitter = structuredClone(options.newEmitter);
  const [minU, , maxU] = options.patternBounds;
  let u = (minU + maxU) / 2;
  const taken = (x: number): boolean =>
    next.emitters.some((e) => Math.hypot(e.origin[0] - x, e.origin[1] - emitter.origin[1]) < SAME_PLACE);
  for (let i = 0; i < maxEmitters && taken(u); i++) u += DUPLICATE_OFFSET;
  emitter.origin = [roundMm(u), emitter.origin[1]];
  next.emitters.push(emitter);
  return { params: next, selected: next.emitters.length - 1 };
}

/**
 * Copies the selected emitter, DUPLICATE_OFFSET along u from it, with its keys, and selects the
 * copy. A keyed origin keeps the keys it copies: the copy's arrow sits where the original's does.
 */
export function duplicateEmitter(params: Params, selected: number, options: { maxEmitters: number }): EmitterEdit {
  if (params.emitters.length >= options.maxEmitters) return { refused: tooMany(options.maxEmitters) };
  const next = structuredClone(params);
  const source = next.emitters[Math.min(selected, next.emitters.length - 1)];
  const copy = structuredClone(source);
  copy.origin = [roundMm(source.origin[0] + DUPLICATE_OFFSET), source.origin[1]];
  next.emitters.push(copy);
  next.tracks = tracksWithCopy(next.tracks, next.emitters.indexOf(source), next.emitters.length - 1);
  return { params: next, selected: next.emitters.length - 1 };
}

/**
 * Deletes the selected emitter, with its tracks and crest edits (later emitters' follow them down),
 * and selects the one that took its place (or the new last one).
 */
export function deleteEmitter(params: Params, selected: number): EmitterEdit {
  if (params.emitters.length <= 1) return { refused: 'A scene needs at least one emitter, so the last one stays.' };
  const index = Math.min(selected, params.emitters.length - 1);
  const next = withCrestEdits(params, crestEditsWithoutEmitter(crestEditsOf(params), index));
  next.emitters.splice(index, 1);
  next.tracks = tracksWithoutEmitter(next.tracks, index);
  return { params: next, selected: Math.min(index, next.emitters.length - 1) };
}

function tooMany(maxEmitters: number): string {
  return `A scene has at most ${maxEmitters} emitters.`;
}

/** Metres to the millimetre, so a new emitter's origin reads cleanly in a link. */
function roundMm(x: number): number {
  return Math.round(x * 1000) / 1000;
}
