// Share links over the real core's defaults, limits and validation: what a link encodes is what
// opens (exactly, at f32), and no link text (random, cut, edited by hand, hostile) can throw, produce
// parameters the core rejects, or change a field without saying so.
import fc from 'fast-check';
import { beforeAll, describe, expect, it } from 'vitest';
import { defaultParams, paramLimits, presets, validateParams } from '../src/core/billow';
import type { EmitterParams, ParamLimits, Params } from '../src/core/billow';
import { formatF32, parseDecimal } from '../src/links/format-number';
import { decodeLink } from '../src/links/decode-link';
import type { DecodeLinkOptions } from '../src/links/decode-link';
import { recipeLink } from '../src/links/legacy-recipe';
import { encodeLink } from '../src/links/link-v1';
import { loadTestCore } from './load-core';

/** Fixed seeds: a failure reproduces exactly (fast-check prints the counterexample). */
const SEED = 20_240_604;

let defaults: Params;
let limits: ParamLimits;
let options: DecodeLinkOptions;
let maxEmitters: number;

beforeAll(() => {
  loadTestCore();
  defaults = defaultParams();
  limits = paramLimits();
  options = { defaults, limits, validate: validateParams };
  maxEmitters = limits.maxEmitters;
});

/** Numbers as the core holds them: u32 fields exactly, all others as f32. */
function asCore(value: unknown): unknown {
  if (typeof value === 'number') return Number.isInteger(value) ? value : Math.fround(value);
  if (Array.isArray(value)) return value.map(asCore);
  if (value && typeof value === 'object') return Object.fromEntries(Object.entries(value).map(([k, v]) => [k, asCore(v)]));
  return value;
}

describe('formatF32', () => {
  it('prints the shortest decimal that gives back the same f32', () => {
    expect(formatF32(0.006)).toBe('0.006');
    expect(formatF32(Math.fround(0.1))).toBe('0.1');
    expect(formatF32(4294967295)).toBe('4294967295'); // a u32 seed: whole numbers stay exact
    expect(formatF32(-0)).toBe('0');
    fc.assert(
      fc.property(fc.float({ noNaN: true, noDefaultInfinity: true }), (x) => {
        const text = formatF32(x);
        expect(Math.fround(Number(text))).toBe(Math.fround(x) + 0);
        // Fractions never need more than 9 significant digits (whole numbers print exactly).
        const significant = Number.isInteger(x) ? 0 : text.replace(/^-|\.|e.*$/g, '').replace(/^0+/, '').length;
        expect(significant).toBeLessThanOrEqual(9);
      }),
      { seed: SEED, numRuns: 5000 },
    );
  });

  it('reads only plain decimals back', () => {
    expect(parseDecimal('1e-3')).toBe(0.001);
    for (const bad of ['', ' 1', '0x10', 'Infinity', 'NaN', '1,5', 'javascript:1', '1e999']) expect(parseDecimal(bad), bad).toBeUndefined();
  });
});

// --- valid parameters, generated within the core's limits ----------------------------------------

function limitOf(key: string): { min: number; max: number; increment: number; integer: boolean } {
  const l = limits.fields[key];
  if (!l) throw new Error(`no limit for ${key}`);
  return l;
}

/** A number for a field: whole for whole-number fields (u32s) and whole-increment ones, else any f32 in range. */
function numberFor(key: string): fc.Arbitrary<number> {
  const { min, max, increment: step, integer } = limitOf(key);
  if (integer || Number.isInteger(step)) return fc.integer({ min, max });
  // Mostly values on the slider grid (what users make), sometimes any f32 in range.
  const grid = fc.integer({ min: Math.ceil(min / step), max: Math.floor(max / step) }).map((n) => Number((n * step).toPrecision(12)));
  const any = fc.float({ min: Math.fround(min), max: Math.fround(max), noNaN: true }).map((x) => (Object.is(x, -0) ? 0 : x));
  return fc.oneof(grid, any).filter((x) => Math.fround(x) >= Math.fround(min) && Math.fround(x) <= Math.fround(max));
}

function pairFor(key: string, ordered: boolean): fc.Arbitrary<[number, number]> {
  return fc.tuple(numberFor(key), numberFor(key)).map(([a, b]) => (ordered && a > b ? [b, a] : [a, b]));
}

function originArb(): fc.Arbitrary<[number, number]> {
  return fc
    .tuple(fc.float({ min: -1, max: 2, noNaN: true }), fc.float({ min: -1, max: 2, noNaN: true }))
    .map(([u, v]) => [u + 0, v + 0] as [number, number]);
}

function directionArb(): fc.Arbitrary<[number, number]> {
  return fc
    .tuple(fc.float({ min: -1, max: 1, noNaN: true }), fc.float({ min: -1, max: 1, noNaN: true }))
    .filter(([x, y]) => Math.hypot(x, y) > 1e-3)
    .map(([x, y]) => [x + 0, y + 0] as [number, number]);
}

function emitterArb(): fc.Arbitrary<EmitterParams> {
  const origin = originArb();
  const direction = directionArb();
  return fc.record({
    origin,
    direction,
    speed: numberFor('emitters[].speed'),
    spacing: numberFor('emitters[].spacing'),
    height: pairFor('emitters[].height', true),
    weight: pairFor('emitters[].weight', true),
    jitter: numberFor('emitters[].jitter'),
    ridge: numberFor('emitters[].ridge'),
  });
}

/** A key's value for a keyable field (`emitters[].height`, `fill`), within the field's limits. */
function keyValueFor(limitKey: string): fc.Arbitrary<number[]> {
  if (limitKey === 'emitters[].origin') return originArb();
  if (limitKey === 'emitters[].direction') return directionArb();
  if (limitKey === 'emitters[].height' || limitKey === 'emitters[].weight') return pairFor(limitKey, true);
  return numberFor(limitKey).map((x) => [x]);
}

/** Tracks over a scene's fields: a few keyable fields, each with 1 to 4 keys in its frame range. */
function tracksArb(p: Params): fc.Arbitrary<Params['tracks']> {
  const fields = limits.keyable.flatMap((k) => (k.startsWith('emitters[].') ? p.emitters.map((_, i) => k.replace('[]', `[${i}]`)) : [k]));
  const last = p.loopFrames > 0 ? p.loopFrames : limits.maxKeyFrame;
  const track = (field: string) =>
    fc
      .uniqueArray(fc.integer({ min: 0, max: last }), { minLength: 1, maxLength: 4 })
      .chain((frames) =>
        fc.tuple(
          ...frames
            .sort((a, b) => a - b)
            .map((frame) =>
              fc.record({
                frame: fc.constant(frame),
                value: keyValueFor(field.replace(/\[\d+\]/, '[]')),
                ease: fc.constantFrom('constant', 'linear', 'smooth'),
              }),
            ),
        ),
      )
      .map((keys) => ({ field, keys }));
  return fc.subarray(fields, { maxLength: 4 }).chain((chosen) => (chosen.length === 0 ? fc.constant([]) : fc.tuple(...chosen.map(track))));
}

/** Any valid Params: every field of the defaults, each within its limits, and a few tracks of keys. */
function paramsArb(): fc.Arbitrary<Params> {
  const fields: Record<string, fc.Arbitrary<unknown>> = {};
  for (const [key, value] of Object.entries(defaults)) {
    if (key === 'tracks') continue;
    if (key === 'emitters') fields[key] = fc.array(emitterArb(), { minLength: 1, maxLength: maxEmitters });
    else if (key === 'loopFrames') fields[key] = fc.oneof(fc.constant(0), fc.integer({ min: 2, max: limitOf(key).max }));
    else if (key === 'profile') fields[key] = fc.constantFrom('smooth', 'paper');
    // The mannequin's clips (what a link opened on it may name), and standing.
    else if (key === 'clip') fields[key] = fc.constantFrom('', 'Walk');
    else if (typeof value === 'boolean') fields[key] = fc.boolean();
    else if (typeof value === 'number') fields[key] = numberFor(key);
    else throw new Error(`the generator does not know ${key}; add it`);
  }
  // Fields within their limits can still make a scene the core's cost budget refuses (a fine
  // mesh, the paper profile and slow wide smoothing together): those are not valid parameters.
  return (fc.record(fields) as unknown as fc.Arbitrary<Params>)
    .chain((p) => tracksArb(p).map((tracks) => ({ ...p, tracks })))
    .filter((p) => validateParams(p) === undefined);
}

describe('encodeLink → decodeLink', () => {
  it('is the identity over valid parameters (as the core holds them: f32)', () => {
    fc.assert(
      fc.property(paramsArb(), (p) => {
        const hash = encodeLink(p);
        const back = decodeLink(hash, options);
        expect(back.notices).toEqual([]);
        expect(back.format).toBe('v1');
        expect(asCore(back.params)).toEqual(asCore(p));
        // And the link is a fixed point: encoding what was decoded gives the same text.
        expect(encodeLink(back.params)).toBe(hash);
      }),
      { seed: SEED, numRuns: 1500 },
    );
  }, 60_000);

  it('gives back the same doubles for values the core printed (what the app holds)', () => {
    for (const preset of presets()) {
      const back = decodeLink(encodeLink(preset.params), options);
      expect(back.notices).toEqual([]);
      expect(back.params).toEqual(preset.params);
    }
  });

  it('writes short, readable links', () => {
    const hash = encodeLink(defaults);
    expect(hash).toMatch(/^v=1&seed=1&/);
    expect(hash).toContain('&pin=0.3&');
    expect(hash).toContain('&e=o:0.38,1.2;d:0,-1;s:0.006;sp:0.32;h:0.035,0.06;w:0.2,0.3;j:0.04');
    // Two emitters and every field in about 300 characters: fits a chat message.
    expect(hash.length).toBeLessThan(400);
  });

  it('reads the legacy #p= recipes the export wrote', () => {
    const p = { ...defaults, seed: 42 };
    const hash = recipeLink('http://x/', p).split('#')[1];
    const back = decodeLink(hash, options);
    expect(back.format).toBe('json');
    expect(back.notices).toEqual([]);
    expect(back.params).toEqual(p);
  });

  it('keeps the meaning of links written before smoothing in time existed', () => {
    // Every field is written, so a link without timeSmoothing predates it: it had none.
    const old = encodeLink({ ...defaults, seed: 7 })
      .split('&')
      .filter((part) => !part.startsWith('timeSmooth='))
      .join('&');
    const back = decodeLink(old, options);
    expect(back.notices).toEqual([]);
    expect(back.params).toEqual({ ...defaults, seed: 7, timeSmoothing: 0 });
    const olderRecipe: Partial<Params> = { ...defaults, seed: 8 };
    delete olderRecipe.timeSmoothing;
    expect(decodeLink(recipeLink('http://x/', olderRecipe).split('#')[1], options).params.timeSmoothing).toBe(0);
    // Links written now say what they use.
    expect(encodeLink(defaults)).toContain('&timeSmooth=0.1&');
    expect(decodeLink(encodeLink(defaults), options).params).toEqual(defaults);
  });

  it('reads an emitter speed written under its older name, step', () => {
    const speed = 0.0125;
    const link = encodeLink({ ...defaults, emitters: [{ ...defaults.emitters[0], speed }] });
    // A version-1 link that spelled the field out by its older full name.
    const older = link.replace(/;s:[^;&]*/, `;step:${speed}`);
    expect(older).not.toBe(link);
    const back = decodeLink(older, options);
    expect(back.notices).toEqual([]);
    expect(back.params.emitters[0].speed).toBe(speed);
    // A #p= recipe written when the JSON field was called step.
    const olderEmitter: Record<string, unknown> = { ...defaults.emitters[0], step: speed };
    delete olderEmitter.speed;
    const recipe = { ...defaults, emitters: [olderEmitter] } as unknown as Params;
    const fromRecipe = decodeLink(recipeLink('http://x/', recipe).split('#')[1], options);
    expect(fromRecipe.notices).toEqual([]);
    expect(fromRecipe.params.emitters[0].speed).toBe(speed);
  });

  it('opens the default scene, silently, for an empty hash', () => {
    expect(decodeLink('', options)).toEqual({ params: defaults, notices: [], format: 'empty' });
    expect(decodeLink('#', options).notices).toEqual([]);
  });
});

describe('decodeLink on bad links', () => {
  it('rejects one bad field, names it, and keeps every other field', () => {
    const p = { ...defaults, seed: 7, pinRadius: 0.4 };
    const hash = encodeLink(p);
    const cases: [string, string, RegExp][] = [
      ['pin=0.4', 'pin=9', /pinRadius/],
      ['pin=0.4', 'pin=abc', /pinRadius/],
      ['seed=7', 'seed=0.5', /seed/],
      ['seed=7', 'seed=4294967296', /seed/],
      ['profile=smooth', 'profile=%3Cimg%20src%3Dx%20onerror%3Dalert(1)%3E', /profile/],
      ['collide=1', 'collide=javascript:alert(1)', /collision/],
      ['loop=0', 'loop=1', /loopFrames/],
      ['s:0.006', 's:-1', /emitters\[0\]\.speed/],
      ['h:0.035,0.06', 'h:0.06,0.035', /emitters\[0\]\.height/],
      ['d:0,-1', 'd:0,0', /emitters\[0\]\.direction/],
      ['o:0.38,1.2', 'o:0.38', /emitters\[0\]\.origin/],
    ];
    for (const [from, to, field] of cases) {
      expect(hash, from).toContain(from);
      const back = decodeLink(hash.replace(from, to), options);
      expect(back.notices, to).toHaveLength(1);
      expect(back.notices[0].field, to).toMatch(field);
      expect(validateParams(back.params)).toBeUndefined();
      // Only that field fell back: re-encoding differs from the original in at most that one token.
      const before = hash.split(/[&;]/);
      const after = encodeLink(back.params).split(/[&;]/);
      expect(after.length).toBe(before.length);
      const changed = before.filter((token, i) => token !== after[i]);
      expect(changed.length, to).toBeLessThanOrEqual(1);
    }
  });

  it('names unknown fields and versions, keeps the first of a duplicate, caps the emitters', () => {
    const base = encodeLink(defaults);
    expect(decodeLink(`${base}&zz=1`, options).notices.map((n) => n.field)).toEqual(['zz']);
    expect(decodeLink(base.replace('v=1', 'v=2'), options).notices.map((n) => n.field)).toEqual(['v']);
    const twice = decodeLink(`${base}&seed=9`, options);
    expect(twice.params.seed).toBe(1);
    expect(twice.notices.map((n) => n.field)).toEqual(['seed']);
    const emitter = base.split('&').find((t) => t.startsWith('e='));
    const many = decodeLink(`${base}${`&${emitter}`.repeat(10)}`, options);
    expect(many.params.emitters).toHaveLength(maxEmitters);
    expect(many.notices.map((n) => n.field)).toEqual(['emitters']);
    expect(decodeLink('hello', options).notices.map((n) => n.field)).toEqual(['link']);
  });

  /** The test's own reading of a v1 hash: key → raw tokens, emitter parts and tracks by field, first one wins. */
  function tokens(hash: string): { top: Map<string, string>; emitters: Map<string, string>[]; tracks: Map<string, string> } {
    const top = new Map<string, string>();
    const emitters: Map<string, string>[] = [];
    const tracks = new Map<string, string>();
    for (const part of hash.split('&')) {
      const eq = part.indexOf('=');
      const key = eq < 0 ? part : part.slice(0, eq);
      const raw = eq < 0 ? '' : part.slice(eq + 1);
      if (key === 'e') {
        const parts = new Map<string, string>();
        for (const sub of raw.split(';')) {
          const colon = sub.indexOf(':');
          const k = colon < 0 ? sub : sub.slice(0, colon);
          if (!parts.has(k)) parts.set(k, colon < 0 ? '' : sub.slice(colon + 1));
        }
        emitters.push(parts);
      } else if (key === 'k') {
        const at = raw.indexOf('@');
        if (!tracks.has(raw.slice(0, at))) tracks.set(raw.slice(0, at), raw);
      } else if (!top.has(key)) top.set(key, raw);
    }
    return { top, emitters, tracks };
  }

  /** A token that says the same as `encoded` (numbers compared as the core reads them). */
  function same(raw: string, encoded: string): boolean {
    if (raw === encoded) return true;
    let text: string;
    try {
      text = decodeURIComponent(raw);
    } catch {
      return false;
    }
    const a = text.split(',').map(parseDecimal);
    const b = encoded.split(',').map(parseDecimal);
    return a.length === b.length && a.every((x, i) => x !== undefined && b[i] !== undefined && asCore(x) === asCore(b[i]));
  }

  /** A track's token that says the same as `encoded`: the same frames and eases, the same numbers. */
  function sameTrack(raw: string, encoded: string | undefined): boolean {
    if (encoded === undefined) return false;
    const keys = (t: string): string[][] =>
      t
        .slice(t.indexOf('@') + 1)
        .split(';')
        .map((k) => k.split(':'));
    const [a, b] = [keys(raw), keys(encoded)];
    return a.length === b.length && a.every((k, i) => k.length === 3 && k[0] === b[i][0] && same(k[1], b[i][1]) && k[2] === b[i][2]);
  }

  it('never throws on 10,000 random and mutated hashes, always gives valid parameters, and names every field it did not take', () => {
    const valid = paramsArb().map(encodeLink);
    const alphabet = fc.constantFrom(
      ...'v=&;:,.-+e0123456789abcdefoshjwdpz%~#<>"\'/()x '.split(''),
      '%E0',
      '%ZZ',
      'é',
      '\u0000',
      '<img src=x onerror=alert(1)>',
      'javascript:alert(1)',
      'NaN',
      '1e999',
      '&e=',
      '&v=1',
    );
    const noise = fc.array(alphabet, { maxLength: 12 }).map((xs) => xs.join(''));
    const mutate = fc
      .tuple(valid, fc.array(fc.tuple(fc.nat(), fc.nat({ max: 30 }), noise), { minLength: 1, maxLength: 4 }))
      .map(([hash, edits]) =>
        edits.reduce((h, [at, cut, insert]) => {
          const i = at % (h.length + 1);
          return h.slice(0, i) + insert + h.slice(i + cut);
        }, hash),
      );
    const random = fc.oneof(
      fc.string({ maxLength: 200 }),
      fc.string({ unit: 'binary', maxLength: 200 }),
      noise.map((n) => `v=1&${n}`),
    );
    let mutated = 0;
    fc.assert(
      fc.property(fc.oneof({ arbitrary: mutate, weight: 4 }, { arbitrary: random, weight: 1 }), (hash) => {
        const decoded = decodeLink(hash, options);
        expect(validateParams(decoded.params)).toBeUndefined();
        for (const n of decoded.notices) {
          expect(typeof n.field).toBe('string');
          expect(n.message.length).toBeGreaterThan(0);
        }
        if (decoded.format !== 'v1') return;
        mutated++;
        // Every field the hash spelled out but the result does not hold has a notice naming it.
        const named = (field: string): boolean =>
          decoded.notices.some(
            (n) =>
              n.field === field ||
              n.field === 'link' ||
              n.field === 'parameters' ||
              field.startsWith(`${n.field}[`) ||
              field.startsWith(`${n.field}.`),
          );
        const input = tokens(hash.replace(/^#/, ''));
        const output = tokens(encodeLink(decoded.params));
        for (const [key, raw] of input.top) {
          const encoded = output.top.get(key);
          if (key === 'v' || key === 'k' || encoded === undefined) continue;
          const field =
            Object.entries({
              seed: 'seed',
              fps: 'frameRate',
              preroll: 'prerollFrames',
              loop: 'loopFrames',
              res: 'resolution',
              profile: 'profile',
              collide: 'collision',
              pin: 'pinRadius',
              edge: 'freeEdgeDistance',
              edgeGain: 'freeEdgeStrength',
              gust: 'gustStrength',
              gustPeriod: 'gustPeriod',
              wander: 'wander',
              grow: 'growIn',
              decay: 'decay',
              flutter: 'flutter',
              flutterPeriod: 'flutterPeriod',
              timeSmooth: 'timeSmoothing',
              motion: 'motionResponse',
            }).find(([k]) => k === key)?.[1] ?? key;
          expect(same(raw, encoded) || named(field), `${key}=${raw} became ${encoded} in ${hash}`).toBe(true);
        }
        // A track the result does not hold as written was dropped with a notice about keys.
        for (const [name, raw] of input.tracks) {
          const dropped = decoded.notices.some((n) => n.field === 'k' || n.field.startsWith('keys of ') || named('tracks'));
          expect(sameTrack(raw, output.tracks.get(name)) || dropped, `k=${raw} became ${output.tracks.get(name)} in ${hash}`).toBe(true);
        }
        // A link without emitters takes the default ones; one with emitters keeps as many as allowed.
        const keptEmitters = input.emitters.length === 0 || Math.min(input.emitters.length, maxEmitters) === output.emitters.length;
        expect(keptEmitters || named('emitters')).toBe(true);
        input.emitters.slice(0, output.emitters.length).forEach((parts, i) => {
          for (const [k, raw] of parts) {
            const encoded = output.emitters[i].get(k);
            if (encoded === undefined) continue;
            const name =
              { o: 'origin', d: 'direction', s: 'speed', sp: 'spacing', h: 'height', w: 'weight', j: 'jitter', r: 'ridge' }[k] ?? k;
            expect(same(raw, encoded) || named(`emitters[${i}].${name}`), `e[${i}] ${k}:${raw} became ${encoded} in ${hash}`).toBe(true);
          }
        });
      }),
      { seed: SEED, numRuns: 10_000 },
    );
    // Most cases are damaged real links, not noise the reader rejects at once.
    expect(mutated).toBeGreaterThan(5000);
  }, 120_000);
});
