// Adding, duplicating and deleting emitters: pure edits of Params that keep the scene within its
// emitter count and keep the selection on the emitter the user is working on.
import { beforeAll, describe, expect, it } from 'vitest';
import { defaultParams } from '../src/core/billow';
import type { EmitterParams, Params } from '../src/core/billow';
import { addEmitter, deleteEmitter, DUPLICATE_OFFSET, duplicateEmitter } from '../src/editor/emitter-edits';
import type { EmitterEdit } from '../src/editor/emitter-edits';
import type { Bounds } from '../src/editor/view-transform';
import { loadTestCore } from './load-core';

/** A small maximum keeps the fixtures short; the functions take it as given. */
const MAX = 3;
/** A pattern 1 m wide centred on u = 0: a new emitter starts above u = 0. */
const BOUNDS: Bounds = [-0.5, -1, 0.5, 0];

let base: Params;

beforeAll(() => {
  loadTestCore();
  base = defaultParams();
});

/** `base` with emitters at these origins, each otherwise the default emitter. */
function scene(...origins: [number, number][]): Params {
  const p = structuredClone(base);
  p.emitters = origins.map((origin) => ({ ...structuredClone(base.emitters[0]), origin }));
  return p;
}

function accepted(edit: EmitterEdit): { params: Params; selected: number } {
  if ('refused' in edit) throw new Error(`refused: ${edit.refused}`);
  return edit;
}

function origins(p: Params): [number, number][] {
  return p.emitters.map((e) => e.origin);
}

describe('addEmitter', () => {
  const newEmitter = (): EmitterParams => ({ ...structuredClone(base.emitters[0]), origin: [9, 0.2] });

  it('adds the new emitter above the middle of the pattern and selects it', () => {
    const before = scene([0.3, 0.2]);
    const edit = accepted(addEmitter(before, { newEmitter: newEmitter(), patternBounds: BOUNDS, maxEmitters: MAX }));
    // u from the pattern's middle, v from the new emitter's own origin.
    expect(origins(edit.params)).toEqual([
      [0.3, 0.2],
      [0, 0.2],
    ]);
    expect(edit.selected).toBe(1);
    expect(origins(before)).toEqual([[0.3, 0.2]]); // the input is left as it was
  });

  it('moves along until no other arrow starts there', () => {
    // The middle (u = 0) and the next place (u = 0.1) are taken; u = 0.2 is free.
    const before = scene([0, 0.2], [DUPLICATE_OFFSET, 0.2]);
    const edit = accepted(addEmitter(before, { newEmitter: newEmitter(), patternBounds: BOUNDS, maxEmitters: MAX }));
    expect(edit.params.emitters[2].origin).toEqual([0.2, 0.2]);
  });

  it('refuses to go past the maximum', () => {
    const full = scene([0, 0], [0.1, 0], [0.2, 0]);
    const edit = addEmitter(full, { newEmitter: newEmitter(), patternBounds: BOUNDS, maxEmitters: MAX });
    expect(edit).toEqual({ refused: 'A scene has at most 3 emitters.' });
    expect(full.emitters).toHaveLength(MAX);
  });
});

describe('duplicateEmitter', () => {
  it('copies the selected emitter beside it, so it does not sit on the original, and selects the copy', () => {
    const before = scene([0, 0], [0.2, -0.3]);
    before.emitters[1].spacing = 0.123;
    const edit = accepted(duplicateEmitter(before, 1, { maxEmitters: MAX }));
    expect(edit.params.emitters).toHaveLength(3);
    const copy = edit.params.emitters[2];
    // DUPLICATE_OFFSET along u, to the mm: 0.2 + 0.1 = 0.30000000000000004 reads 0.3.
    expect(copy.origin).toEqual([0.3, -0.3]);
    expect({ ...copy, origin: before.emitters[1].origin }).toEqual(before.emitters[1]);
    expect(edit.selected).toBe(2);
    expect(before.emitters).toHaveLength(2);
  });

  it('copies the last emitter when the selection is past the end', () => {
    const edit = accepted(duplicateEmitter(scene([0, 0], [0.5, 0]), 7, { maxEmitters: MAX }));
    expect(edit.params.emitters[2].origin).toEqual([0.6, 0]);
  });

  it('refuses to go past the maximum', () => {
    const edit = duplicateEmitter(scene([0, 0], [0.1, 0], [0.2, 0]), 0, { maxEmitters: MAX });
    expect(edit).toEqual({ refused: 'A scene has at most 3 emitters.' });
  });
});

describe('deleteEmitter', () => {
  it('deletes the selected emitter and selects the one that takes its place', () => {
    const before = scene([0, 0], [0.1, 0], [0.2, 0]);
    const edit = accepted(deleteEmitter(before, 1));
    expect(origins(edit.params)).toEqual([
      [0, 0],
      [0.2, 0],
    ]);
    expect(edit.selected).toBe(1);
    expect(before.emitters).toHaveLength(3);
  });

  it('selects the new last emitter after deleting the last one', () => {
    const edit = accepted(deleteEmitter(scene([0, 0], [0.1, 0], [0.2, 0]), 2));
    expect(origins(edit.params)).toEqual([
      [0, 0],
      [0.1, 0],
    ]);
    expect(edit.selected).toBe(1);
  });

  it('keeps the last emitter: a scene needs one', () => {
    const edit = deleteEmitter(scene([0, 0]), 0);
    expect(edit).toEqual({ refused: 'A scene needs at least one emitter, so the last one stays.' });
  });
});
