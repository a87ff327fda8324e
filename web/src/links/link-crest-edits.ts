// The crest edits of a version-1 link: one `c=` entry per edit (docs/model.md §19).
//
//   c=1.37@120:0.05,-0.02:0.01:0:12
//
// - Before `@`, the peak: its emitter (counted from 0, as in `k=` entries) and its key in the
//   emitter's stream, separated by `.`.
// - After it, `frame:du,dv:height:weight:blend`: the frame at which the edit holds in full (a whole
//   number), the move in material space (metres), what it adds to the peak's height and weight
//   (metres), and the frames it eases in and out over (a whole number from 1).
// Reading is total: an edit that does not read (a bad number, an amount past the core's limits, an
// emitter the link lacks, a frame past the loop, a second edit of the same peak at the same frame,
// one edit too many) is dropped with a notice naming it, and the rest of the link stands.
import type { CrestEdit, ParamLimits, Params } from '../core/billow';
import { CREST_EDIT_LIMITS } from '../editor/crest-edits';
import { formatF32, parseDecimal } from './format-number';
import { percentDecode, quote } from './link-notice';
import type { LinkNotice } from './link-notice';

/** The field a notice about an edit names, e.g. "crest edit 2". */
export function crestEditNoticeField(index: number): string {
  return `crest edit ${index + 1}`;
}

/** One edit as its `c=` entry's value. */
export function encodeCrestEdit(edit: CrestEdit): string {
  const amounts = [edit.offset.map(formatF32).join(','), formatF32(edit.height), formatF32(edit.weight)];
  return `${edit.emitter}.${edit.peak}@${edit.frame}:${amounts.join(':')}:${edit.blend}`;
}

/**
 * The edits of a link's `c=` entries over `params` (its emitters and loop read already), each
 * checked as the core checks it; an edit that fails is dropped with a notice.
 */
export function readCrestEdits(
  tokens: readonly string[],
  params: Params,
  limits: ParamLimits | undefined,
  notices: LinkNotice[],
): CrestEdit[] {
  const edits: CrestEdit[] = [];
  tokens.forEach((token, i) => {
    const read = readCrestEdit(token, params, limits);
    const field = crestEditNoticeField(i);
    if ('problem' in read) {
      notices.push({ field, message: `${read.problem}; dropped this edit` });
    } else if (edits.some((e) => e.emitter === read.emitter && e.peak === read.peak && e.frame === read.frame)) {
      notices.push({ field, message: 'edits a peak at a frame an earlier edit of the link does; used the first' });
    } else if (edits.length >= CREST_EDIT_LIMITS.maxEdits) {
      notices.push({ field, message: `past the ${CREST_EDIT_LIMITS.maxEdits} edits a scene may hold; dropped this edit` });
    } else {
      edits.push(read);
    }
  });
  return edits;
}

function readCrestEdit(token: string, params: Params, limits: ParamLimits | undefined): CrestEdit | { problem: string } {
  const text = percentDecode(token);
  if (text === undefined) return { problem: `${quote(token)} is not valid percent-encoding` };
  // Digits in short runs only: no sign but the key's, no fraction, so no huge number is ever built.
  const m = /^(\d{1,3})\.(-?\d{1,15})@(\d{1,6}):([^:]*):([^:]*):([^:]*):(\d{1,4})$/.exec(text);
  if (!m) return { problem: `${quote(text)} is not emitter.peak@frame:du,dv:height:weight:blend` };
  const [, emitterText, peakText, frameText, offsetText, heightText, weightText, blendText] = m;
  const emitter = Number(emitterText);
  if (emitter >= params.emitters.length) {
    return { problem: `edits a peak of emitter ${emitter + 1}, but the link has ${params.emitters.length}` };
  }
  const frame = Number(frameText);
  const last = params.loopFrames > 0 ? params.loopFrames : (limits?.maxKeyFrame ?? Infinity);
  if (frame > last) return { problem: `frame ${frame} is past the last frame an edit may take (${last})` };
  const blend = Number(blendText);
  if (blend < 1 || blend > CREST_EDIT_LIMITS.maxBlend) {
    return { problem: `blend ${blend} is not a whole number of frames from 1 to ${CREST_EDIT_LIMITS.maxBlend}` };
  }
  const offset = offsetText.split(',').map(parseDecimal);
  const height = parseDecimal(heightText);
  const weight = parseDecimal(weightText);
  const amounts: [string, number | undefined, number][] = [
    ['move', offset.length === 2 ? offset[0] : undefined, CREST_EDIT_LIMITS.maxOffset],
    ['move', offset.length === 2 ? offset[1] : undefined, CREST_EDIT_LIMITS.maxOffset],
    ['height', height, CREST_EDIT_LIMITS.maxHeight],
    ['weight', weight, CREST_EDIT_LIMITS.maxWeight],
  ];
  for (const [what, value, limit] of amounts) {
    if (value === undefined) return { problem: `its ${what} is not ${what === 'move' ? 'two numbers separated by a comma' : 'a number'}` };
    if (Math.abs(value) > limit) return { problem: `its ${what} ${value} is outside [-${limit}, ${limit}]` };
  }
  return {
    emitter,
    peak: Number(peakText),
    frame,
    blend,
    offset: [offset[0] as number, offset[1] as number],
    height: height as number,
    weight: weight as number,
  };
}
