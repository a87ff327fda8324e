// The crest gestures' geometry and their drag handlers, driven with a frame of the real core: a
// press selects the peak and makes no edit, a drag makes one edit of that peak at that frame, one
// undo group per drag; Shift at the press raises instead of moving; the rim handle widens.
import { beforeAll, describe, expect, it } from 'vitest';
import { Billow, defaultParams, validateParams } from '../src/core/billow';
import type { Params } from '../src/core/billow';
import { CREST_EDIT_LIMITS, crestEditsOf } from '../src/editor/crest-edits';
import {
  createCrestDragHandlers,
  findShownPeak,
  heightChange,
  moveChange,
  peakUnder,
  RISE_PER_PX,
  shownPeak,
  weightChange,
  weightHandle,
} from '../src/editor/crest-handles';
import type { PeakRef } from '../src/editor/crest-edits';
import type { ShownPeak } from '../src/editor/crest-handles';
import { readPatternFrame } from '../src/editor/pattern-data';
import type { PatternFrame } from '../src/editor/pattern-data';
import { loadTestCore } from './load-core';

const FRAME = 90;
let frame: PatternFrame;
let params: Params;

beforeAll(() => {
  loadTestCore();
  params = defaultParams();
  const billow = new Billow(params);
  billow.seek(FRAME);
  frame = readPatternFrame(billow, params.emitters, params.frameRate);
  billow.dispose();
});

function peaksOf(f: PatternFrame): ShownPeak[] {
  const out: ShownPeak[] = [];
  for (let n = 0; shownPeak(f, n); n++) out.push(shownPeak(f, n)!);
  return out;
}

describe('shownPeak', () => {
  it('reads every peak of a frame with its emitter, key, life and a unit travel across its ridge', () => {
    const peaks = peaksOf(frame);
    expect(peaks.length).toBeGreaterThan(3);
    const names = new Set(peaks.map((p) => `${p.ref.emitter}.${p.ref.peak}`));
    expect(names.size, 'no two peaks share a name').toBe(peaks.length);
    for (const [n, p] of peaks.entries()) {
      expect(p.ref.emitter).toBeGreaterThanOrEqual(0);
      expect(Number.isInteger(p.ref.peak)).toBe(true);
      expect(p.life).toBeGreaterThanOrEqual(0);
      expect(p.life).toBeLessThanOrEqual(1);
      expect(Math.hypot(...p.travel)).toBeCloseTo(1, 5);
      expect(findShownPeak(frame, p.ref)).toBe(n);
    }
    // The default emitters blow straight down the pattern (−v): their crests travel along it.
    expect(Math.abs(peaks[0].travel[1])).toBeCloseTo(1, 3);
    expect(shownPeak(frame, peaks.length)).toBeUndefined();
    expect(shownPeak(frame, -1)).toBeUndefined();
    expect(findShownPeak(frame, { emitter: 0, peak: 1e9 })).toBe(-1);
  });

  it('finds the crest a point of the pattern lies deepest inside, and none outside every crest', () => {
    for (const [n, p] of peaksOf(frame).entries()) expect(peakUnder(frame, p.u, p.v)).toBe(n);
    expect(peakUnder(frame, 100, 100)).toBe(-1);
    // Two crests overlapping: a small one at u = 0 (weight 0.1) and a big one at u = 0.3 (0.3).
    // At u = 0.08 the point is 0.8 of the small one's size in, and 0.73 of the big one's.
    const two: PatternFrame = {
      ...frame,
      peaks: new Float32Array([0, 0, 0.05, 0.1, 0, 1, 0, 0.3, 0, 0.05, 0.3, 1, 1, 0]),
      peakKeys: new Float64Array([7, 1, 8, 1]),
    };
    expect(peakUnder(two, 0.08, 0)).toBe(1);
    expect(peakUnder(two, 0.05, 0)).toBe(0);
    // A ridged crest (ratio 3 across its travel) reaches three times as far along its ridge.
    const ridged: PatternFrame = { ...two, peaks: new Float32Array([0, 0, 0.05, 0.1, 0, 0, 3]), peakKeys: new Float64Array([7, 1]) };
    expect(peakUnder(ridged, 0, 0.25)).toBe(0);
    expect(peakUnder(ridged, 0.25, 0)).toBe(-1);
  });

  it('puts the weight handle on the crest’s rim ahead along its travel', () => {
    const p = peaksOf(frame)[0];
    const [u, v] = weightHandle(p);
    expect(Math.hypot(u - p.u, v - p.v)).toBeCloseTo(p.weight, 6);
    expect((u - p.u) * p.travel[0] + (v - p.v) * p.travel[1]).toBeCloseTo(p.weight, 6);
  });
});

describe('the gestures’ changes', () => {
  const peak: ShownPeak = { ref: { emitter: 0, peak: 3 }, u: 0.2, v: 0.5, height: 0.04, weight: 0.25, life: 0.5, travel: [0, -1] };

  it('moves by the pointer’s travel, raises by RISE_PER_PX a pixel (over the life), widens to the pointer', () => {
    expect(moveChange({ u: 0.2, v: 0.5 }, { u: 0.25, v: 0.4 }).offset).toEqual([0.25 - 0.2, 0.4 - 0.5]);
    expect(heightChange(peak, 100).height).toBeCloseTo((100 * RISE_PER_PX) / 0.5, 12);
    expect(weightChange(peak, { u: 0.2, v: 0.5 - 0.3 }).weight).toBeCloseTo(0.05, 12);
  });
});

/** A host over `frame` that records what the handlers ask for. */
function recordingHost(start: Params) {
  const log = {
    requests: [] as { params: Params; group: string }[],
    ends: 0,
    selected: [] as PeakRef[],
    refusals: [] as string[],
  };
  const handlers = createCrestDragHandlers({
    params: () => structuredClone(start),
    frame: () => FRAME,
    peak: (index) => shownPeak(frame, index),
    blend: () => 15,
    select: (ref) => log.selected.push(ref),
    requestParams: (next, group) => log.requests.push({ params: next, group }),
    endGesture: () => log.ends++,
    refused: (message) => log.refusals.push(message),
  });
  return { handlers, log };
}

function press(shift = false): PointerEvent {
  return { shiftKey: shift, clientY: 300 } as PointerEvent;
}

describe('createCrestDragHandlers', () => {
  it('selects the peak on a press and makes no edit without a move', () => {
    const { handlers, log } = recordingHost(params);
    const p = peaksOf(frame)[1];
    handlers.peak.start({ kind: 'peak', index: 1 }, { u: p.u, v: p.v }, press());
    handlers.peak.end();
    expect(log.selected).toEqual([p.ref]);
    expect(log.requests).toEqual([]);
    expect(log.ends).toBe(0);
  });

  it('makes one edit of the peak at the frame shown, restated on every move, one group a drag', () => {
    const { handlers, log } = recordingHost(params);
    const p = peaksOf(frame)[2];
    const grab = { u: p.u + 0.01, v: p.v };
    handlers.peak.start({ kind: 'peak', index: 2 }, grab, press());
    handlers.peak.move({ u: grab.u + 0.02, v: grab.v }, press());
    handlers.peak.move({ u: grab.u + 0.05, v: grab.v - 0.03 }, press());
    handlers.peak.end();
    expect(log.requests).toHaveLength(2);
    expect(new Set(log.requests.map((r) => r.group)).size).toBe(1);
    expect(log.ends).toBe(1);
    const last = log.requests[1].params;
    expect(validateParams(last)).toBeUndefined();
    const edits = crestEditsOf(last);
    expect(edits).toHaveLength(1);
    expect(edits[0]).toMatchObject({ emitter: p.ref.emitter, peak: p.ref.peak, frame: FRAME, blend: 15, height: 0, weight: 0 });
    expect(edits[0].offset[0]).toBeCloseTo(0.05, 6);
    expect(edits[0].offset[1]).toBeCloseTo(-0.03, 6);

    // The next drag is another undo group.
    handlers.peak.start({ kind: 'peak', index: 2 }, grab, press());
    handlers.peak.move({ u: grab.u, v: grab.v + 0.01 }, press());
    handlers.peak.end();
    expect(log.requests[2].group).not.toBe(log.requests[0].group);
  });

  it('raises the peak when Shift is held at the press, and leaves it in place', () => {
    const { handlers, log } = recordingHost(params);
    const p = peaksOf(frame)[0];
    handlers.peak.start({ kind: 'peak', index: 0 }, { u: p.u, v: p.v }, press(true));
    handlers.peak.move({ u: p.u + 0.2, v: p.v }, { shiftKey: true, clientY: 300 - 80 } as PointerEvent);
    handlers.peak.end();
    const [edit] = crestEditsOf(log.requests[0].params);
    expect(edit.offset).toEqual([0, 0]);
    expect(edit.height).toBeCloseTo((80 * RISE_PER_PX) / p.life, 6);
  });

  it('widens the crest to the pointer from the weight handle', () => {
    const { handlers, log } = recordingHost(params);
    const p = peaksOf(frame)[0];
    const [hu, hv] = weightHandle(p);
    handlers.weight.start({ kind: 'crest-weight', index: 0 }, { u: hu, v: hv }, press());
    handlers.weight.move({ u: p.u + p.travel[0] * (p.weight + 0.04), v: p.v + p.travel[1] * (p.weight + 0.04) }, press());
    handlers.weight.end();
    const [edit] = crestEditsOf(log.requests[0].params);
    expect(edit.weight).toBeCloseTo(0.04, 5);
    expect(edit.offset).toEqual([0, 0]);
  });

  it('refuses a new edit when the scene holds the most, and says so', () => {
    const full = structuredClone(params);
    full.crestEdits = Array.from({ length: CREST_EDIT_LIMITS.maxEdits }, (_, i) => ({
      emitter: 0,
      peak: 1000 + i,
      frame: 0,
      blend: 1,
      offset: [0, 0] as [number, number],
      height: 0,
      weight: 0,
    }));
    const { handlers, log } = recordingHost(full);
    const p = peaksOf(frame)[0];
    handlers.peak.start({ kind: 'peak', index: 0 }, { u: p.u, v: p.v }, press());
    handlers.peak.move({ u: p.u + 0.1, v: p.v }, press());
    handlers.peak.move({ u: p.u + 0.2, v: p.v }, press());
    handlers.peak.end();
    expect(log.requests).toEqual([]);
    expect(log.refusals).toHaveLength(1);
    expect(log.refusals[0]).toContain(`at most ${CREST_EDIT_LIMITS.maxEdits} crest edits`);
    expect(log.ends).toBe(0);
  });
});
