// Keys as the app edits them (keys/track-edits.ts), over the real core's defaults and limits: the key
// button's states and clicks, auto-key, the timeline marks' edits, and the tracks following the
// emitters they key. Every result is checked by the core too: an edit that made parameters the core
// refuses would be lost in the app.
import { beforeAll, describe, expect, it } from 'vitest';
import { defaultParams, paramLimits, paramsAtFrame, validateParams } from '../src/core/billow';
import type { ParamLimits, Params, Track } from '../src/core/billow';
import { addEmitter, deleteEmitter, duplicateEmitter } from '../src/editor/emitter-edits';
import {
  autoKey,
  describeRefusal,
  fieldLabel,
  keyButtonState,
  keyButtonTitle,
  keyMarks,
  moveKeysAt,
  removeKeysAt,
  setEaseAt,
  setKey,
  toggleKey,
  trackFieldAt,
  tracksOfEmitters,
} from '../src/keys/track-edits';
import { loadTestCore } from './load-core';

let defaults: Params;
let limits: ParamLimits;

beforeAll(() => {
  loadTestCore();
  defaults = defaultParams();
  limits = paramLimits();
});

function withTracks(tracks: Track[], emitters = 3): Params {
  const p = structuredClone(defaults);
  while (p.emitters.length < emitters) p.emitters.push({ ...structuredClone(p.emitters[0]), origin: [p.emitters.length * 0.2, 1.2] });
  p.emitters.length = emitters;
  p.tracks = tracks;
  return p;
}

function key(frame: number, value: number[], ease: 'constant' | 'linear' | 'smooth' = 'smooth') {
  return { frame, value, ease };
}

/** An edit's parameters; a refusal fails the test with its reason. */
function applied(edit: { params: Params } | { refused: string }): Params {
  if ('refused' in edit) throw new Error(`refused: ${edit.refused}`);
  return edit.params;
}

/** The core accepts it (the edits must never make parameters the app cannot apply). */
function accepted(p: Params): Params {
  expect(validateParams(p)).toBeUndefined();
  return p;
}

describe('the key button', () => {
  it('goes unkeyed → keyed with a key here → keyed elsewhere, and says what a click does', () => {
    const p = structuredClone(defaults);
    expect(keyButtonState(p, 'fill', 0)).toBe('unkeyed');
    const keyed = accepted(toggleKey(p, p, 'fill', 0));
    expect(keyed.tracks).toEqual([{ field: 'fill', keys: [key(0, [p.fill])] }]);
    expect(keyButtonState(keyed, 'fill', 0)).toBe('on-key');
    expect(keyButtonState(keyed, 'fill', 60)).toBe('keyed');
    expect(keyButtonState(keyed, 'wander', 0)).toBe('unkeyed');
    expect(keyButtonTitle('unkeyed', 0)).toMatch(/^Key this field at frame 0/);
    expect(keyButtonTitle('keyed', 60)).toMatch(/^Add a key at frame 60/);
    expect(keyButtonTitle('on-key', 60)).toMatch(/^Remove the key at frame 60/);
  });

  it('adds a key holding the value shown at the frame, in frame order', () => {
    const p = accepted(withTracks([{ field: 'emitters[1].height', keys: [key(0, [0.01, 0.02]), key(100, [0.03, 0.05])] }]));
    const shown = paramsAtFrame(p, 50);
    const next = accepted(toggleKey(p, shown, 'emitters[1].height', 50));
    expect(next.tracks[0].keys.map((k) => k.frame)).toEqual([0, 50, 100]);
    expect(next.tracks[0].keys[1].value).toEqual(shown.emitters[1].height);
    // Strictly between the two keys (smooth): the value shown, not either key's.
    expect(shown.emitters[1].height[0]).toBeGreaterThan(0.01);
    expect(shown.emitters[1].height[0]).toBeLessThan(0.03);
  });

  it('removes the key here; the last key removes the track and leaves the value it showed', () => {
    const p = accepted(withTracks([{ field: 'fill', keys: [key(0, [0.2]), key(60, [0.9])] }]));
    const one = accepted(toggleKey(p, paramsAtFrame(p, 60), 'fill', 60));
    expect(one.tracks).toEqual([{ field: 'fill', keys: [key(0, [0.2])] }]);
    const none = accepted(toggleKey(one, paramsAtFrame(one, 0), 'fill', 0));
    expect(none.tracks).toEqual([]);
    expect(none.fill).toBe(0.2);
  });

  it('knows which panel fields can be keyed, and names them', () => {
    expect(trackFieldAt(['fill'], limits)).toBe('fill');
    expect(trackFieldAt(['emitters', 2, 'origin'], limits)).toBe('emitters[2].origin');
    expect(trackFieldAt(['emitters', 0, 'jitter'], limits)).toBeUndefined();
    expect(trackFieldAt(['seed'], limits)).toBeUndefined();
    expect(fieldLabel('fill', limits)).toBe('Fill');
    expect(fieldLabel('emitters[0].speed', limits)).toBe('Emitter 1 speed');
  });
});

describe('auto-key', () => {
  it('keys a keyed field at the frame and leaves its own value; an unkeyed field changes its own value', () => {
    const p = accepted(withTracks([{ field: 'fill', keys: [key(0, [0])] }]));
    const shown = paramsAtFrame(p, 60);
    const edited = { ...structuredClone(shown), fill: 1, wander: 7 };
    const next = accepted(autoKey(p, shown, edited, 60));
    expect(next.tracks).toEqual([{ field: 'fill', keys: [key(0, [0]), key(60, [1])] }]);
    expect(next.fill).toBe(p.fill);
    expect(next.wander).toBe(7);
  });

  it('updates the key at the frame, keeping its ease, for an emitter field dragged in the editor', () => {
    const p = accepted(withTracks([{ field: 'emitters[1].origin', keys: [key(0, [0.1, 1.2]), key(30, [0.3, 1.2], 'constant')] }]));
    const shown = paramsAtFrame(p, 30);
    const edited = structuredClone(shown);
    edited.emitters[1].origin = [0.5, 1.1];
    const next = accepted(autoKey(p, shown, edited, 30));
    expect(next.tracks[0].keys[1]).toEqual(key(30, [0.5, 1.1], 'constant'));
    expect(next.emitters[1].origin).toEqual(p.emitters[1].origin);
  });
});

describe('timeline marks', () => {
  const tracks = (): Track[] => [
    { field: 'fill', keys: [key(0, [0]), key(100, [1])] },
    { field: 'emitters[0].speed', keys: [key(100, [0.004]), key(150, [0.008])] },
  ];

  it('are one per key frame, shared by the tracks keyed there', () => {
    expect(keyMarks(withTracks(tracks()))).toEqual([
      { frame: 0, fields: ['fill'], ease: 'smooth' },
      { frame: 100, fields: ['fill', 'emitters[0].speed'], ease: 'smooth' },
      { frame: 150, fields: ['emitters[0].speed'], ease: 'smooth' },
    ]);
  });

  it('move every key of the mark, refusing a frame one of its tracks has a key at', () => {
    const p = withTracks(tracks());
    const moved = applied(moveKeysAt(p, 100, 120, (f) => fieldLabel(f, limits)));
    accepted(moved);
    expect(keyMarks(moved).map((m) => m.frame)).toEqual([0, 120, 150]);
    const past = applied(moveKeysAt(p, 100, 200, (f) => fieldLabel(f, limits)));
    // Moved past the next key: the keys stay in frame order.
    expect(past.tracks[1].keys.map((k) => k.frame)).toEqual([150, 200]);
    accepted(past);
    expect(moveKeysAt(p, 100, 150, (f) => fieldLabel(f, limits))).toEqual({ refused: 'Emitter 1 speed already has a key at frame 150.' });
  });

  it('set the ease of every key of the mark, and delete them', () => {
    const p = withTracks(tracks());
    const eased = accepted(setEaseAt(p, 100, 'constant'));
    expect(eased.tracks.map((t) => t.keys.find((k) => k.frame === 100)?.ease)).toEqual(['constant', 'constant']);
    expect(keyMarks(eased)[1].ease).toBe('constant');
    // A mark whose keys differ in ease shows none.
    const mixed = setKey(eased, 'emitters[0].speed', 0, [0.005]);
    expect(keyMarks(setEaseAt(mixed, 0, 'linear'))[0]).toEqual({ frame: 0, fields: ['fill', 'emitters[0].speed'], ease: 'linear' });
    expect(
      keyMarks({ ...mixed, tracks: [mixed.tracks[0], { ...mixed.tracks[1], keys: [key(0, [0.005], 'constant')] }] })[0].ease,
    ).toBeUndefined();
    const deleted = accepted(removeKeysAt(eased, 150));
    expect(deleted.tracks[1].keys.map((k) => k.frame)).toEqual([100]);
    const gone = accepted(removeKeysAt(deleted, 100));
    expect(gone.tracks).toEqual([{ field: 'fill', keys: [key(0, [0])] }]);
    expect(gone.emitters[0].speed).toBe(0.004);
  });

  it('set one key of a track without touching the others', () => {
    const p = setKey(withTracks(tracks()), 'fill', 50, [0.5]);
    expect(p.tracks[0].keys.map((k) => k.frame)).toEqual([0, 50, 100]);
    accepted(p);
  });
});

describe('a refused edit', () => {
  it('names the keyed field when the core blames a key: a loop shorter than a key’s frame', () => {
    const p = withTracks([
      { field: 'wander', keys: [key(0, [1])] },
      { field: 'emitters[1].speed', keys: [key(0, [0.004]), key(100, [0.006])] },
    ]);
    const shorter = { ...p, loopFrames: 50 };
    const error = validateParams(shorter);
    expect(error?.field).toBe('tracks[1].keys[1].frame');
    expect(describeRefusal(error!, shorter, limits)).toBe("Emitter 2 speed keys: 100 is past the loop's end (50)");
    // Any other refusal is the core's message as it is.
    const other = { field: 'fill', message: 'fill: 2 is outside [0, 1]' };
    expect(describeRefusal(other, p, limits)).toBe(other.message);
  });
});

describe('tracks follow their emitters', () => {
  const keyed = (): Params =>
    withTracks([
      { field: 'emitters[0].speed', keys: [key(0, [0.004])] },
      { field: 'emitters[1].origin', keys: [key(0, [0.2, 1.2]), key(40, [0.4, 1.2])] },
      { field: 'emitters[2].height', keys: [key(10, [0.01, 0.02])] },
      { field: 'wander', keys: [key(0, [3])] },
    ]);

  it('removing an emitter removes its tracks and re-indexes the later emitters’ tracks', () => {
    const edit = applied(deleteEmitter(keyed(), 1));
    accepted(edit);
    expect(edit.tracks.map((t) => t.field)).toEqual(['emitters[0].speed', 'emitters[1].height', 'wander']);
    expect(edit.tracks[1].keys).toEqual([key(10, [0.01, 0.02])]);
  });

  it('removing the last emitter keeps every other track as it was', () => {
    const edit = applied(deleteEmitter(keyed(), 2));
    accepted(edit);
    expect(edit.tracks.map((t) => t.field)).toEqual(['emitters[0].speed', 'emitters[1].origin', 'wander']);
  });

  it('a duplicate keeps the keys of the emitter it copies; a new emitter has none', () => {
    const dup = applied(duplicateEmitter(keyed(), 1, { maxEmitters: limits.maxEmitters }));
    accepted(dup);
    const copy = dup.tracks.find((t) => t.field === 'emitters[3].origin');
    expect(copy?.keys).toEqual(keyed().tracks[1].keys);
    const added = applied(
      addEmitter(keyed(), { newEmitter: defaults.emitters[0], patternBounds: [0, 0, 1, 1], maxEmitters: limits.maxEmitters }),
    );
    expect(added.tracks).toEqual(keyed().tracks);
  });

  it('fewer emitters keep only the tracks of those that remain', () => {
    expect(tracksOfEmitters(keyed().tracks, 1).map((t) => t.field)).toEqual(['emitters[0].speed', 'wander']);
  });
});
