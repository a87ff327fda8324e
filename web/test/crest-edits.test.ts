// Crest edits as the app makes them: pure edits of Params the core accepts, amounts clamped to its
// limits, an emitter's deletion taking its edits and re-indexing later emitters' ones.
import { beforeAll, describe, expect, it } from 'vitest';
import { defaultParams, paramLimits, presets, validateParams } from '../src/core/billow';
import type { Params } from '../src/core/billow';
import {
  addCrestChange,
  crestEditActs,
  CREST_EDIT_LIMITS,
  crestEditsOf,
  crestEditTitle,
  findCrestEdit,
  heightForRise,
  missingCrestEditsNotice,
  nearestActingEdit,
  removeCrestEdit,
  setCrestEditBlend,
  setCrestEditValues,
} from '../src/editor/crest-edits';
import { deleteEmitter } from '../src/editor/emitter-edits';
import type { EmitterEdit } from '../src/editor/emitter-edits';
import { loadTestCore } from './load-core';

let base: Params;

beforeAll(() => {
  loadTestCore();
  base = defaultParams();
  base.emitters = [0, 1, 2].map((i) => ({ ...structuredClone(base.emitters[0]), origin: [i * 0.2 - 0.2, 0.3] }));
});

function added(result: ReturnType<typeof addCrestChange>): { params: Params; index: number } {
  if ('refused' in result) throw new Error(`refused: ${result.refused}`);
  return result;
}

function deleted(edit: EmitterEdit): { params: Params } {
  if ('refused' in edit) throw new Error(`refused: ${edit.refused}`);
  return edit;
}

describe('setCrestEditValues', () => {
  it('sets the amounts given exactly, keeps the others, and makes the edit when there is none', () => {
    const place = { emitter: 0, peak: 4, frame: 50 };
    const made = added(setCrestEditValues(base, place, { height: 0.03 }, 20));
    expect(crestEditsOf(made.params)).toEqual([{ ...place, blend: 20, offset: [0, 0], height: 0.03, weight: 0 }]);
    const moved = added(setCrestEditValues(made.params, place, { offset: [0.1, 0.3], blend: 7 }, 20));
    expect(crestEditsOf(moved.params)).toEqual([{ ...place, blend: 7, offset: [0.1, 0.3], height: 0.03, weight: 0 }]);
    expect(validateParams(moved.params)).toBeUndefined();
  });

  it('clamps to the core limits, keeps a micrometre, and reads what is not a number as none', () => {
    const place = { emitter: 0, peak: 4, frame: 50 };
    const edit = crestEditsOf(
      added(setCrestEditValues(base, place, { offset: [9, 0.123456789], height: Number.NaN, weight: -7 }, 3)).params,
    )[0];
    expect(edit.offset).toEqual([CREST_EDIT_LIMITS.maxOffset, 0.123457]);
    expect(edit.height).toBe(0);
    expect(edit.weight).toBe(-CREST_EDIT_LIMITS.maxWeight);
  });
});

describe('crestEditActs and nearestActingEdit', () => {
  it('holds in full at the edit’s frame, blends within its blend, and wraps round a loop', () => {
    const edit = { emitter: 0, peak: 1, frame: 2, blend: 5, offset: [0, 0] as [number, number], height: 0, weight: 0 };
    expect(crestEditActs(edit, 2, 0)).toBe('full');
    expect(crestEditActs(edit, 6, 0)).toBe('blend');
    expect(crestEditActs(edit, 7, 0)).toBeUndefined();
    expect(crestEditActs(edit, 98, 0)).toBeUndefined();
    expect(crestEditActs(edit, 98, 100)).toBe('blend');
  });

  it('names the frame of the peak’s nearest edit that reaches the frame shown', () => {
    const a = added(addCrestChange(base, { emitter: 1, peak: 3, frame: 40 }, { height: 0.01 }, 10)).params;
    const b = added(addCrestChange(a, { emitter: 1, peak: 3, frame: 55 }, { height: 0.01 }, 10)).params;
    const c = added(addCrestChange(b, { emitter: 2, peak: 3, frame: 47 }, { height: 0.01 }, 10)).params;
    expect(nearestActingEdit(c, { emitter: 1, peak: 3 }, 46, 0)).toBe(40);
    expect(nearestActingEdit(c, { emitter: 1, peak: 3 }, 49, 0)).toBe(55);
    expect(nearestActingEdit(c, { emitter: 1, peak: 3 }, 70, 0)).toBeUndefined();
    expect(nearestActingEdit(c, { emitter: 0, peak: 3 }, 47, 0)).toBeUndefined();
  });
});

describe('CREST_EDIT_LIMITS', () => {
  it('are the limits the core checks', () => {
    expect(CREST_EDIT_LIMITS).toEqual(paramLimits().crestEdits);
  });
});

describe('addCrestChange', () => {
  it('makes an edit with the blend given, then adds to it at the same frame', () => {
    const place = { emitter: 1, peak: 37, frame: 120 };
    const first = added(addCrestChange(base, place, { offset: [0.05, -0.02] }, 12));
    expect(crestEditsOf(first.params)).toEqual([{ ...place, blend: 12, offset: [0.05, -0.02], height: 0, weight: 0 }]);
    const second = added(addCrestChange(first.params, place, { offset: [0.01, 0.02], height: 0.01, weight: 0.03 }, 30));
    expect(second.index).toBe(0);
    const [edit] = crestEditsOf(second.params);
    expect(edit.blend).toBe(12);
    expect(edit.offset[0]).toBeCloseTo(0.06, 12);
    expect(edit.offset[1]).toBeCloseTo(0, 12);
    expect(edit.height).toBe(0.01);
    expect(edit.weight).toBe(0.03);
    expect(validateParams(second.params)).toBeUndefined();
    expect(crestEditsOf(base)).toEqual([]);
  });

  it('keeps edits of the same peak at other frames apart', () => {
    const a = added(addCrestChange(base, { emitter: 0, peak: 5, frame: 60 }, { height: 0.01 }, 12));
    const b = added(addCrestChange(a.params, { emitter: 0, peak: 5, frame: 90 }, { height: 0.02 }, 12));
    expect(crestEditsOf(b.params).map((e) => e.frame)).toEqual([60, 90]);
    expect(findCrestEdit(b.params, { emitter: 0, peak: 5, frame: 90 })).toBe(1);
    expect(validateParams(b.params)).toBeUndefined();
  });

  it('clamps every amount and the blend to the core limits', () => {
    const { params } = added(addCrestChange(base, { emitter: 2, peak: 1, frame: 10 }, { offset: [5, -5], height: 3, weight: -9 }, 5000));
    const [edit] = crestEditsOf(params);
    expect(edit).toMatchObject({ offset: [2, -2], height: 0.5, weight: -3, blend: CREST_EDIT_LIMITS.maxBlend });
    expect(validateParams(params)).toBeUndefined();
    expect(crestEditsOf(setCrestEditBlend(params, 0, 0))[0].blend).toBe(1);
    expect(crestEditsOf(setCrestEditBlend(params, 0, Number.NaN))[0].blend).toBe(12);
  });

  it('refuses a new edit past the most a scene holds, and still adds to an existing one', () => {
    let p = base;
    for (let i = 0; i < CREST_EDIT_LIMITS.maxEdits; i++)
      p = added(addCrestChange(p, { emitter: 0, peak: i, frame: 0 }, { weight: 0.01 }, 1)).params;
    expect(addCrestChange(p, { emitter: 0, peak: 999, frame: 0 }, { weight: 0.01 }, 1)).toHaveProperty('refused');
    expect(addCrestChange(p, { emitter: 0, peak: 3, frame: 0 }, { weight: 0.01 }, 1)).toHaveProperty('index', 3);
  });
});

describe('removing and naming edits', () => {
  it('removes one edit, and leaves the field out when none is left', () => {
    const a = added(addCrestChange(base, { emitter: 0, peak: 1, frame: 10 }, { height: 0.01 }, 12)).params;
    const b = added(addCrestChange(a, { emitter: 1, peak: 2, frame: 20 }, { height: 0.01 }, 12)).params;
    expect(crestEditsOf(removeCrestEdit(b, 0)).map((e) => e.peak)).toEqual([2]);
    expect(Object.hasOwn(removeCrestEdit(a, 0), 'crestEdits')).toBe(false);
  });

  it('names edits from 1 in titles and in the notice for missing peaks', () => {
    const a = added(addCrestChange(base, { emitter: 0, peak: 37, frame: 120 }, { height: 0.01 }, 12)).params;
    expect(crestEditTitle(crestEditsOf(a)[0])).toBe('Frame 120: crest edit, emitter 1 peak 37 (blend 12)');
    expect(missingCrestEditsNotice(a, [0])).toBe(
      'crest edit at frame 120 (emitter 1, peak 37) edits nothing: its peak is not alive at that frame under these parameters',
    );
    expect(missingCrestEditsNotice(a, [])).toBeUndefined();
    expect(missingCrestEditsNotice(a, [7])).toBeUndefined();
  });

  it('asks for the height that raises a fading peak as far as the pointer moved', () => {
    expect(heightForRise(0.01, 0.5)).toBeCloseTo(0.02, 12);
    expect(heightForRise(0.01, 0)).toBe(0);
  });
});

describe('deleting an emitter', () => {
  it('drops its edits and moves later emitters’ edits down', () => {
    let p = base;
    for (const emitter of [0, 1, 2]) p = added(addCrestChange(p, { emitter, peak: 10 + emitter, frame: 30 }, { height: 0.01 }, 12)).params;
    const edit = deleted(deleteEmitter(p, 1));
    expect(crestEditsOf(edit.params).map((e) => [e.emitter, e.peak])).toEqual([
      [0, 10],
      [1, 12],
    ]);
    expect(validateParams(edit.params)).toBeUndefined();
  });

  it('leaves the field out when the deleted emitter held the only edits', () => {
    const p = added(addCrestChange(base, { emitter: 2, peak: 1, frame: 30 }, { height: 0.01 }, 12)).params;
    const edit = deleted(deleteEmitter(p, 2));
    expect(Object.hasOwn(edit.params, 'crestEdits')).toBe(false);
  });
});

describe('presets', () => {
  it('carry no crest edits, so choosing one clears them', () => {
    for (const preset of presets()) expect(crestEditsOf(preset.params)).toEqual([]);
  });
});
