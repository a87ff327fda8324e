// Version 1 of the share link: every parameter of an animation in the URL's hash, readable and exact.
//
//   #v=1&seed=1&fps=30&preroll=240&…&pin=0.3&…&e=o:0.38,1.2;d:0,-1;s:0.006;sp:0.32;h:0.035,0.06;w:0.2,0.3;j:0.04&e=…
//
// - `v=1` is the format version. Top-level fields use short keys (KEYS); fields this table does not
//   know (added by a later core) use their own camelCase name, and full names are accepted for all.
// - Each `e=` is one emitter, in order: `key:value` parts separated by `;` (EMITTER_KEYS).
// - Each `k=` is one track of keys, after the emitters: `field@frame:value:ease;…` with the field
//   in the short names above (`fill`, `e0.s`), written only when a field is keyed (link-tracks.ts).
// - Each `c=` is one crest edit, after the tracks: `emitter.peak@frame:du,dv:height:weight:blend`,
//   written only when a peak is edited (link-crest-edits.ts).
// - `cape=`, `avatar=` and their `…Mesh=`/`…Name=` name imported files by SHA-256 (link-imports.ts),
//   written last and only when an import is in use.
// - Numbers are the shortest decimals that give the core the same f32 (format-number.ts), pairs and
//   points are `a,b`, booleans `1`/`0`, strings percent-encoded. Every field is written, defaults
//   included, so a link keeps its meaning when a later version changes a default.
import type { EmitterParams, ParamLimits, Params } from '../core/billow';
import { checkValue, tokenToValue } from './field-value';
import { formatF32 } from './format-number';
import { encodeImports } from './link-imports';
import { encodeTrack, readTracks } from './link-tracks';
import { encodeCrestEdit, readCrestEdits } from './link-crest-edits';
import { crestEditsOf, withCrestEdits } from '../editor/crest-edits';
import type { TrackNames } from './link-tracks';
import type { LinkImports } from './link-imports';
import { currentEmitterField, defaultEmitter, keepOlderMeaning, keptEmitters } from './link-defaults';
import { percentDecode, quote } from './link-notice';
import type { LinkNotice } from './link-notice';

/** The link format this code writes. */
export const LINK_VERSION = 1;

/** Short link keys of version 1, in the order links are written. Changing one needs a new version. */
const KEYS: Record<string, string> = {
  seed: 'seed',
  frameRate: 'fps',
  prerollFrames: 'preroll',
  loopFrames: 'loop',
  resolution: 'res',
  profile: 'profile',
  collision: 'collide',
  pinRadius: 'pin',
  freeEdgeDistance: 'edge',
  freeEdgeStrength: 'edgeGain',
  gustStrength: 'gust',
  gustPeriod: 'gustPeriod',
  wander: 'wander',
  growIn: 'grow',
  decay: 'decay',
  flutter: 'flutter',
  flutterPeriod: 'flutterPeriod',
  timeSmoothing: 'timeSmooth',
  fill: 'fill',
  clip: 'clip',
  motionResponse: 'motion',
  emitters: 'e',
  tracks: 'k',
  crestEdits: 'c',
};

const EMITTER_KEYS: Record<string, string> = {
  origin: 'o',
  direction: 'd',
  speed: 's',
  spacing: 'sp',
  height: 'h',
  weight: 'w',
  jitter: 'j',
  ridge: 'r',
};

const TRACK_NAMES: TrackNames = { scene: KEYS, emitter: EMITTER_KEYS };

/** Fields written after all others, in this order: the tracks and crest edits name the emitters they key. */
const LAST_FIELDS = ['emitters', 'tracks', 'crestEdits'];

// --- encoding -------------------------------------------------------------------------------------

/**
 * The hash (without `#`) that reproduces `params`, with the imports in use (link-imports.ts) after
 * every parameter; without imports the link is the default cape's.
 */
export function encodeLink(params: Params, imports?: LinkImports): string {
  const fields = params as unknown as Record<string, unknown>;
  const parts = [`v=${LINK_VERSION}`];
  for (const name of orderedKeys(fields)) {
    const value = fields[name];
    if (value === undefined) continue;
    const key = Object.hasOwn(KEYS, name) ? KEYS[name] : name;
    if (name === 'emitters') {
      for (const emitter of params.emitters) parts.push(`${key}=${encodeEmitter(emitter)}`);
    } else if (name === 'tracks') {
      for (const track of params.tracks) parts.push(`${key}=${encodeTrack(track, TRACK_NAMES)}`);
    } else if (name === 'crestEdits') {
      for (const edit of crestEditsOf(params)) parts.push(`${key}=${encodeCrestEdit(edit)}`);
    } else {
      parts.push(`${key}=${encodeValue(value)}`);
    }
  }
  parts.push(...encodeImports(imports));
  return parts.join('&');
}

/** A full link to `base` (any URL; its hash is replaced). */
export function linkTo(base: string, params: Params, imports?: LinkImports): string {
  return `${base.replace(/#.*$/, '')}#${encodeLink(params, imports)}`;
}

function orderedKeys(params: Record<string, unknown>): string[] {
  const known = Object.keys(KEYS).filter((k) => Object.hasOwn(params, k) && !LAST_FIELDS.includes(k));
  const others = Object.keys(params)
    .filter((k) => !Object.hasOwn(KEYS, k))
    .sort();
  return [...known, ...others, ...LAST_FIELDS.filter((k) => Object.hasOwn(params, k))];
}

function encodeEmitter(emitter: Record<string, unknown>): string {
  const names = [
    ...Object.keys(EMITTER_KEYS).filter((k) => Object.hasOwn(emitter, k)),
    ...Object.keys(emitter)
      .filter((k) => !Object.hasOwn(EMITTER_KEYS, k))
      .sort(),
  ];
  return names.map((name) => `${Object.hasOwn(EMITTER_KEYS, name) ? EMITTER_KEYS[name] : name}:${encodeValue(emitter[name])}`).join(';');
}

function encodeValue(value: unknown): string {
  if (typeof value === 'number') return formatF32(value);
  if (typeof value === 'boolean') return value ? '1' : '0';
  if (typeof value === 'string') return encodeURIComponent(value);
  if (Array.isArray(value) && value.every((x) => typeof x === 'number')) return value.map(formatF32).join(',');
  // A structure this version has no short form for (a later core's nested field): JSON, encoded.
  return `~${encodeURIComponent(JSON.stringify(value))}`;
}

// --- decoding -------------------------------------------------------------------------------------

/** One `key=value` of a hash, the key percent-decoded, the value as written. */
export interface Entry {
  key: string;
  raw: string;
}

/** The `&`-separated entries of a hash (without `#`). */
export function splitEntries(text: string): Entry[] {
  const out: Entry[] = [];
  for (const part of text.split('&')) {
    if (part === '') continue;
    const eq = part.indexOf('=');
    const rawKey = eq < 0 ? part : part.slice(0, eq);
    out.push({ key: percentDecode(rawKey) ?? rawKey, raw: eq < 0 ? '' : part.slice(eq + 1) });
  }
  return out;
}

/**
 * The parameters of a version-1 link's entries: each readable field as written, the default for
 * every other one, with a notice for each field it did not take.
 */
export function readVersion1(entries: Entry[], defaults: Params, limits: ParamLimits | undefined, notices: LinkNotice[]): Params {
  const params = structuredClone(defaults);
  const fields = params as unknown as Record<string, unknown>;
  const defaultFields = defaults as unknown as Record<string, unknown>;
  const byKey = namesByKey(KEYS, defaults);

  const seen = new Set<string>();
  const emitterTokens: string[] = [];
  const trackTokens: string[] = [];
  const crestEditTokens: string[] = [];
  for (const { key, raw } of entries) {
    if (key === 'v') {
      if (seen.has('v')) continue;
      seen.add('v');
      if (raw !== String(LINK_VERSION)) {
        notices.push({
          field: 'v',
          message: `format version ${quote(percentDecode(raw) ?? raw)} is not one this app knows (it reads version ${LINK_VERSION}); read what it could`,
        });
      }
      continue;
    }
    const name = byKey.get(key);
    // Crest edits are the one field the defaults leave out (a scene has none until a peak is edited).
    if (name === 'crestEdits') {
      crestEditTokens.push(raw);
      continue;
    }
    if (name === undefined || !Object.hasOwn(defaults, name)) {
      notices.push({ field: key, message: 'is not a parameter of this version of Billow; ignored' });
      continue;
    }
    if (name === 'emitters') {
      emitterTokens.push(raw);
      continue;
    }
    if (name === 'tracks') {
      trackTokens.push(raw);
      continue;
    }
    if (seen.has(name)) {
      notices.push({ field: name, message: 'appears twice in the link; used the first' });
      continue;
    }
    seen.add(name);
    const value = tokenToValue(raw, defaultFields[name]);
    const checked = value.ok ? checkValue(value.value, defaultFields[name], name, limits) : value;
    if (checked.ok) fields[name] = checked.value;
    else notices.push({ field: name, message: `${checked.error}; used the default` });
  }

  keepOlderMeaning(params, defaults, seen);

  if (emitterTokens.length > 0) {
    params.emitters = keptEmitters(emitterTokens, limits, notices).map((token, i) => readEmitter(token, i, defaults, limits, notices));
  }
  if (Object.hasOwn(defaults, 'tracks')) params.tracks = readTracks(trackTokens, params, TRACK_NAMES, limits, notices);
  if (crestEditTokens.length > 0) return withCrestEdits(params, readCrestEdits(crestEditTokens, params, limits, notices));
  return params;
}

/** A link key (short or full) → the field's name: the short keys given, and every field's full name. */
function namesByKey(shortKeys: Record<string, string>, fields: object): Map<string, string> {
  const byKey = new Map<string, string>();
  for (const [name, key] of Object.entries(shortKeys)) {
    byKey.set(key, name);
    byKey.set(name, name);
  }
  for (const name of Object.keys(fields)) if (!byKey.has(name)) byKey.set(name, name);
  return byKey;
}

function readEmitter(
  token: string,
  index: number,
  defaults: Params,
  limits: ParamLimits | undefined,
  notices: LinkNotice[],
): EmitterParams {
  const base = defaultEmitter(defaults, index);
  const emitter = structuredClone(base) as unknown as Record<string, unknown>;
  const baseFields = base as unknown as Record<string, unknown>;
  const byKey = namesByKey(EMITTER_KEYS, base);
  const seen = new Set<string>();
  for (const part of token.split(';')) {
    if (part === '') continue;
    const colon = part.indexOf(':');
    const key = colon < 0 ? part : part.slice(0, colon);
    const raw = colon < 0 ? '' : part.slice(colon + 1);
    const name = byKey.get(currentEmitterField(percentDecode(key) ?? key));
    const path = `emitters[${index}]`;
    if (name === undefined || !Object.hasOwn(base, name)) {
      notices.push({ field: path, message: `${quote(percentDecode(key) ?? key)} is not a part of an emitter; ignored` });
      continue;
    }
    const field = `${path}.${name}`;
    if (seen.has(name)) {
      notices.push({ field, message: 'appears twice in the emitter; used the first' });
      continue;
    }
    seen.add(name);
    const value = tokenToValue(raw, baseFields[name]);
    const checked = value.ok ? checkValue(value.value, baseFields[name], `emitters[].${name}`, limits) : value;
    if (checked.ok) emitter[name] = checked.value;
    else notices.push({ field, message: `${checked.error}; used the default` });
  }
  return emitter as unknown as EmitterParams;
}
