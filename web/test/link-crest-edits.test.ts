// Crest edits in version-1 links (link-crest-edits.ts) over the real core: a link carries every
// edit exactly (f32 bits), and a hostile or broken edit is dropped with a notice naming it, never
// throwing and never costing the rest of the link.
import { beforeAll, describe, expect, it } from 'vitest';
import { defaultParams, paramLimits, validateParams } from '../src/core/billow';
import type { Params } from '../src/core/billow';
import { crestEditsOf, withCrestEdits } from '../src/editor/crest-edits';
import { decodeLink } from '../src/links/decode-link';
import type { DecodeLinkOptions } from '../src/links/decode-link';
import { encodeLink } from '../src/links/link-v1';
import { resetFieldOf } from '../src/links/repair-params';
import { loadTestCore } from './load-core';

let defaults: Params;
let options: DecodeLinkOptions;

beforeAll(() => {
  loadTestCore();
  defaults = defaultParams();
  options = { defaults, limits: paramLimits(), validate: validateParams };
});

/** Two emitters and edits of both, with amounts as the core writes them (the shortest decimal of each f32), some needing all of an f32’s digits. */
function editedScene(): Params {
  const p = structuredClone(defaults);
  p.emitters = [structuredClone(p.emitters[0]), { ...structuredClone(p.emitters[0]), origin: [0.1, 1.3] }];
  return withCrestEdits(p, [
    { emitter: 1, peak: 37, frame: 120, blend: 12, offset: [0.05, -0.02], height: 0.01, weight: 0 },
    { emitter: 0, peak: 0, frame: 0, blend: 1, offset: [0.1234567, -2], height: -0.5, weight: 3 },
    { emitter: 1, peak: 37, frame: 20000, blend: 1000, offset: [0, 0], height: 1e-7, weight: -0.25 },
  ]);
}

describe('crest edits in links', () => {
  it('round-trips every edit, bit for bit, in a compact form after the emitters', () => {
    const p = editedScene();
    expect(validateParams(p)).toBeUndefined();
    const link = encodeLink(p);
    expect(link).toContain('&c=1.37@120:0.05,-0.02:0.01:0:12');
    expect(link).toContain('&c=0.0@0:0.1234567,-2:-0.5:3:1');
    expect(link.indexOf('&c=')).toBeGreaterThan(link.lastIndexOf('&e='));
    const decoded = decodeLink(link, options);
    expect(decoded.notices).toEqual([]);
    expect(decoded.params).toEqual(p);
    expect(encodeLink(decoded.params)).toBe(link);
  });

  it('writes nothing for a scene without edits, and a link without them opens none', () => {
    expect(encodeLink(defaults)).not.toContain('c=');
    expect(crestEditsOf(decodeLink(encodeLink(defaults), options).params)).toEqual([]);
    expect(Object.hasOwn(decodeLink(encodeLink(defaults), options).params, 'crestEdits')).toBe(false);
  });

  it('drops each hostile edit with a notice naming it, and keeps the rest of the link', () => {
    const p = withCrestEdits(structuredClone(defaults), [
      { emitter: 0, peak: 5, frame: 60, blend: 12, offset: [0.1, 0], height: 0, weight: 0 },
    ]);
    p.seed = 77;
    const good = encodeLink(p);
    const hostile: [string, RegExp][] = [
      ['garbage', /^crest edit 2: “garbage” is not emitter\.peak@frame:du,dv:height:weight:blend; dropped/],
      ['%E0%A4%A', /^crest edit 2: .* is not valid percent-encoding; dropped/],
      ['3.5@60:0,0:0:0:12', /^crest edit 2: edits a peak of emitter 4, but the link has 2; dropped/],
      ['0.5@60:0,0:0:0:0', /^crest edit 2: blend 0 is not a whole number of frames from 1 to 1000; dropped/],
      ['0.5@60:0,0:0:0:1001', /blend 1001 is not/],
      ['0.5@20001:0,0:0:0:12', /^crest edit 2: frame 20001 is past the last frame an edit may take \(20000\); dropped/],
      ['0.5@99999999999999999:0,0:0:0:12', /is not emitter\.peak@frame/],
      ['0.99999999999999999999@60:0,0:0:0:12', /is not emitter\.peak@frame/],
      ['0.5@60:0:0:0:12', /its move is not two numbers separated by a comma; dropped/],
      ['0.5@60:0,0,0:0:0:12', /its move is not two numbers/],
      ['0.5@60:NaN,0:0:0:12', /its move is not two numbers/],
      ['0.5@60:1e999,0:0:0:12', /its move is not two numbers/],
      ['0.5@60:2.5,0:0:0:12', /its move 2\.5 is outside \[-2, 2\]; dropped/],
      ['0.5@60:0,0:0.6:0:12', /its height 0\.6 is outside \[-0\.5, 0\.5\]/],
      ['0.5@60:0,0:0:-4:12', /its weight -4 is outside \[-3, 3\]/],
      ['0.5@60:0,0::0:12', /its height is not a number/],
      ['0.5@60:0,0:0:0:12:7', /is not emitter\.peak@frame/],
      ['0.5@60:0,0:0:0:12', /^crest edit 2: edits a peak at a frame an earlier edit of the link does; used the first/],
    ];
    for (const [edit, expected] of hostile) {
      const link = `${good}&c=${edit}`;
      let decoded: ReturnType<typeof decodeLink> | undefined;
      expect(() => (decoded = decodeLink(link, options)), edit).not.toThrow();
      const notices = decoded!.notices.map((n) => `${n.field}: ${n.message}`);
      expect(notices, edit).toHaveLength(1);
      expect(notices[0], edit).toMatch(expected);
      expect(decoded!.params, edit).toEqual(p);
    }
  });

  it('drops an edit past a loop’s end, and edits past the most a scene holds', () => {
    const looped = `${encodeLink({ ...structuredClone(defaults), loopFrames: 100 })}&c=0.1@101:0,0:0:0:5&c=0.2@100:0,0:0:0:5`;
    const decoded = decodeLink(looped, options);
    expect(decoded.notices.map((n) => `${n.field}: ${n.message}`)).toEqual([
      'crest edit 1: frame 101 is past the last frame an edit may take (100); dropped this edit',
    ]);
    expect(crestEditsOf(decoded.params).map((e) => e.peak)).toEqual([2]);

    const many = Array.from({ length: 258 }, (_, i) => `&c=0.${i}@0:0,0:0:0:1`).join('');
    const full = decodeLink(`${encodeLink(defaults)}${many}`, options);
    expect(crestEditsOf(full.params)).toHaveLength(256);
    expect(full.notices.map((n) => n.field)).toEqual(['crest edit 257', 'crest edit 258']);
  });
});

describe('repairing a refused crest edit', () => {
  it('drops the one edit the core names, with a notice, and keeps the others', () => {
    const p = withCrestEdits({ ...structuredClone(defaults), loopFrames: 100 }, [
      { emitter: 0, peak: 1, frame: 50, blend: 5, offset: [0, 0], height: 0.01, weight: 0 },
      { emitter: 0, peak: 2, frame: 150, blend: 5, offset: [0, 0], height: 0.01, weight: 0 },
    ]);
    const error = validateParams(p);
    expect(error?.field).toBe('crestEdits[1].frame');
    const repaired = resetFieldOf(p, error!, defaults);
    expect(crestEditsOf(repaired.params!).map((e) => e.peak)).toEqual([1]);
    expect(repaired.notice.field).toBe('crest edit 2');
    expect(repaired.notice.message).toMatch(/; dropped this edit$/);
  });
});
