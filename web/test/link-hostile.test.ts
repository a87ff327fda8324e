// Links written to hurt: nesting deep enough to overflow a recursive reader, keys that name an
// object's prototype, digit runs that make a backtracking number parser quadratic, and random JSON
// in the legacy `#p=` recipe. Each opens a scene with notices; none throws.
import fc from 'fast-check';
import { beforeAll, describe, expect, it } from 'vitest';
import { defaultParams, paramLimits, validateParams } from '../src/core/billow';
import type { Params } from '../src/core/billow';
import { decodeLink } from '../src/links/decode-link';
import type { DecodeLinkOptions } from '../src/links/decode-link';
import { tokenToValue } from '../src/links/field-value';
import { parseDecimal } from '../src/links/format-number';
import { encodeLink } from '../src/links/link-v1';
import { MAX_LINK_JSON_DEPTH, nestingDepth } from '../src/links/read-link-json';
import { loadTestCore } from './load-core';

/** Fixed seed: a failure reproduces exactly (fast-check prints the counterexample). */
const SEED = 20_261_216;

let defaults: Params;
let options: DecodeLinkOptions;

beforeAll(() => {
  loadTestCore();
  defaults = defaultParams();
  options = { defaults, limits: paramLimits(), validate: validateParams };
});

/** The legacy recipe link of a JSON text, written byte for byte (JSON.stringify itself recurses). */
function legacyHash(json: string): string {
  return `p=${Buffer.from(json, 'utf8').toString('base64url')}`;
}

/** Arrays nested `depth` deep around nothing. */
function nested(depth: number): string {
  return '['.repeat(depth) + ']'.repeat(depth);
}

/** What a decoded link must always be: parameters the core accepts, on the ordinary prototype. */
function expectUsable(params: Params): void {
  expect(validateParams(params)).toBeUndefined();
  expect(Object.getPrototypeOf(params)).toBe(Object.prototype);
  expect(Object.getPrototypeOf(params.emitters[0])).toBe(Object.prototype);
}

describe('a deeply nested legacy recipe', () => {
  // 5000 levels fit in a link's 16,384 characters and overflowed the stack of the recursive field
  // checks (and of JSON.stringify in the notice quoting the value) before the depth was counted.
  const DEPTH = 5000;

  // The depth counts the recipe's own object (1) and the emitter list and emitter (2 more).
  it.each([
    ['a top-level field', `{"seed":${nested(DEPTH)}}`, DEPTH + 1],
    ['an emitter pair', `{"emitters":[{"origin":${nested(DEPTH)}}]}`, DEPTH + 3],
    ['the emitter list', `{"emitters":${nested(DEPTH)}}`, DEPTH + 1],
  ])('in %s opens the default scene with a notice naming the depth', (_, json, depth) => {
    const hash = legacyHash(json);
    expect(hash.length).toBeLessThan(16_384); // within the link length decodeLink reads at all
    const link = decodeLink(hash, options);
    expect(link.format).toBe('json');
    expect(link.notices).toEqual([
      { field: 'p', message: `nests lists or objects ${depth} levels deep (at most ${MAX_LINK_JSON_DEPTH}); opened the default scene` },
    ]);
    expect(link.params).toEqual(defaults);
  });

  it('in a version-1 JSON value (~…) is refused as that value', () => {
    // `~` JSON is how a link writes a structured field of a later core (an object default).
    const read = tokenToValue(`~${nested(DEPTH)}`, { later: [1] });
    expect(read).toEqual({ ok: false, error: expect.stringContaining(`${DEPTH} levels deep`) as unknown });
  });

  it('is counted without parsing, strings skipped', () => {
    expect(nestingDepth('{"a":[[1],{"b":"[[[[\\"[["}]}')).toBe(3); // brackets inside the string do not count
    expect(nestingDepth(nested(MAX_LINK_JSON_DEPTH + 1))).toBe(MAX_LINK_JSON_DEPTH + 1);
  });
});

describe('keys that name the prototype', () => {
  it.each(['__proto__', 'constructor', 'prototype'])('%s in a legacy recipe is ignored with a notice', (key) => {
    // `{}` has the expected form of every object-valued default, so only the own-property check
    // keeps it from being assigned (and `__proto__` from replacing the parameters' prototype).
    const link = decodeLink(legacyHash(`{"${key}":{"seed":5},"seed":7,"emitters":[{"${key}":{},"speed":0.02}]}`), options);
    expect(link.notices).toEqual([
      { field: key, message: 'is not a parameter of this version of Billow; ignored' },
      { field: `emitters[0].${key}`, message: 'is not a part of an emitter; ignored' },
    ]);
    expect(link.params.seed).toBe(7);
    expect(Object.hasOwn(link.params, key)).toBe(false);
    expectUsable(link.params);
  });

  it.each(['__proto__', 'constructor', 'prototype'])('%s in a version-1 link is ignored with a notice', (key) => {
    const link = decodeLink(`${encodeLink(defaults)}&${key}=~%7B%7D`, options);
    expect(link.notices).toEqual([{ field: key, message: 'is not a parameter of this version of Billow; ignored' }]);
    expectUsable(link.params);
  });
});

describe('number parsing', () => {
  it('rejects a 10^6-digit run that fails at its end in one pass', () => {
    // A backtracking `\d+\.?\d*` tries each of the 10^6 splits of the run (10^12 steps, far past
    // the test's timeout); the rewritten pattern has one way to match each digit.
    const run = '7'.repeat(1_000_000);
    expect(parseDecimal(`${run}x`)).toBeUndefined();
    expect(parseDecimal(`${run}.5e`)).toBeUndefined();
    expect(parseDecimal(`.${run}`)).toBeCloseTo(7 / 9, 12); // 0.777… read as the decimal it is
  });

  it('a long digit run in a link is refused by the link length, quickly and with a notice', () => {
    const link = decodeLink(`v=1&seed=${'9'.repeat(600_000)}x`, options);
    expect(link.notices).toEqual([{ field: 'link', message: expect.stringContaining('characters long') as unknown }]);
  });

  it('the longest scene the core accepts, every keyable field of eight emitters keyed at every frame it may, is read whole', () => {
    const limits = paramLimits();
    const emitters = Array.from({ length: limits.maxEmitters }, (_, i) => ({
      ...defaults.emitters[0],
      origin: [Math.fround(0.1 + 0.15 * i), Math.fround(1.2)] as [number, number],
    }));
    const fields = limits.keyable.flatMap((path) =>
      path.startsWith('emitters[].') ? emitters.map((_, i) => path.replace('[]', `[${i}]`)) : [path],
    );
    const base: Params = { ...defaults, emitters };
    const value = (field: string, k: number): number[] => {
      const own = field.split('.').reduce<unknown>((at, part) => {
        const m = /^(\w+)\[(\d+)\]$/.exec(part);
        const record = at as Record<string, unknown>;
        return m ? (record[m[1]] as unknown[])[Number(m[2])] : record[part];
      }, base);
      // Each key a little off the field's own value, so that every number is written in full.
      const wobble = 1 + (1e-3 * ((k % 7) + 1)) / 7;
      return (typeof own === 'number' ? [own] : (own as number[])).map((x) => Math.fround(x * wobble));
    };
    const tracks = fields.map((field) => ({
      field,
      keys: Array.from({ length: limits.maxKeys }, (_, k) => ({ frame: 10_000 + k * 37, value: value(field, k), ease: 'linear' as const })),
    }));
    const params: Params = { ...base, tracks };
    expect(validateParams(params)).toBeUndefined();
    const hash = encodeLink(params);
    const link = decodeLink(hash, options);
    expect(link.notices).toEqual([]);
    // Read whole: the same link again, every track with every key.
    expect(encodeLink(link.params)).toBe(hash);
    expect(link.params.tracks.map((t) => t.keys.length)).toEqual(tracks.map(() => limits.maxKeys));
  });
});

describe('random legacy recipes', () => {
  it('never throw: any JSON, any bytes after p= → parameters the core accepts, on the ordinary prototype', () => {
    const keys = fc.constantFrom(...Object.keys(defaults), '__proto__', 'constructor', 'prototype', 'emitters', 'step', 'x');
    const emitterKeys = fc.constantFrom(...Object.keys(defaults.emitters[0]), '__proto__', 'constructor', 'step');
    const value = fc.letrec((tie) => ({
      any: fc.oneof(
        { depthSize: 'small', withCrossShrink: true },
        fc.double(),
        fc.integer(),
        fc.boolean(),
        fc.constant(null),
        fc.string({ maxLength: 80 }),
        fc.array(tie('any'), { maxLength: 4 }),
        fc.dictionary(fc.oneof(keys, emitterKeys, fc.string({ maxLength: 8 })), tie('any'), { maxKeys: 4 }),
      ),
    })).any;
    const emitter = fc.dictionary(emitterKeys, value, { maxKeys: 8 });
    const recipe = fc.dictionary(keys, fc.oneof(value, fc.array(emitter, { maxLength: 20 })), { maxKeys: 20 });
    const json = fc.oneof(
      { arbitrary: recipe.map((r) => JSON.stringify(r)), weight: 4 },
      { arbitrary: fc.nat({ max: 3 * MAX_LINK_JSON_DEPTH }).map((d) => `{"seed":${nested(d)}}`), weight: 1 },
    );
    const hash = fc.oneof(
      { arbitrary: json.map(legacyHash), weight: 4 },
      { arbitrary: fc.string({ maxLength: 200 }).map((s) => `p=${s}`), weight: 1 },
      { arbitrary: fc.string({ unit: 'binary', maxLength: 200 }), weight: 1 },
    );
    fc.assert(
      fc.property(hash, (h) => {
        const link = decodeLink(h, options);
        expectUsable(link.params);
        // A link that is not the default scene's own text says what it did not take, or took it all.
        expect(link.notices.every((n) => typeof n.field === 'string' && n.message.length > 0)).toBe(true);
      }),
      { seed: SEED, numRuns: 800 },
    );
  }, 60_000);
});
