// The keys of a version-1 link: one `k=` entry per track (link-v1.ts gives the names).
//
//   k=fill@0:0:s;60:1:c        k=e1.o@0:0.2,1.1:l;120:0.5,1.1:s
//
// - Before `@`, the keyed field in the link's short names: a scene field's key (`fill`, `gust`,
//   `wander`, `flutter`) or `e<emitter>.<emitter key>` (`e0.s`: emitters[0].speed, `e1.o`: origin).
// - After it, the keys in frame order, separated by `;`, each `frame:value:ease`: the frame a whole
//   number, the value one number or two separated by `,` (a pair or a point), the ease one letter,
//   `c` constant, `l` linear, `s` smooth.
// Reading is total: a track that does not read (an unknown field, a bad frame, value or ease, keys
// out of order, too many) is dropped with a notice naming it, and the rest of the link stands.
import type { Ease, Key, ParamLimits, Params, Track } from '../core/billow';
import { limitKeyOf, valueOf } from '../keys/track-edits';
import { checkValue } from './field-value';
import { formatF32, parseDecimal } from './format-number';
import { percentDecode, quote } from './link-notice';
import type { LinkNotice } from './link-notice';

const EASE_LETTERS: Record<Ease, string> = { constant: 'c', linear: 'l', smooth: 's' };

/** The link's short names for fields: a scene field's key, and an emitter field's key. */
export interface TrackNames {
  scene: Record<string, string>;
  emitter: Record<string, string>;
}

/** The field a notice about a track names, e.g. "keys of emitters[1].speed". */
export function trackNoticeField(field: string): string {
  return `keys of ${field}`;
}

/** One track as its `k=` entry's value. */
export function encodeTrack(track: Track, names: TrackNames): string {
  const keys = track.keys.map((k) => `${k.frame}:${k.value.map(formatF32).join(',')}:${EASE_LETTERS[k.ease]}`);
  return `${linkFieldName(track.field, names)}@${keys.join(';')}`;
}

function linkFieldName(field: string, names: TrackNames): string {
  const emitter = /^emitters\[(\d+)\]\.(\w+)$/.exec(field);
  if (emitter) return `e${emitter[1]}.${names.emitter[emitter[2]] ?? emitter[2]}`;
  return Object.hasOwn(names.scene, field) ? names.scene[field] : field;
}

/** A link's name for a field (short or full) → the core's spelling, e.g. `e1.s` → `emitters[1].speed`. */
function coreFieldName(name: string, names: TrackNames): string | undefined {
  const emitter = /^e(0|[1-9]\d?)\.(\w+)$/.exec(name);
  if (emitter) {
    const full = Object.keys(names.emitter).find((f) => names.emitter[f] === emitter[2] || f === emitter[2]);
    return full === undefined ? undefined : `emitters[${emitter[1]}].${full}`;
  }
  const full = Object.keys(names.scene).find((f) => names.scene[f] === name || f === name);
  return full ?? (/^\w+$/.test(name) ? name : undefined);
}

/**
 * The tracks of a link's `k=` entries over `params` (its emitters read already), each checked
 * against the core's keyable fields, key count, frame bound and the field's own limits. A track
 * that fails any check is dropped with a notice; so is a second track of the same field.
 */
export function readTracks(
  tokens: readonly string[],
  params: Params,
  names: TrackNames,
  limits: ParamLimits | undefined,
  notices: LinkNotice[],
): Track[] {
  const tracks: Track[] = [];
  for (const token of tokens) {
    const read = readTrack(token, params, names, limits);
    if ('problem' in read) {
      notices.push({
        field: read.field === undefined ? 'k' : trackNoticeField(read.field),
        message: `${read.problem}; dropped this track`,
      });
    } else if (tracks.some((t) => t.field === read.track.field)) {
      notices.push({ field: trackNoticeField(read.track.field), message: 'appears twice in the link; used the first' });
    } else {
      tracks.push(read.track);
    }
  }
  return tracks;
}

function readTrack(
  token: string,
  params: Params,
  names: TrackNames,
  limits: ParamLimits | undefined,
): { track: Track } | { field?: string; problem: string } {
  const text = percentDecode(token);
  if (text === undefined) return { problem: `${quote(token)} is not valid percent-encoding` };
  const at = text.indexOf('@');
  if (at < 0) return { problem: `${quote(text)} is not field@keys` };
  const name = text.slice(0, at);
  const field = coreFieldName(name, names);
  if (field === undefined || (limits && !limits.keyable.includes(limitKeyOf(field)))) {
    return { problem: `${quote(name)} is not a field that can be keyed` };
  }
  const emitter = /^emitters\[(\d+)\]\./.exec(field);
  if (emitter && Number(emitter[1]) >= params.emitters.length) {
    return { field, problem: `keys emitter ${Number(emitter[1]) + 1}, but the link has ${params.emitters.length}` };
  }
  if (!emitter && !Object.hasOwn(params, field)) return { problem: `${quote(name)} is not a field that can be keyed` };
  const parts = text.slice(at + 1).split(';');
  const maxKeys = limits?.maxKeys ?? Infinity;
  if (parts.length > maxKeys) return { field, problem: `${parts.length} keys, at most ${maxKeys} are allowed` };
  const def = valueOf(params, field);
  const keys: Key[] = [];
  for (const part of parts) {
    const key = readKey(part, def, field, limits);
    if ('problem' in key) return { field, problem: key.problem };
    const before = keys[keys.length - 1];
    if (before && key.frame <= before.frame) {
      return { field, problem: `frame ${key.frame} does not come after frame ${before.frame}; keys go in increasing frame order` };
    }
    keys.push(key);
  }
  return { track: { field, keys } };
}

function readKey(part: string, def: number[], field: string, limits: ParamLimits | undefined): Key | { problem: string } {
  const pieces = part.split(':');
  if (pieces.length !== 3) return { problem: `${quote(part)} is not frame:value:ease` };
  const [frameText, valueText, easeText] = pieces;
  const maxFrame = limits?.maxKeyFrame ?? Infinity;
  // Digits only: no sign, no fraction, no exponent; a short run, so no huge number is ever built.
  if (!/^\d{1,6}$/.test(frameText) || Number(frameText) > maxFrame) {
    return { problem: `frame ${quote(frameText)} is not a whole number from 0 to ${maxFrame}` };
  }
  const ease = (Object.keys(EASE_LETTERS) as Ease[]).find((e) => EASE_LETTERS[e] === easeText);
  if (ease === undefined) return { problem: `ease ${quote(easeText)} is not c, l or s` };
  const numbers = valueText.split(',').map(parseDecimal);
  if (numbers.length !== def.length || numbers.some((x) => x === undefined)) {
    return { problem: `value ${quote(valueText)} is not ${def.length === 1 ? 'a number' : `${def.length} numbers separated by commas`}` };
  }
  const value = numbers as number[];
  const checked = checkValue(def.length === 1 ? value[0] : value, def.length === 1 ? def[0] : def, limitKeyOf(field), limits);
  if (!checked.ok) return { problem: `value at frame ${frameText}: ${checked.error}` };
  return { frame: Number(frameText), value, ease };
}
