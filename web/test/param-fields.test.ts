// The panel's field mapping over the real core's defaults and limits.
import { beforeAll, describe, expect, it } from 'vitest';
import { defaultParams, paramLimits, validateParams } from '../src/core/billow';
import type { ParamLimits, Params } from '../src/core/billow';
import { describeFields, humanise, readField, writeField } from '../src/ui/param-fields';
import type { FieldSpec } from '../src/ui/param-fields';
import { loadTestCore } from './load-core';

let params: Params;
let limits: ParamLimits;
let fields: FieldSpec[];

beforeAll(() => {
  loadTestCore();
  params = defaultParams();
  limits = paramLimits();
  fields = describeFields(params, limits);
});

function field(id: string): FieldSpec {
  const f = fields.find((x) => x.id === id);
  if (!f) throw new Error(`no field ${id} in ${fields.map((x) => x.id).join(', ')}`);
  return f;
}

describe('describeFields', () => {
  it('gives every Params field a control, the tracks of keys and the clip excepted', () => {
    const covered = new Set(fields.map((f) => String(f.path[0])));
    // The clip has the panel's character picker, whose choices are the avatar's clips.
    for (const key of Object.keys(params).filter((k) => k !== 'tracks' && k !== 'clip')) expect(covered, key).toContain(key);
    expect(covered).not.toContain('clip');
    // The tracks are shown by key buttons and timeline marks, never as a field of their own, even
    // when they hold keys.
    const keyed = { ...params, tracks: [{ field: 'fill', keys: [{ frame: 0, value: [0.5], ease: 'smooth' as const }] }] };
    expect(describeFields(keyed, limits).filter((f) => f.path[0] === 'tracks')).toEqual([]);
    params.emitters.forEach((emitter, i) => {
      for (const key of Object.keys(emitter)) {
        expect(
          fields.some((f) => f.path[1] === i && f.path[2] === key),
          `emitters[${i}].${key}`,
        ).toBe(true);
      }
    });
  });

  it('shows [min, max] pairs as two controls with the core limits', () => {
    const lo = field('emitters.0.height.min');
    const hi = field('emitters.0.height.max');
    expect(lo.kind).toBe('range-min');
    expect(hi.kind).toBe('range-max');
    expect(lo.min).toBe(limits.fields['emitters[].height'].min);
    expect(hi.max).toBe(limits.fields['emitters[].height'].max);
    expect(lo.group).toBe('Wind/Emitter 1');
  });

  it('uses a number box, not a slider, for a u32 seed', () => {
    expect(field('seed').slider).toBe(false);
    expect(field('pinRadius').slider).toBe(true);
  });

  it('offers the profiles the core lists, each of which it accepts', () => {
    const profile = field('profile');
    expect(profile.kind).toBe('enum');
    expect(profile.options).toEqual(['smooth', 'paper']);
    for (const option of profile.options ?? []) {
      expect(validateParams({ ...params, profile: option as Params['profile'] })).toBeUndefined();
    }
  });

  it('takes labels and groups from the core', () => {
    expect(field('collision')).toMatchObject({ kind: 'boolean', label: 'Body collision', group: 'Cape' });
    expect(field('prerollFrames')).toMatchObject({ label: 'Pre-roll', unit: 'frames', group: 'Animation' });
    expect(field('timeSmoothing').group).toBe('Motion');
    // Every field lands in a group the core names: none falls through to "More".
    expect(fields.filter((f) => f.group === 'More').map((f) => f.id)).toEqual([]);
  });

  it('keeps a pair ordered when one end passes the other', () => {
    const lo = field('emitters.0.weight.min');
    const next = writeField(params, lo, 0.9);
    expect(next.emitters[0].weight).toEqual([0.9, 0.9]);
    expect(params.emitters[0].weight[0]).not.toBe(0.9); // the input is not mutated
  });

  it('edits a direction as an angle and reads it back', () => {
    const angle = field('emitters.0.direction');
    expect(readField(params, angle)).toBeCloseTo(-90, 6); // the default wind blows down the cape
    const next = writeField(params, angle, 0);
    expect(next.emitters[0].direction).toEqual([1, 0]);
    expect(readField(next, angle)).toBe(0);
    expect(validateParams(next)).toBeUndefined();
  });

  it('shows an angle without float noise', () => {
    const angle = field('emitters.0.direction');
    const tilted = structuredClone(params);
    tilted.emitters[0].direction = [0.2, -1]; // atan2 = -78.690067…°
    expect(readField(tilted, angle)).toBe(-78.69);
  });

  it('reads back what it writes for every field', () => {
    for (const f of fields) {
      if (f.kind === 'enum' || f.kind === 'text' || f.kind === 'boolean') continue;
      const value = readField(params, f) as number;
      expect(readField(writeField(params, f, value), f), f.id).toBeCloseTo(value, 9);
    }
  });

  it('handles fields a later core adds', () => {
    const extended = { ...params, gusts: { strength: 0.5, enabled: true }, loop: false } as Params;
    const strengthLimit = {
      path: 'gusts.strength',
      min: 0,
      max: 1,
      increment: 0.01,
      integer: false,
      label: 'Strength',
      unit: '',
      group: 'Motion',
    };
    const more = describeFields(extended, {
      fields: { 'gusts.strength': strengthLimit },
      choices: {},
      maxEmitters: 8,
      keyable: [],
      maxKeys: 256,
      maxKeyFrame: 20000,
      crestEdits: { maxEdits: 256, maxBlend: 1000, maxOffset: 2, maxHeight: 0.5, maxWeight: 3 },
    });
    const strength = more.find((f) => f.id === 'gusts.strength');
    expect(strength).toMatchObject({ kind: 'number', slider: true, min: 0, max: 1, label: 'Strength', group: 'Motion' });
    expect(more.find((f) => f.id === 'gusts.enabled')?.kind).toBe('boolean');
    expect(more.find((f) => f.id === 'loop')?.kind).toBe('boolean');
  });

  it('humanises camelCase keys', () => {
    expect(humanise('pinRadius')).toBe('Pin radius');
    expect(humanise('seed')).toBe('Seed');
  });
});
