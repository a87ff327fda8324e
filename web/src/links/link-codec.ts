// Share links: every parameter of an animation in the URL's hash, readable and exact.
//
//   #v=1&seed=1&fps=30&preroll=240&…&pin=0.3&…&e=o:0.38,1.2;d:0,-1;s:0.006;sp:0.32;h:0.035,0.06;w:0.2,0.3;j:0.04&e=…
//
// - `v=1` is the format version. Top-level fields use short keys (KEYS); fields this table does not
//   know (added by a later core) use their own camelCase name, and full names are accepted for all.
// - Each `e=` is one emitter, in order: `key:value` parts separated by `;` (EMITTER_KEYS).
// - Numbers are the shortest decimals that give the core the same f32 (format-number.ts), pairs and
//   points are `a,b`, booleans `1`/`0`, strings percent-encoded. Every field is written, defaults
//   included, so a link keeps its meaning when a later version changes a default.
// - The legacy `#p=<base64url JSON>` form (the export's first recipe format) is read too.
//
// Decoding never throws and never trusts the text: anything unreadable, out of range or unknown
// becomes a notice naming the field, and that field (only) takes its default. The result is checked
// with the core's validation when a `validate` function is given, and fields it names are reset in
// turn. Pure functions: no DOM, no wasm of their own, so they run in Node tests and the bake CLI.
import type { ParamLimits, Params } from '../core/billow';
import { formatF32, parseDecimal } from './format-number';

/** The link format this code writes. */
export const LINK_VERSION = 1;

/** The most emitters a scene may have (the core's `MAX_EMITTERS`, billow_core::params). */
export const MAX_EMITTERS = 8;

/** Longer hashes are not links this app wrote: refuse them outright rather than parse megabytes. */
export const MAX_HASH_LENGTH = 16_384;

/** Longest string value accepted from a link (the only strings are enumerations like `profile`). */
const MAX_STRING_LENGTH = 64;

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
  emitters: 'e',
};

/**
 * Fields added after links of version 1 were first written, with the value that gives the
 * animation those links described. This app writes every field, so a version-1 link without one
 * of these was written before it existed and keeps its meaning with this value, not the default.
 */
const ADDED_LATER: Record<string, unknown> = {
  timeSmoothing: 0,
};

const EMITTER_KEYS: Record<string, string> = {
  origin: 'o',
  direction: 'd',
  step: 's',
  spacing: 'sp',
  height: 'h',
  weight: 'w',
  jitter: 'j',
};

/** A field of a link that could not be used; `field` is its Params path, e.g. `emitters[1].step`. */
export interface LinkNotice {
  field: string;
  message: string;
}

export interface DecodedLink {
  /** Complete parameters: the link's readable values, defaults for everything else. */
  params: Params;
  /** One per field that was rejected (or a whole link that was not one). */
  notices: LinkNotice[];
  /** What the hash held: nothing, a version-1 link, or the legacy `p=` JSON recipe. */
  format: 'empty' | 'v1' | 'json' | 'unknown';
}

export interface DecodeLinkOptions {
  /** The core's defaults (`defaultParams()`): the fields that exist and their fallback values. */
  defaults: Params;
  /** The core's ranges (`paramLimits()`); without them only the syntax is checked. */
  limits?: ParamLimits;
  /** The core's validation (`validateParams`), for the rules no single field shows (min ≤ max…). */
  validate?: (params: Params) => string | undefined;
}

// --- encoding -------------------------------------------------------------------------------------

/** The hash (without `#`) that reproduces `params`. */
export function encodeLink(params: Params): string {
  const parts = [`v=${LINK_VERSION}`];
  for (const name of orderedKeys(params)) {
    const value = params[name];
    if (value === undefined) continue;
    const key = KEYS[name] ?? name;
    if (name === 'emitters') {
      for (const emitter of params.emitters) parts.push(`${key}=${encodeEmitter(emitter as unknown as Record<string, unknown>)}`);
    } else {
      parts.push(`${key}=${encodeValue(value)}`);
    }
  }
  return parts.join('&');
}

/** A full link to `base` (any URL; its hash is replaced). */
export function linkTo(base: string, params: Params): string {
  return `${base.replace(/#.*$/, '')}#${encodeLink(params)}`;
}

function orderedKeys(params: Params): string[] {
  const known = Object.keys(KEYS).filter((k) => k in params && k !== 'emitters');
  const others = Object.keys(params)
    .filter((k) => !(k in KEYS))
    .sort();
  return [...known, ...others, ...('emitters' in params ? ['emitters'] : [])];
}

function encodeEmitter(emitter: Record<string, unknown>): string {
  const names = [...Object.keys(EMITTER_KEYS).filter((k) => k in emitter), ...Object.keys(emitter).filter((k) => !(k in EMITTER_KEYS)).sort()];
  return names.map((name) => `${EMITTER_KEYS[name] ?? name}:${encodeValue(emitter[name])}`).join(';');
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

/** Reads a hash (with or without `#`). Never throws; see {@link DecodedLink}. */
export function decodeLink(hash: string, options: DecodeLinkOptions): DecodedLink {
  const text = hash.replace(/^#/, '');
  const notices: LinkNotice[] = [];
  const defaults = options.defaults;
  if (text === '') return { params: structuredClone(defaults), notices, format: 'empty' };
  if (text.length > MAX_HASH_LENGTH) {
    notices.push({ field: 'link', message: `is ${text.length} characters long, more than any Billow link; opened the default scene` });
    return { params: structuredClone(defaults), notices, format: 'unknown' };
  }

  const entries = splitEntries(text);
  const has = (key: string): boolean => entries.some((e) => e.key === key);
  let params: Params;
  let format: DecodedLink['format'];
  if (has('v')) {
    format = 'v1';
    params = readVersion1(entries, options, notices);
  } else if (has('p')) {
    format = 'json';
    params = readJsonRecipe(entries.find((e) => e.key === 'p')?.raw ?? '', options, notices);
  } else {
    notices.push({ field: 'link', message: `${quote(text)} is not a Billow link (expected #v=${LINK_VERSION}&…); opened the default scene` });
    return { params: structuredClone(defaults), notices, format: 'unknown' };
  }
  return { params: checkWithCore(params, options, notices), notices, format };
}

interface Entry {
  key: string;
  raw: string;
}

function splitEntries(text: string): Entry[] {
  const out: Entry[] = [];
  for (const part of text.split('&')) {
    if (part === '') continue;
    const eq = part.indexOf('=');
    const rawKey = eq < 0 ? part : part.slice(0, eq);
    out.push({ key: percentDecode(rawKey) ?? rawKey, raw: eq < 0 ? '' : part.slice(eq + 1) });
  }
  return out;
}

function readVersion1(entries: Entry[], options: DecodeLinkOptions, notices: LinkNotice[]): Params {
  const defaults = options.defaults;
  const params = structuredClone(defaults);
  const byKey = new Map<string, string>();
  for (const [name, key] of Object.entries(KEYS)) {
    byKey.set(key, name);
    byKey.set(name, name);
  }
  for (const name of Object.keys(defaults)) if (!byKey.has(name)) byKey.set(name, name);

  const seen = new Set<string>();
  const emitterTokens: string[] = [];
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
    if (name === undefined || !(name in defaults)) {
      notices.push({ field: key, message: 'is not a parameter of this version of Billow; ignored' });
      continue;
    }
    if (name === 'emitters') {
      emitterTokens.push(raw);
      continue;
    }
    if (seen.has(name)) {
      notices.push({ field: name, message: 'appears twice in the link; used the first' });
      continue;
    }
    seen.add(name);
    const value = tokenToValue(raw, defaults[name]);
    const checked = value.ok ? checkValue(value.value, defaults[name], name, options.limits) : value;
    if (checked.ok) params[name] = checked.value;
    else notices.push({ field: name, message: `${checked.error}; used the default` });
  }

  keepOlderMeaning(params, defaults, seen);

  if (emitterTokens.length > 0) {
    let tokens = emitterTokens;
    if (tokens.length > MAX_EMITTERS) {
      notices.push({ field: 'emitters', message: `${tokens.length} in the link, at most ${MAX_EMITTERS} are allowed; kept the first ${MAX_EMITTERS}` });
      tokens = tokens.slice(0, MAX_EMITTERS);
    }
    params.emitters = tokens.map((token, i) => readEmitter(token, i, options, notices));
  }
  return params;
}

function readEmitter(token: string, index: number, options: DecodeLinkOptions, notices: LinkNotice[]): Params['emitters'][number] {
  const base = defaultEmitter(options.defaults, index);
  const emitter = structuredClone(base) as unknown as Record<string, unknown>;
  const defaults = base as unknown as Record<string, unknown>;
  const byKey = new Map<string, string>();
  for (const [name, key] of Object.entries(EMITTER_KEYS)) {
    byKey.set(key, name);
    byKey.set(name, name);
  }
  for (const name of Object.keys(defaults)) if (!byKey.has(name)) byKey.set(name, name);
  const seen = new Set<string>();
  for (const part of token.split(';')) {
    if (part === '') continue;
    const colon = part.indexOf(':');
    const key = colon < 0 ? part : part.slice(0, colon);
    const raw = colon < 0 ? '' : part.slice(colon + 1);
    const name = byKey.get(percentDecode(key) ?? key);
    const path = `emitters[${index}]`;
    if (name === undefined || !(name in defaults)) {
      notices.push({ field: path, message: `${quote(percentDecode(key) ?? key)} is not a part of an emitter; ignored` });
      continue;
    }
    const field = `${path}.${name}`;
    if (seen.has(name)) {
      notices.push({ field, message: 'appears twice in the emitter; used the first' });
      continue;
    }
    seen.add(name);
    const value = tokenToValue(raw, defaults[name]);
    const checked = value.ok ? checkValue(value.value, defaults[name], field, options.limits, `emitters[].${name}`) : value;
    if (checked.ok) emitter[name] = checked.value;
    else notices.push({ field, message: `${checked.error}; used the default` });
  }
  return emitter as unknown as Params['emitters'][number];
}

/** The default for emitter `index`: the default scene's emitter there, or its last one. */
function defaultEmitter(defaults: Params, index: number): Params['emitters'][number] {
  const list = defaults.emitters;
  return list[Math.min(index, list.length - 1)];
}

function readJsonRecipe(raw: string, options: DecodeLinkOptions, notices: LinkNotice[]): Params {
  const defaults = options.defaults;
  const params = structuredClone(defaults);
  const json = decodeBase64UrlText(raw);
  let value: unknown;
  try {
    value = json === undefined ? undefined : JSON.parse(json);
  } catch {
    value = undefined;
  }
  if (!isPlainObject(value)) {
    notices.push({ field: 'p', message: 'does not hold a readable parameters object (was the link cut short?); opened the default scene' });
    return params;
  }
  for (const [name, v] of Object.entries(value)) {
    if (!(name in defaults)) {
      notices.push({ field: name, message: 'is not a parameter of this version of Billow; ignored' });
      continue;
    }
    if (name === 'emitters') {
      if (!Array.isArray(v) || v.length === 0) {
        notices.push({ field: 'emitters', message: 'is not a list of emitters; used the default' });
        continue;
      }
      if (v.length > MAX_EMITTERS) notices.push({ field: 'emitters', message: `${v.length} in the link, at most ${MAX_EMITTERS} are allowed; kept the first ${MAX_EMITTERS}` });
      params.emitters = v.slice(0, MAX_EMITTERS).map((item: unknown, i) => {
        const base = defaultEmitter(defaults, i) as unknown as Record<string, unknown>;
        const emitter = structuredClone(base);
        if (!isPlainObject(item)) {
          notices.push({ field: `emitters[${i}]`, message: 'is not an emitter; used the default' });
          return emitter as unknown as Params['emitters'][number];
        }
        for (const [k, x] of Object.entries(item)) {
          const field = `emitters[${i}].${k}`;
          if (!(k in base)) {
            notices.push({ field, message: 'is not a part of an emitter; ignored' });
            continue;
          }
          const checked = checkValue(x, base[k], field, options.limits, `emitters[].${k}`);
          if (checked.ok) emitter[k] = checked.value;
          else notices.push({ field, message: `${checked.error}; used the default` });
        }
        return emitter as unknown as Params['emitters'][number];
      });
      continue;
    }
    const checked = checkValue(v, defaults[name], name, options.limits);
    if (checked.ok) params[name] = checked.value;
    else notices.push({ field: name, message: `${checked.error}; used the default` });
  }
  keepOlderMeaning(params, defaults, new Set(Object.keys(value)));
  return params;
}

/** Sets the {@link ADDED_LATER} fields a link or recipe did not hold to their earlier behaviour. */
function keepOlderMeaning(params: Params, defaults: Params, present: Set<string>): void {
  for (const [name, before] of Object.entries(ADDED_LATER)) {
    if (name in defaults && !present.has(name)) params[name] = before;
  }
}

type Result = { ok: true; value: unknown } | { ok: false; error: string };

/** Turns a link token into the kind of value `def` is (number, flag, text, number list, JSON). */
function tokenToValue(raw: string, def: unknown): Result {
  const text = percentDecode(raw);
  if (text === undefined) return { ok: false, error: `${quote(raw)} is not valid percent-encoding` };
  if (typeof def === 'number') {
    const x = parseDecimal(text);
    return x === undefined ? { ok: false, error: `${quote(text)} is not a number` } : { ok: true, value: x };
  }
  if (typeof def === 'boolean') {
    if (text === '1' || text === 'true') return { ok: true, value: true };
    if (text === '0' || text === 'false') return { ok: true, value: false };
    return { ok: false, error: `${quote(text)} is not 1 or 0` };
  }
  if (typeof def === 'string') return { ok: true, value: text };
  if (Array.isArray(def) && def.every((x) => typeof x === 'number')) {
    const items = text.split(',').map(parseDecimal);
    if (items.length !== def.length || items.some((x) => x === undefined)) {
      return { ok: false, error: `${quote(text)} is not ${def.length} numbers separated by commas` };
    }
    return { ok: true, value: items };
  }
  if (text.startsWith('~')) {
    try {
      return { ok: true, value: JSON.parse(text.slice(1)) as unknown };
    } catch {
      return { ok: false, error: `${quote(text)} is not readable` };
    }
  }
  return { ok: false, error: `${quote(text)} is not readable` };
}

/** Checks a value against the shape of its default and the core's range for it. */
function checkValue(value: unknown, def: unknown, field: string, limits: ParamLimits | undefined, limitKey = field): Result {
  const limit = limits?.fields[limitKey];
  const inRange = (x: number): string | undefined => {
    if (!limit) return undefined;
    // The core compares at f32 precision, so the limit itself (as typed) is accepted.
    if (Math.fround(x) < Math.fround(limit.min) || Math.fround(x) > Math.fround(limit.max)) {
      return `${formatF32(x)} is outside [${limit.min}, ${limit.max}]`;
    }
    return undefined;
  };
  if (typeof def === 'number') {
    if (typeof value !== 'number' || !Number.isFinite(value)) return { ok: false, error: `${describe(value)} is not a number` };
    const range = inRange(value);
    return range ? { ok: false, error: range } : { ok: true, value };
  }
  if (typeof def === 'boolean') {
    return typeof value === 'boolean' ? { ok: true, value } : { ok: false, error: `${describe(value)} is not true or false` };
  }
  if (typeof def === 'string') {
    if (typeof value !== 'string') return { ok: false, error: `${describe(value)} is not text` };
    if (value.length > MAX_STRING_LENGTH) return { ok: false, error: `${quote(value)} is too long` };
    const options = limit?.options;
    if (options && !options.includes(value)) return { ok: false, error: `${quote(value)} is not one of ${options.join(', ')}` };
    return { ok: true, value };
  }
  if (Array.isArray(def) && def.every((x) => typeof x === 'number')) {
    if (!Array.isArray(value) || value.length !== def.length || !value.every((x) => typeof x === 'number' && Number.isFinite(x))) {
      return { ok: false, error: `${describe(value)} is not ${def.length} numbers` };
    }
    for (const x of value as number[]) {
      const range = inRange(x);
      if (range) return { ok: false, error: range };
    }
    return { ok: true, value: [...(value as number[])] };
  }
  // Structures without a rule here (a later core's nested fields): the same JSON types as the default.
  return sameShape(value, def) ? { ok: true, value: structuredClone(value) } : { ok: false, error: `${describe(value)} does not have the expected form` };
}

function sameShape(value: unknown, def: unknown): boolean {
  if (Array.isArray(def)) return Array.isArray(value) && value.every((x) => def.length === 0 || sameShape(x, def[0]));
  if (isPlainObject(def)) return isPlainObject(value) && Object.keys(value).every((k) => k in def && sameShape(value[k], def[k]));
  return typeof value === typeof def && (typeof value !== 'number' || Number.isFinite(value));
}

// --- the core's own checks --------------------------------------------------------------------------

/**
 * Runs the core's validation and resets each field it names to its default, until it passes. A
 * message that names no field (or a reset that changes nothing) falls back to the default scene.
 */
function checkWithCore(params: Params, options: DecodeLinkOptions, notices: LinkNotice[]): Params {
  const validate = options.validate;
  if (!validate) return params;
  let current = params;
  // Each round resets one field, so a bound of "every field once" always ends.
  const rounds = 2 + countLeaves(current);
  for (let round = 0; round < rounds; round++) {
    const message = validate(current);
    if (message === undefined) return current;
    const repaired = fallBackOnError(current, message, options.defaults);
    notices.push(repaired.notice);
    if (!repaired.params) break;
    current = repaired.params;
  }
  if (validate(current) === undefined) return current;
  notices.push({ field: 'link', message: 'could not be repaired field by field; opened the default scene' });
  return structuredClone(options.defaults);
}

/**
 * For an error from the core (validation, or building the animation), the parameters with the field
 * it names reset to its default, and the notice to show. `params` is undefined when the message names
 * no field or the field already holds its default (nothing left to reset).
 */
export function fallBackOnError(params: Params, message: string, defaults: Params): { params: Params | undefined; notice: LinkNotice } {
  const field = fieldOfMessage(message);
  const problem = tidyMessage(message, field);
  if (field === undefined) return { params: undefined, notice: { field: 'parameters', message: problem } };
  const next = structuredClone(params);
  const changed = resetField(next, field, defaults);
  return { params: changed ? next : undefined, notice: { field: fieldName(field), message: `${problem}; used the default` } };
}

const FIELD_PATH = /^(?:parameters: )?([A-Za-z_]\w*(?:\[\d+\])*(?:\.[A-Za-z_]\w*(?:\[\d+\])*)*): /;

function fieldOfMessage(message: string): string | undefined {
  return FIELD_PATH.exec(message)?.[1];
}

/** `emitters[0].height[1]` → `emitters[0].height`: a pair is reset as a whole. */
function fieldName(path: string): string {
  return path.replace(/(\.[A-Za-z_]\w*)\[\d+\]$/, '$1');
}

function tidyMessage(message: string, field: string | undefined): string {
  let text = field === undefined ? message : message.replace(FIELD_PATH, '');
  text = text.replace(/ at line \d+ column \d+$/, '');
  if (/expected u32/.test(text)) text = `${text.replace(/, expected u32$/, '')} (must be a whole number ≥ 0)`;
  return text;
}

function resetField(params: Params, path: string, defaults: Params): boolean {
  const segments: (string | number)[] = [];
  for (const m of path.matchAll(/([A-Za-z_]\w*)|\[(\d+)\]/g)) segments.push(m[1] ?? Number(m[2]));
  let holder = params as unknown as Record<string | number, unknown>;
  let defHolder = defaults as unknown as Record<string | number, unknown>;
  for (let k = 0; k < segments.length; k++) {
    const key = segments[k];
    const value = holder[key];
    const def =
      holder === (params.emitters as unknown) && typeof key === 'number'
        ? defaultEmitter(defaults, key)
        : defHolder?.[key];
    const isPair = Array.isArray(value) && value.every((x) => typeof x === 'number');
    if (k === segments.length - 1 || isPair || !value || typeof value !== 'object' || def === undefined || typeof def !== 'object') {
      if (def === undefined) {
        if (!(key in holder)) return false;
        // A field the defaults do not have (cannot come from the decoder): drop it.
        delete holder[key];
        return true;
      }
      if (JSON.stringify(value) === JSON.stringify(def)) return false;
      holder[key] = structuredClone(def);
      return true;
    }
    holder = value as Record<string | number, unknown>;
    defHolder = def as Record<string | number, unknown>;
  }
  return false;
}

function countLeaves(value: unknown): number {
  if (Array.isArray(value)) return value.reduce((n: number, x) => n + countLeaves(x), 0) || 1;
  if (isPlainObject(value)) return Object.values(value).reduce((n: number, x) => n + countLeaves(x), 0);
  return 1;
}

// --- helpers --------------------------------------------------------------------------------------

function percentDecode(text: string): string | undefined {
  try {
    return decodeURIComponent(text);
  } catch {
    return undefined;
  }
}

function decodeBase64UrlText(text: string): string | undefined {
  if (!/^[A-Za-z0-9_-]*={0,2}$/.test(text)) return undefined;
  const b64 = text.replace(/=+$/, '').replace(/-/g, '+').replace(/_/g, '/');
  try {
    const binary = atob(b64 + '='.repeat((4 - (b64.length % 4)) % 4));
    return new TextDecoder('utf-8', { fatal: true }).decode(Uint8Array.from(binary, (c) => c.charCodeAt(0)));
  } catch {
    return undefined;
  }
}

function isPlainObject(value: unknown): value is Record<string, unknown> {
  return typeof value === 'object' && value !== null && !Array.isArray(value);
}

/** A short, quoted excerpt of untrusted text for a notice (always shown as text, never as HTML). */
function quote(text: string): string {
  // Control characters would garble the notice; the rest is shown as is.
  // eslint-disable-next-line no-control-regex
  const clean = text.replace(/[\u0000-\u001f\u007f]/g, '?');
  return `“${clean.length > 40 ? `${clean.slice(0, 39)}…` : clean}”`;
}

function describe(value: unknown): string {
  if (typeof value === 'string') return quote(value);
  let json: string | undefined;
  try {
    json = JSON.stringify(value);
  } catch {
    json = undefined;
  }
  return quote(json ?? String(value));
}

/** A notice as one line of text for the user. */
export function formatNotice(notice: LinkNotice): string {
  return `${notice.field}: ${notice.message}`;
}
