// One value from a link, checked against the kind of value its default is and the core's limits
// for it. Every reader of links (the v1 format, the legacy JSON recipe) uses these checks, so a
// value means the same whichever way it was written.
import type { ParamLimits } from '../core/billow';
import { isPlainObject } from '../core/plain-object';
import { formatF32, parseDecimal } from './format-number';
import { describe, percentDecode, quote } from './link-notice';
import { readLinkJson } from './read-link-json';

/** Longest string value accepted from a link (the only strings are choices like `profile`). */
const MAX_STRING_LENGTH = 64;

export type ValueResult = { ok: true; value: unknown } | { ok: false; error: string };

/** Turns a link token into the kind of value `def` is (number, flag, text, number list, JSON). */
export function tokenToValue(raw: string, def: unknown): ValueResult {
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
    const json = readLinkJson(text.slice(1));
    return json.ok ? { ok: true, value: json.value } : { ok: false, error: `${quote(text)} ${json.problem}` };
  }
  return { ok: false, error: `${quote(text)} is not readable` };
}

/**
 * Checks a value against the shape of its default and the core's range or choices for it.
 * `limitKey` is the field's key in `limits` (`emitters[].spacing` for `emitters[1].spacing`).
 */
export function checkValue(value: unknown, def: unknown, limitKey: string, limits: ParamLimits | undefined): ValueResult {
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
    const options = limits?.choices[limitKey]?.options;
    if (options && !options.includes(value as never)) return { ok: false, error: `${quote(value)} is not one of ${options.join(', ')}` };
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
  return sameShape(value, def)
    ? { ok: true, value: structuredClone(value) }
    : { ok: false, error: `${describe(value)} does not have the expected form` };
}

function sameShape(value: unknown, def: unknown): boolean {
  if (Array.isArray(def)) return Array.isArray(value) && value.every((x) => def.length === 0 || sameShape(x, def[0]));
  if (isPlainObject(def)) {
    return isPlainObject(value) && Object.keys(value).every((k) => Object.hasOwn(def, k) && sameShape(value[k], def[k]));
  }
  return typeof value === typeof def && (typeof value !== 'number' || Number.isFinite(value));
}
