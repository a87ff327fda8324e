// Turns a Params object and the core's paramLimitsJson() into the list of controls the panel shows.
// Pure (no DOM), so the mapping is unit-tested; the panel only renders what this returns. Labels,
// units, ranges, choices and groups all come from the core. New fields the core adds later appear
// automatically: numbers with their limits, booleans, strings, nested objects and arrays of objects.
import type { FieldLimit, ParamLimits, Params } from '../core/billow';
import { isPlainObject } from '../core/plain-object';

/** A location inside Params: keys and array indices, e.g. ['emitters', 0, 'height']. */
export type ParamPath = readonly (string | number)[];

export type FieldKind =
  /** A plain number. */
  | 'number'
  /** One end of a [min, max] pair (two fields per pair). */
  | 'range-min'
  | 'range-max'
  /** One coordinate of a 2D material-space point. */
  | 'vec2-u'
  | 'vec2-v'
  /** A 2D direction shown as an angle in degrees (0° = +u, 90° = +v, −90° = straight down). */
  | 'angle'
  | 'boolean'
  | 'enum'
  | 'text';

export interface FieldSpec {
  /** Stable id, e.g. "emitters.0.height.max". */
  id: string;
  kind: FieldKind;
  /** Where the value lives in Params (for pairs and vectors: the array). */
  path: ParamPath;
  /** Key into ParamLimits.fields, e.g. "emitters[].height". */
  limitKey: string;
  label: string;
  unit: string;
  min?: number;
  max?: number;
  /** The slider's (or number box's) increment. */
  increment?: number;
  /** Show as a slider (min and max known and the range is not astronomically fine). */
  slider: boolean;
  options?: string[];
  /** The folder the field belongs in, e.g. "Wind/Emitter 1", "Cape". */
  group: string;
}

/**
 * Top-level fields that are not controls: the tracks of keys are shown by the key buttons beside
 * the fields they key and by the timeline's marks; the clip by the panel's character picker,
 * whose choices are the avatar's clips.
 */
const NOT_FIELDS = new Set(['tracks', 'clip']);

/** Where fields go that the core gives no group. */
const OTHER_GROUP = 'More';

/** 2-arrays that are points, not [min, max] pairs. */
const POINT_KEYS = new Set(['origin', 'position', 'center', 'centre']);
const DIRECTION_KEYS = new Set(['direction']);

/** More distinct values than this on a slider make it useless (e.g. a u32 seed): use a number box. */
const MAX_SLIDER_STOPS = 1e6;

/** "pinRadius" → "Pin radius". */
export function humanise(key: string): string {
  const words = key.replace(/([a-z0-9])([A-Z])/g, '$1 $2').toLowerCase();
  return words.charAt(0).toUpperCase() + words.slice(1);
}

function singular(key: string): string {
  return key.endsWith('s') ? key.slice(0, -1) : key;
}

function isNumberPair(value: unknown): value is [number, number] {
  return Array.isArray(value) && value.length === 2 && value.every((x) => typeof x === 'number');
}

function numberFieldBase(limit: FieldLimit | undefined): Pick<FieldSpec, 'min' | 'max' | 'increment' | 'slider'> {
  if (!limit) return { slider: false };
  const { min, max, increment } = limit;
  const finite = Number.isFinite(min) && Number.isFinite(max);
  const stops = finite && increment > 0 ? (max - min) / increment : Infinity;
  return { min, max, increment, slider: finite && stops <= MAX_SLIDER_STOPS };
}

/**
 * The group the core puts a top-level field in; a list or object of fields (the emitters) goes
 * where its fields go.
 */
function groupOf(limits: ParamLimits, key: string): string | undefined {
  const own = limits.fields[key]?.group ?? limits.choices[key]?.group;
  if (own !== undefined) return own;
  return Object.values(limits.fields).find((l) => l.path.startsWith(`${key}[].`) || l.path.startsWith(`${key}.`))?.group;
}

export interface DescribeOptions {
  /**
   * Slider range for material-space points (e.g. the pattern's box with a margin): the core's own
   * limits for a point are far wider than any useful slider. Typed values may still go beyond.
   */
  pointRange?: { min: number; max: number };
}

/** Every control for `params`, in display order. */
export function describeFields(params: Params, limits: ParamLimits, options: DescribeOptions = {}): FieldSpec[] {
  const out: FieldSpec[] = [];
  walk(params, [], '', OTHER_GROUP, limits, out, true);
  for (const field of out) {
    if ((field.kind === 'vec2-u' || field.kind === 'vec2-v') && options.pointRange) {
      field.min = Math.max(field.min ?? -Infinity, options.pointRange.min);
      field.max = Math.min(field.max ?? Infinity, options.pointRange.max);
      field.slider = Number.isFinite(field.min) && Number.isFinite(field.max);
    }
  }
  return out;
}

function walk(
  obj: Record<string, unknown>,
  path: ParamPath,
  limitPrefix: string,
  parentGroup: string,
  limits: ParamLimits,
  out: FieldSpec[],
  topLevel: boolean,
): void {
  for (const [key, value] of Object.entries(obj)) {
    if (topLevel && NOT_FIELDS.has(key)) continue;
    const here = [...path, key];
    const limitKey = limitPrefix ? `${limitPrefix}.${key}` : key;
    const limit = limits.fields[limitKey];
    const choice = limits.choices[limitKey];
    const coreGroup = topLevel ? groupOf(limits, key) : undefined;
    const group = topLevel ? (coreGroup ?? OTHER_GROUP) : parentGroup;
    const label = limit?.label ?? choice?.label ?? humanise(key);
    const unit = limit?.unit ?? '';
    const id = here.join('.');

    if (typeof value === 'number') {
      out.push({ id, kind: 'number', path: here, limitKey, label, unit, group, ...numberFieldBase(limit) });
    } else if (typeof value === 'boolean') {
      out.push({ id, kind: 'boolean', path: here, limitKey, label, unit, group, slider: false });
    } else if (typeof value === 'string') {
      const options: string[] | undefined = choice?.options.flatMap((o) => (typeof o === 'string' ? [o] : []));
      out.push({
        id,
        kind: options ? 'enum' : 'text',
        path: here,
        limitKey,
        label,
        unit,
        group,
        slider: false,
        ...(options ? { options: options.includes(value) ? options : [value, ...options] } : {}),
      });
    } else if (isNumberPair(value) && DIRECTION_KEYS.has(key)) {
      out.push({
        id,
        kind: 'angle',
        path: here,
        limitKey,
        label: `${label} (°)`,
        unit: '°',
        group,
        min: -180,
        max: 180,
        increment: 1,
        slider: true,
      });
    } else if (isNumberPair(value) && POINT_KEYS.has(key)) {
      const base = numberFieldBase(limit);
      out.push({ id: `${id}.u`, kind: 'vec2-u', path: here, limitKey, label: `${label} u`, unit, group, ...base });
      out.push({ id: `${id}.v`, kind: 'vec2-v', path: here, limitKey, label: `${label} v`, unit, group, ...base });
    } else if (isNumberPair(value)) {
      const base = numberFieldBase(limit);
      out.push({ id: `${id}.min`, kind: 'range-min', path: here, limitKey, label: `${label} min`, unit, group, ...base });
      out.push({ id: `${id}.max`, kind: 'range-max', path: here, limitKey, label: `${label} max`, unit, group, ...base });
    } else if (Array.isArray(value)) {
      // A list the core groups (the emitters) is that group's folder; others get one of their own.
      const folder = coreGroup ?? `${group}/${humanise(key)}`;
      value.forEach((item, i) => {
        if (isPlainObject(item)) {
          walk(item, [...here, i], `${limitKey}[]`, `${folder}/${humanise(singular(key))} ${i + 1}`, limits, out, false);
        }
      });
    } else if (isPlainObject(value)) {
      walk(value, here, limitKey, topLevel ? (coreGroup ?? humanise(key)) : `${group}/${humanise(key)}`, limits, out, false);
    }
  }
}

/** Reads the value a field shows from `params`. */
export function readField(params: Params, field: FieldSpec): number | boolean | string {
  const value = getAt(params, field.path);
  switch (field.kind) {
    case 'range-min':
    case 'vec2-u':
      return (value as number[])[0];
    case 'range-max':
    case 'vec2-v':
      return (value as number[])[1];
    case 'angle': {
      const [x, y] = value as number[];
      // Hundredths of a degree: finer than any slider increment, without float noise on display.
      return roundTo((Math.atan2(y, x) * 180) / Math.PI, 0.01);
    }
    default:
      return value as number | boolean | string;
  }
}

/**
 * A copy of `params` with the field set to `value`. Editing one end of a [min, max] pair past the
 * other end drags the other end along, so the pair stays ordered.
 */
export function writeField(params: Params, field: FieldSpec, value: number | boolean | string): Params {
  const next = structuredClone(params);
  const parentPath = field.path.slice(0, -1);
  const key = field.path[field.path.length - 1];
  const parent = getAt(next, parentPath) as Record<string | number, unknown>;
  const current = parent[key];
  switch (field.kind) {
    case 'range-min': {
      const [, hi] = current as number[];
      const lo = value as number;
      parent[key] = [lo, Math.max(lo, hi)];
      break;
    }
    case 'range-max': {
      const [lo] = current as number[];
      const hi = value as number;
      parent[key] = [Math.min(lo, hi), hi];
      break;
    }
    case 'vec2-u':
      parent[key] = [value as number, (current as number[])[1]];
      break;
    case 'vec2-v':
      parent[key] = [(current as number[])[0], value as number];
      break;
    case 'angle': {
      const radians = ((value as number) * Math.PI) / 180;
      parent[key] = [roundTo(Math.cos(radians), 1e-12), roundTo(Math.sin(radians), 1e-12)];
      break;
    }
    default:
      parent[key] = value;
  }
  return next;
}

function getAt(root: unknown, path: ParamPath): unknown {
  let at: unknown = root;
  for (const key of path) at = (at as Record<string | number, unknown>)[key];
  return at;
}

/** Rounds away float noise such as cos(90°) = 6e-17, which would read as a tilted direction. */
function roundTo(x: number, quantum: number): number {
  // Divide by the integer 1/quantum: the result is the double nearest the decimal (-78.69, not
  // -78.69000000000001).
  const perUnit = Math.round(1 / quantum);
  return Math.round(x * perUnit) / perUnit;
}
