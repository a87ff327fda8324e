// Keys and tracks as the app edits them: pure functions from Params to new Params (they never change
// the Params they are given), like emitter-edits.ts. The core owns what a track means (its curve,
// docs/model.md §18, read through paramsAtFrame); this module only adds, moves and removes keys, and
// says what a key button or a timeline mark stands for. A track's `field` is the core's spelling:
// `fill`, `emitters[1].speed`.
import type { CoreError, Ease, Key, ParamLimits, Params, Track } from '../core/billow';
import { reasonOf } from '../core/billow';

/** A key button's state: the field has no track; it has one without a key here; it has a key here. */
export type KeyButtonState = 'unkeyed' | 'keyed' | 'on-key';

/** The ease a new key takes (the core's default). */
export const DEFAULT_EASE: Ease = 'smooth';

/** `emitters[1].speed` → `emitters[].speed`: the field's key in the core's limits and `keyable` list. */
export function limitKeyOf(field: string): string {
  return field.replace(/^emitters\[\d+\]\./, 'emitters[].');
}

/** The emitter a track's field belongs to, or undefined for a field of the scene. */
export function emitterOf(field: string): number | undefined {
  const match = /^emitters\[(\d+)\]\./.exec(field);
  return match ? Number(match[1]) : undefined;
}

/** A Params location (['emitters', 1, 'speed'], ['fill']) as a track's field, when it is keyable. */
export function trackFieldAt(path: readonly (string | number)[], limits: ParamLimits): string | undefined {
  const field = path.length === 3 && path[0] === 'emitters' ? `emitters[${path[1]}].${path[2]}` : path.length === 1 ? String(path[0]) : '';
  return limits.keyable.includes(limitKeyOf(field)) ? field : undefined;
}

/** What a user interface calls a track's field: "Fill", "Emitter 2 speed". */
export function fieldLabel(field: string, limits: ParamLimits): string {
  const label = limits.fields[limitKeyOf(field)]?.label ?? field;
  const emitter = emitterOf(field);
  return emitter === undefined ? label : `Emitter ${emitter + 1} ${label.toLowerCase()}`;
}

export function findTrack(params: Params, field: string): Track | undefined {
  return params.tracks.find((t) => t.field === field);
}

/** The key button's state for `field` at `frame`. */
export function keyButtonState(params: Params, field: string, frame: number): KeyButtonState {
  const track = findTrack(params, field);
  if (!track) return 'unkeyed';
  return track.keys.some((k) => k.frame === frame) ? 'on-key' : 'keyed';
}

/** What clicking the key button does, for its tooltip. */
export function keyButtonTitle(state: KeyButtonState, frame: number): string {
  switch (state) {
    case 'unkeyed':
      return `Key this field at frame ${frame}: it then changes over the shot`;
    case 'keyed':
      return `Add a key at frame ${frame} with the value shown`;
    case 'on-key':
      return `Remove the key at frame ${frame}`;
  }
}

/** A field's value in `params` as a key holds it: one number, or two for a pair or a point. */
export function valueOf(params: Params, field: string): number[] {
  const emitter = emitterOf(field);
  const name = field.slice(field.lastIndexOf('.') + 1);
  const holder = (emitter === undefined ? params : params.emitters[emitter]) as unknown as Record<string, unknown>;
  const value = holder[name];
  return Array.isArray(value) ? [...(value as number[])] : [value as number];
}

/** Sets a field's own (static) value in `params` (which it changes: callers pass a copy). */
function setValue(params: Params, field: string, value: readonly number[]): void {
  const emitter = emitterOf(field);
  const name = field.slice(field.lastIndexOf('.') + 1);
  const holder = (emitter === undefined ? params : params.emitters[emitter]) as unknown as Record<string, unknown>;
  holder[name] = Array.isArray(holder[name]) ? [...value] : value[0];
}

/**
 * The key button's click, where `shown` is `params` at `frame` (paramsAtFrame): an unkeyed field
 * gets a track with one key holding the value shown; a keyed one a key here with the value shown;
 * a key here is removed.
 */
export function toggleKey(params: Params, shown: Params, field: string, frame: number): Params {
  if (keyButtonState(params, field, frame) === 'on-key') return removeKey(params, field, frame);
  return setKey(params, field, frame, valueOf(shown, field));
}

/** Puts a key at `frame` holding `value`, or changes the value of the key there (its ease kept). */
export function setKey(params: Params, field: string, frame: number, value: readonly number[]): Params {
  const next = structuredClone(params);
  let track = findTrack(next, field);
  if (!track) {
    track = { field, keys: [] };
    next.tracks.push(track);
  }
  const at = track.keys.findIndex((k) => k.frame >= frame);
  const existing = at >= 0 && track.keys[at].frame === frame ? track.keys[at] : undefined;
  if (existing) existing.value = [...value];
  else track.keys.splice(at < 0 ? track.keys.length : at, 0, { frame, value: [...value], ease: DEFAULT_EASE });
  return next;
}

/**
 * Removes the key at `frame` from `field`'s track. Removing its last key removes the track, and the
 * field keeps the value that key gave it (the value it showed at every frame).
 */
export function removeKey(params: Params, field: string, frame: number): Params {
  const next = structuredClone(params);
  const index = next.tracks.findIndex((t) => t.field === field);
  if (index < 0) return next;
  const track = next.tracks[index];
  const key = track.keys.find((k) => k.frame === frame);
  if (!key) return next;
  if (track.keys.length === 1) {
    setValue(next, field, key.value);
    next.tracks.splice(index, 1);
  } else {
    track.keys = track.keys.filter((k) => k !== key);
  }
  return next;
}

/**
 * An edit made to the values shown at `frame` (`edited` is `shown` with some fields changed): a
 * changed field that is keyed gets a key here holding its new value (auto-key), any other changed
 * field takes the new value as its own. `base` is the parameters `shown` was read from.
 */
export function autoKey(base: Params, shown: Params, edited: Params, frame: number): Params {
  let next = structuredClone(base);
  const changed = (a: unknown, b: unknown): boolean => JSON.stringify(a) !== JSON.stringify(b);
  const apply = (field: string, holder: Record<string, unknown>, name: string, value: unknown): void => {
    if (findTrack(next, field)) next = setKey(next, field, frame, Array.isArray(value) ? (value as number[]) : [value as number]);
    else holder[name] = structuredClone(value);
  };
  const scene = edited as unknown as Record<string, unknown>;
  const sceneShown = shown as unknown as Record<string, unknown>;
  for (const name of Object.keys(scene)) {
    if (name === 'tracks' || name === 'emitters' || !changed(scene[name], sceneShown[name])) continue;
    apply(name, next, name, scene[name]);
  }
  const count = Math.min(edited.emitters.length, shown.emitters.length, next.emitters.length);
  for (let e = 0; e < count; e++) {
    const emitter = edited.emitters[e] as unknown as Record<string, unknown>;
    const emitterShown = shown.emitters[e] as unknown as Record<string, unknown>;
    for (const name of Object.keys(emitter)) {
      if (!changed(emitter[name], emitterShown[name])) continue;
      // setKey replaces `next`: find the emitter again each time.
      apply(`emitters[${e}].${name}`, next.emitters[e], name, emitter[name]);
    }
  }
  return next;
}

/** One timeline mark: a frame where at least one track has a key, those tracks' fields and their ease. */
export interface KeyMark {
  frame: number;
  fields: string[];
  /** The ease the keys here share; undefined when they differ. */
  ease: Ease | undefined;
}

/** The marks of every key frame, in frame order (a frame keyed by several tracks is one mark). */
export function keyMarks(params: Params): KeyMark[] {
  const byFrame = new Map<number, KeyMark>();
  for (const track of params.tracks) {
    for (const key of track.keys) {
      const mark = byFrame.get(key.frame);
      if (!mark) byFrame.set(key.frame, { frame: key.frame, fields: [track.field], ease: key.ease });
      else {
        mark.fields.push(track.field);
        if (mark.ease !== key.ease) mark.ease = undefined;
      }
    }
  }
  return [...byFrame.values()].sort((a, b) => a.frame - b.frame);
}

/** The keys at `frame`, one per track keyed there. */
function keysAt(params: Params, frame: number): Key[] {
  return params.tracks.flatMap((t) => t.keys.filter((k) => k.frame === frame));
}

/** Every key at `frame` runs to the next key with `ease`. */
export function setEaseAt(params: Params, frame: number, ease: Ease): Params {
  const next = structuredClone(params);
  for (const key of keysAt(next, frame)) key.ease = ease;
  return next;
}

/** Removes every key at `frame` (removeKey's rule for a track's last key). */
export function removeKeysAt(params: Params, frame: number): Params {
  let next = params;
  for (const track of params.tracks) if (track.keys.some((k) => k.frame === frame)) next = removeKey(next, track.field, frame);
  return next;
}

/**
 * Moves every key at `from` to `to`, or says why not: a track keyed at `from` already has a key at
 * `to` (`label` names a field for the message).
 */
export function moveKeysAt(
  params: Params,
  from: number,
  to: number,
  label: (field: string) => string,
): { params: Params } | { refused: string } {
  const moving = params.tracks.filter((t) => t.keys.some((k) => k.frame === from));
  const blocked = moving.filter((t) => from !== to && t.keys.some((k) => k.frame === to)).map((t) => label(t.field));
  if (blocked.length > 0)
    return { refused: `${blocked.join(', ')} already ${blocked.length > 1 ? 'have keys' : 'has a key'} at frame ${to}.` };
  const next = structuredClone(params);
  for (const track of next.tracks) {
    const key = track.keys.find((k) => k.frame === from);
    if (!key) continue;
    key.frame = to;
    track.keys.sort((a, b) => a.frame - b.frame);
  }
  return { params: next };
}

/**
 * The core's message for parameters it refused; one that blames a track (a key past a shorter
 * loop's end, a key value the field refuses) names the field as the panel does: "Fill keys: 100 is
 * past the loop's end (50)" rather than "tracks[0].keys[1].frame: …".
 */
export function describeRefusal(error: CoreError, params: Params, limits: ParamLimits): string {
  const index = Number(/^tracks\[(\d+)\]/.exec(error.field ?? '')?.[1]);
  const track = Number.isInteger(index) ? params.tracks[index] : undefined;
  return track ? `${fieldLabel(track.field, limits)} keys: ${reasonOf(error)}` : error.message;
}

/** The tracks once emitter `index` is removed: its own go, those of later emitters follow them down. */
export function tracksWithoutEmitter(tracks: readonly Track[], index: number): Track[] {
  return tracks.flatMap((track) => {
    const emitter = emitterOf(track.field);
    if (emitter === undefined || emitter < index) return [structuredClone(track)];
    if (emitter === index) return [];
    return [{ ...structuredClone(track), field: track.field.replace(/^emitters\[\d+\]/, `emitters[${emitter - 1}]`) }];
  });
}

/** The tracks with emitter `from`'s tracks copied to emitter `to` (a duplicate keeps its keys). */
export function tracksWithCopy(tracks: readonly Track[], from: number, to: number): Track[] {
  const copies = tracks
    .filter((t) => emitterOf(t.field) === from)
    .map((t) => ({ ...structuredClone(t), field: t.field.replace(/^emitters\[\d+\]/, `emitters[${to}]`) }));
  return [...structuredClone(tracks as Track[]), ...copies];
}

/** The tracks of emitters below `count` and of the scene: when the emitters are replaced by fewer. */
export function tracksOfEmitters(tracks: readonly Track[], count: number): Track[] {
  return tracks.filter((t) => (emitterOf(t.field) ?? -1) < count).map((t) => structuredClone(t));
}
