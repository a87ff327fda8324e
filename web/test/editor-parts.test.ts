import { describe, expect, it } from 'vitest';
import { HitLayer } from '../src/editor/hit-layer';
import { uniqueEdges } from '../src/editor/wireframe';
import { MAX_STEPS_PER_TICK, PlaybackClock } from '../src/ui/playback-clock';

describe('HitLayer', () => {
  it('picks the highest priority, then the nearest centre', () => {
    const hits = new HitLayer();
    hits.addCircle(0, 0, 10, { kind: 'peak', index: 0 });
    hits.addCircle(4, 0, 10, { kind: 'peak', index: 1 });
    hits.addCircle(8, 0, 4, { kind: 'emitter-tip', index: 0 }, 10);
    expect(hits.pick(3, 0)).toEqual({ kind: 'peak', index: 1 });
    expect(hits.pick(1, 0)).toEqual({ kind: 'peak', index: 0 });
    expect(hits.pick(7, 0)).toEqual({ kind: 'emitter-tip', index: 0 });
    expect(hits.pick(50, 50)).toBeUndefined();
    hits.clear();
    expect(hits.pick(0, 0)).toBeUndefined();
  });
});

describe('uniqueEdges', () => {
  it('lists each edge of a mesh once', () => {
    // Two triangles sharing the edge 1–2: 5 distinct edges, not 6.
    const edges = uniqueEdges(new Uint32Array([0, 1, 2, 2, 1, 3]), 4);
    expect(edges.length).toBe(10);
    const pairs = new Set<string>();
    for (let i = 0; i < edges.length; i += 2) {
      expect(edges[i]).toBeLessThan(edges[i + 1]);
      pairs.add(`${edges[i]}-${edges[i + 1]}`);
    }
    expect(pairs).toEqual(new Set(['0-1', '1-2', '0-2', '1-3', '2-3']));
  });
});

describe('PlaybackClock', () => {
  it('steps whole frames at fps × speed and carries the fraction', () => {
    const clock = new PlaybackClock(30, 1);
    let frames = 0;
    for (let i = 0; i < 60; i++) frames += clock.advance(1 / 60); // one second at 60 Hz
    expect(frames).toBe(30);
    clock.speed = 0.5;
    frames = 0;
    for (let i = 0; i < 120; i++) frames += clock.advance(1 / 60);
    expect(frames).toBe(30);
  });

  it('drops time after a stall instead of racing to catch up', () => {
    const clock = new PlaybackClock(30, 1);
    expect(clock.advance(5)).toBe(MAX_STEPS_PER_TICK);
    expect(clock.advance(1 / 60)).toBe(0); // the backlog is gone (0.5 frame carried at most)
  });

  it('ignores nonsense durations', () => {
    const clock = new PlaybackClock(30, 1);
    expect(clock.advance(-1)).toBe(0);
    expect(clock.advance(Number.NaN)).toBe(0);
  });
});
