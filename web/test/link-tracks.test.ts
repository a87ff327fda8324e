// Keys in version-1 links (link-tracks.ts) over the real core: a link carries every track exactly
// (f32 bits), and a hostile or broken track is dropped with a notice naming it, never throwing and
// never costing the rest of the link.
import { beforeAll, describe, expect, it } from 'vitest';
import { defaultParams, paramLimits, presets, validateParams } from '../src/core/billow';
import type { ParamLimits, Params } from '../src/core/billow';
import { decodeLink } from '../src/links/decode-link';
import type { DecodeLinkOptions } from '../src/links/decode-link';
import { encodeLink } from '../src/links/link-v1';
import { loadTestCore } from './load-core';

let defaults: Params;
let limits: ParamLimits;
let options: DecodeLinkOptions;

beforeAll(() => {
  loadTestCore();
  defaults = defaultParams();
  limits = paramLimits();
  options = { defaults, limits, validate: validateParams };
});

/**
 * Two emitters and a track of every keyable field and ease, with values as the core writes them
 * (the shortest decimal of each f32), some needing all of an f32's digits.
 */
function keyedScene(): Params {
  const p = structuredClone(defaults);
  p.emitters = [structuredClone(p.emitters[0]), { ...structuredClone(p.emitters[0]), origin: [0.1, 1.3] }];
  p.tracks = [
    {
      field: 'fill',
      keys: [
        { frame: 0, value: [0], ease: 'smooth' },
        { frame: 60, value: [0.7123456], ease: 'constant' },
        { frame: 61, value: [1], ease: 'linear' },
      ],
    },
    { field: 'gustStrength', keys: [{ frame: 5, value: [0.333333], ease: 'linear' }] },
    {
      field: 'wander',
      keys: [
        { frame: 0, value: [12.5], ease: 'smooth' },
        { frame: 20000, value: [0], ease: 'smooth' },
      ],
    },
    { field: 'flutter', keys: [{ frame: 3, value: [0.1], ease: 'constant' }] },
    {
      field: 'emitters[0].origin',
      keys: [
        { frame: 0, value: [-0.2, 1.2345679], ease: 'linear' },
        { frame: 90, value: [0.3, 1], ease: 'smooth' },
      ],
    },
    { field: 'emitters[1].direction', keys: [{ frame: 10, value: [0.6, -0.8], ease: 'smooth' }] },
    {
      field: 'emitters[1].speed',
      keys: [
        { frame: 0, value: [0.004], ease: 'constant' },
        { frame: 30, value: [0.0071], ease: 'linear' },
      ],
    },
    { field: 'emitters[0].spacing', keys: [{ frame: 7, value: [0.31], ease: 'smooth' }] },
    { field: 'emitters[1].height', keys: [{ frame: 0, value: [0.01, 0.049], ease: 'linear' }] },
    { field: 'emitters[0].weight', keys: [{ frame: 12, value: [0.2, 0.35], ease: 'constant' }] },
  ];
  return p;
}

describe('keys in links', () => {
  it('round-trips tracks of every arity and ease, bit for bit, in a compact form', () => {
    const p = keyedScene();
    expect(validateParams(p)).toBeUndefined();
    const link = encodeLink(p);
    expect(link).toContain('&k=fill@0:0:s;60:0.7123456:c;61:1:l');
    expect(link).toContain('&k=e0.o@0:-0.2,1.2345679:l;90:0.3,1:s');
    expect(link).toContain('&k=e1.s@');
    expect(link).toContain('&k=gust@');
    // The tracks come after the emitters they key.
    expect(link.indexOf('&k=')).toBeGreaterThan(link.lastIndexOf('&e='));
    const decoded = decodeLink(link, options);
    expect(decoded.notices).toEqual([]);
    expect(decoded.params).toEqual(p);
    expect(encodeLink(decoded.params)).toBe(link);
  });

  it('writes nothing for a scene without keys, and a link without keys opens none', () => {
    expect(encodeLink(defaults)).not.toContain('k=');
    expect(decodeLink(encodeLink(defaults), options).params.tracks).toEqual([]);
    // A preset is opened as its link (app.ts): choosing one replaces the keys with its own, none.
    for (const preset of presets()) {
      expect(preset.params.tracks, preset.name).toEqual([]);
      expect(decodeLink(encodeLink(preset.params), options).params.tracks, preset.name).toEqual([]);
    }
  });

  it('drops each hostile track with a notice naming it, and keeps the rest of the link', () => {
    const p = keyedScene();
    p.tracks = [{ field: 'fill', keys: [{ frame: 10, value: [0.5], ease: 'linear' }] }];
    p.seed = 77;
    const good = encodeLink(p);
    const tooMany = Array.from({ length: 257 }, (_, i) => `${i}:0.1:s`).join(';');
    const hostile: [string, RegExp][] = [
      ['garbage', /^k: “garbage” is not field@keys; dropped/],
      ['%E0%A4%A', /^k: .* is not valid percent-encoding; dropped/],
      ['zz@0:1:s', /^k: “zz” is not a field that can be keyed; dropped/],
      ['seed@0:1:s', /^k: “seed” is not a field that can be keyed; dropped/],
      ['e0.j@0:0.1:s', /^k: “e0.j” is not a field that can be keyed; dropped/],
      ['e5.s@0:0.004:s', /^keys of emitters\[5\]\.speed: keys emitter 6, but the link has 2; dropped/],
      ['e01.s@0:0.004:s', /^k: “e01.s” is not a field that can be keyed/],
      ['wander@0:1:x', /^keys of wander: ease “x” is not c, l or s; dropped/],
      ['wander@0:NaN:s', /^keys of wander: value “NaN” is not a number; dropped/],
      ['wander@0:1e999:s', /^keys of wander: value “1e999” is not a number; dropped/],
      ['wander@0:1e30:s', /^keys of wander: value at frame 0: 1e\+30 is outside \[0, 60\]; dropped/],
      ['wander@10:1:s;5:2:s', /^keys of wander: frame 5 does not come after frame 10; .*dropped/],
      ['wander@5:1:s;5:2:s', /^keys of wander: frame 5 does not come after frame 5/],
      ['wander@-1:1:s', /^keys of wander: frame “-1” is not a whole number from 0 to 20000; dropped/],
      ['wander@1.5:1:s', /^keys of wander: frame “1.5” is not a whole number/],
      ['wander@99999999999999999999:1:s', /^keys of wander: frame “9+” is not a whole number/],
      ['wander@20001:1:s', /^keys of wander: frame “20001” is not a whole number from 0 to 20000/],
      [`wander@${tooMany}`, /^keys of wander: 257 keys, at most 256 are allowed; dropped/],
      ['e1.o@0:0.5:s', /^keys of emitters\[1\]\.origin: value “0.5” is not 2 numbers separated by commas; dropped/],
      ['e1.h@0:0.01,0.02,0.03:s', /^keys of emitters\[1\]\.height: value .* is not 2 numbers/],
      ['flutter@0:0.1', /^keys of flutter: “0:0.1” is not frame:value:ease; dropped/],
      ['flutter@', /^keys of flutter: “” is not frame:value:ease; dropped/],
      ['fill@0:0.2:s', /^keys of fill: appears twice in the link; used the first/],
    ];
    for (const [track, expected] of hostile) {
      const link = `${good}&k=${track}`;
      let decoded: ReturnType<typeof decodeLink> | undefined;
      expect(() => (decoded = decodeLink(link, options)), track).not.toThrow();
      const notices = decoded!.notices.map((n) => `${n.field}: ${n.message}`);
      expect(notices, track).toHaveLength(1);
      expect(notices[0], track).toMatch(expected);
      // Everything else of the link stands: the seed, the emitters and the good track.
      expect(decoded!.params, track).toEqual(p);
    }
  });

  it('drops a track the core refuses (a key past the loop’s end, a value its field refuses), not the link', () => {
    const p = keyedScene();
    p.loopFrames = 100;
    p.tracks = [
      { field: 'fill', keys: [{ frame: 10, value: [0.5], ease: 'linear' }] },
      {
        field: 'wander',
        keys: [
          { frame: 0, value: [1], ease: 'linear' },
          { frame: 150, value: [2], ease: 'linear' },
        ],
      },
    ];
    const past = decodeLink(encodeLink(p), options);
    expect(past.notices.map((n) => `${n.field}: ${n.message}`)).toEqual([
      "keys of wander: 150 is past the loop's end (100); dropped this track",
    ]);
    expect(past.params).toEqual({ ...p, tracks: [p.tracks[0]] });

    // A direction the core refuses (no length) is only found by the core's own check.
    const zero = decodeLink(`${encodeLink(p)}&k=e0.d@0:0,0:s`, options);
    expect(zero.notices).toHaveLength(2);
    expect(zero.notices[1].field).toBe('keys of emitters[0].direction');
    expect(zero.params.tracks).toEqual([p.tracks[0]]);
    expect(zero.params.loopFrames).toBe(100);
  });
});
