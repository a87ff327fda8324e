// The link repair over the real core: the field a core error blames (its `field`, not its text) goes
// back to its default, with a notice naming it; everything else the link said stays.
import { beforeAll, describe, expect, it } from 'vitest';
import { defaultParams, paramLimits, validateParams } from '../src/core/billow';
import type { CoreError, ParamLimits, Params } from '../src/core/billow';
import { decodeLink } from '../src/links/decode-link';
import { encodeLink } from '../src/links/link-v1';
import { repairParams, resetFieldOf } from '../src/links/repair-params';
import type { LinkNotice } from '../src/links/link-notice';
import { loadTestCore } from './load-core';

let defaults: Params;
let limits: ParamLimits;

beforeAll(() => {
  loadTestCore();
  defaults = defaultParams();
  limits = paramLimits();
});

describe('decodeLink with the core validation', () => {
  it('resets an out-of-range emitter field the core names and says which', () => {
    const p = structuredClone(defaults);
    p.seed = 7;
    p.emitters[1].spacing = 0.4;
    p.emitters[1].jitter = 0.05;
    // Without the limits only the core sees the bad value: the repair goes by its error's field.
    const hash = encodeLink(p).replace('sp:0.4', 'sp:9');
    const back = decodeLink(hash, { defaults, validate: validateParams });
    expect(back.notices).toHaveLength(1);
    expect(back.notices[0].field).toBe('emitters[1].spacing');
    expect(back.notices[0].message).toBe('9 is outside [0.02, 5]; used the default');
    expect(back.params.emitters[1].spacing).toBe(defaults.emitters[1].spacing);
    // The rest of the link stays, that emitter's other parts included.
    expect(back.params.seed).toBe(7);
    expect(back.params.emitters[1].jitter).toBe(0.05);
  });

  it('resets a pair as a whole when one end is out of range', () => {
    const hash = encodeLink(defaults).replace('w:0.2,0.3', 'w:-1,0.3');
    const back = decodeLink(hash, { defaults, validate: validateParams });
    expect(back.notices.map((n) => n.field)).toEqual(['emitters[0].weight']);
    expect(back.params.emitters[0].weight).toEqual(defaults.emitters[0].weight);
  });

  it('resets the emitters when together they would keep too many peaks alive', () => {
    const p = structuredClone(defaults);
    // Eight dense emitters far up-wind: each keeps a long stream in flight.
    p.emitters = Array.from({ length: limits.maxEmitters }, () => ({
      ...defaults.emitters[0],
      origin: [0.5, 60] as [number, number],
      spacing: 0.02,
    }));
    expect(validateParams(p)?.field).toBe('emitters');
    const back = decodeLink(encodeLink(p), { defaults, limits, validate: validateParams });
    expect(back.notices.map((n) => n.field)).toEqual(['emitters']);
    expect(back.notices[0].message).toMatch(/peaks would be alive at once/);
    expect(back.params.emitters).toEqual(defaults.emitters);
  });
});

describe('resetFieldOf', () => {
  it('resets the field an error names to its default', () => {
    const p = structuredClone(defaults);
    p.emitters.push(structuredClone(p.emitters[0]));
    const error: CoreError = { field: 'emitters', message: 'emitters: about 4000 peaks would be alive at once (at most 1024)' };
    const repaired = resetFieldOf(p, error, defaults);
    expect(repaired.notice).toEqual({
      field: 'emitters',
      message: 'about 4000 peaks would be alive at once (at most 1024); used the default',
    });
    expect(repaired.params?.emitters).toEqual(defaults.emitters);
  });

  it('has nothing to reset when the field holds its default or no field is named', () => {
    expect(resetFieldOf(defaults, { field: 'emitters', message: 'emitters: again' }, defaults).params).toBeUndefined();
    const none = resetFieldOf(defaults, { field: null, message: 'parameters: unreadable' }, defaults);
    expect(none.params).toBeUndefined();
    expect(none.notice).toEqual({ field: 'parameters', message: 'parameters: unreadable' });
  });
});

describe('repairParams', () => {
  it('opens the default scene, saying so, when an error names no field', () => {
    const notices: LinkNotice[] = [];
    const p = { ...structuredClone(defaults), seed: 3 };
    const check = (q: Params): CoreError | undefined => (q.seed === 3 ? { field: null, message: 'the core failed' } : undefined);
    expect(repairParams(p, check, defaults, notices)).toEqual(defaults);
    expect(notices.map((n) => n.field)).toEqual(['parameters', 'link']);
  });

  it('leaves parameters the check accepts as they are, with no notice', () => {
    const notices: LinkNotice[] = [];
    const p = { ...structuredClone(defaults), seed: 3 };
    expect(repairParams(p, validateParams, defaults, notices)).toEqual(p);
    expect(notices).toEqual([]);
  });
});
