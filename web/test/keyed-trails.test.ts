// The keyed trails over the real core: which emitters get one, how many samples, where its key
// dots and ticks sit, and that the cache computes them again only when emitters or tracks change.
import { beforeAll, describe, expect, it } from 'vitest';
import { defaultParams } from '../src/core/billow';
import type { Params } from '../src/core/billow';
import { KeyedTrailCache, keyedTrails, MAX_TRAIL_SAMPLES, trailKeyFrames, trailStep } from '../src/editor/keyed-trails';
import { loadTestCore } from './load-core';

let base: Params;

beforeAll(() => {
  loadTestCore();
  base = defaultParams();
});

/** Two emitters; the second's origin keyed from frame 30 to 1030 (linear), its direction at 500. */
function keyedScene(): Params {
  const p = structuredClone(base);
  p.emitters = [structuredClone(base.emitters[0]), { ...structuredClone(base.emitters[0]), origin: [0.1, 1.2] }];
  p.tracks = [
    {
      field: 'emitters[1].origin',
      keys: [
        { frame: 30, value: [-0.2, 1], ease: 'linear' },
        { frame: 1030, value: [0.3, 1], ease: 'linear' },
      ],
    },
    { field: 'emitters[1].direction', keys: [{ frame: 500, value: [0, -1], ease: 'constant' }] },
    { field: 'fill', keys: [{ frame: 0, value: [0.5], ease: 'linear' }] },
  ];
  return p;
}

describe('keyed trails', () => {
  it('samples a keyed emitter over its keys’ span in at most 300 samples, and no other emitter', () => {
    const p = keyedScene();
    expect(trailKeyFrames(p, 1)).toEqual([30, 500, 1030]);
    expect(trailKeyFrames(p, 0)).toEqual([]);
    const trails = keyedTrails(p);
    expect(trails.map((t) => t.emitter)).toEqual([1]);
    const [trail] = trails;
    const samples = trail.points.length / 2;
    expect(samples).toBeGreaterThan(250);
    expect(samples).toBeLessThanOrEqual(MAX_TRAIL_SAMPLES);
    expect(trail.points[0]).toBeCloseTo(-0.2, 6);
    expect(trail.points[1]).toBeCloseTo(1, 6);
    expect(trail.points[2 * samples - 2]).toBeCloseTo(0.3, 2);
    // A dot per key frame, on the linear path (half way at frame 530, so 0.235 at 500).
    expect(trail.keyDots).toHaveLength(3);
    expect(trail.keyDots[0][0]).toBeCloseTo(-0.2, 6);
    expect(trail.keyDots[1][0]).toBeCloseTo(-0.2 + (0.5 * 470) / 1000, 4);
    expect(trail.keyDots[2][0]).toBeCloseTo(0.3, 4);
    // Eleven ticks, each a unit direction.
    expect(trail.ticks).toHaveLength(11);
    for (const [, , x, y] of trail.ticks) expect(Math.hypot(x, y)).toBeCloseTo(1, 4);
  });

  it('takes no trail for a single key frame, and one sample per frame over a short span', () => {
    const p = keyedScene();
    p.tracks = [{ field: 'emitters[0].origin', keys: [{ frame: 10, value: [0, 1], ease: 'linear' }] }];
    expect(keyedTrails(p)).toEqual([]);
    expect(trailStep(0, 100)).toBe(1);
    expect(trailStep(0, 2990)).toBe(10);
  });

  it('computes the trails again only when the emitters or the tracks change', () => {
    const cache = new KeyedTrailCache();
    const p = keyedScene();
    const first = cache.of(p);
    expect(cache.of(p)).toBe(first);
    expect(cache.of({ ...structuredClone(p), seed: 99 })).toBe(first);
    const moved = structuredClone(p);
    moved.tracks[0].keys[1].value = [0.4, 1];
    const second = cache.of(moved);
    expect(second).not.toBe(first);
    expect(second[0].keyDots[2][0]).toBeCloseTo(0.4, 4);
  });
});
