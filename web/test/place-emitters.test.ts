// Default emitters and the pattern's upright rotation follow the pins.
import { beforeAll, describe, expect, it } from 'vitest';
import { Billow, defaultParams, type EmitterParams } from '../src/core/billow';
import { pinFrame, pinsUpRotation, placeEmitters, type PinnedPattern } from '../src/import/place-emitters';
import { loadTestCore } from './load-core';

/** A w × h grid of points (10 cm apart) pinned along one side. */
function grid(w: number, h: number, pinnedSide: 'top' | 'left' | 'bottom' | 'right'): PinnedPattern {
  const uvs: number[] = [];
  const pins: boolean[] = [];
  for (let j = 0; j <= h; j++) {
    for (let i = 0; i <= w; i++) {
      uvs.push(i / 10, j / 10);
      pins.push({ top: j === h, bottom: j === 0, left: i === 0, right: i === w }[pinnedSide]);
    }
  }
  return { uvs: Float32Array.from(uvs), pinned: (v) => pins[v] };
}

const EMITTER: EmitterParams = {
  origin: [0, 0],
  direction: [1, 0],
  speed: 0.006,
  spacing: 0.32,
  height: [0.035, 0.06],
  weight: [0.2, 0.3],
  jitter: 0.04,
  ridge: 1,
};

describe('placeEmitters', () => {
  beforeAll(() => loadTestCore());

  it('gives the default emitters back on the default cape', () => {
    const params = defaultParams();
    const billow = new Billow(params);
    const uvs = billow.uvs();
    const k = billow.deformability();
    billow.dispose();
    const placed = placeEmitters({ uvs, pinned: (v) => k[v] === 0 }, params.emitters);
    expect(placed).toHaveLength(params.emitters.length);
    placed.forEach((e, i) => {
      // Within 1 cm: the default layout is the rule's source, given in whole centimetres.
      expect(e.origin[0]).toBeCloseTo(params.emitters[i].origin[0], 2);
      expect(e.origin[1]).toBeCloseTo(params.emitters[i].origin[1], 2);
      expect(e.direction).toEqual([0, -1]);
      expect(e.speed).toBe(params.emitters[i].speed);
    });
  });

  it('places them past a left pinned edge, blowing right, spread across the height', () => {
    // 2 m wide, 1 m high, pinned on the left (u = 0).
    const placed = placeEmitters(grid(20, 10, 'left'), [EMITTER, EMITTER]);
    for (const e of placed) {
      expect(e.direction).toEqual([1, 0]);
      // A tenth of the 2 m length past the edge, scaled as the default cape's 0.1 m of 1.1 m.
      expect(e.origin[0]).toBeCloseTo(-0.182, 3);
    }
    // 29 % and 71 % across: across = (−away.v, away.u) = (0, 1), so v = 0.29 and 0.71.
    expect(placed.map((e) => e.origin[1])).toEqual([0.29, 0.71]);
  });

  it('centres a single emitter and keeps its other fields', () => {
    const [e] = placeEmitters(grid(10, 10, 'bottom'), [{ ...EMITTER, spacing: 0.5 }]);
    expect(e.direction).toEqual([0, 1]);
    expect(e.origin).toEqual([0.5, -0.091]);
    expect(e.spacing).toBe(0.5);
  });

  it('falls back to blowing down from above the top when nothing is pinned', () => {
    const pattern = grid(10, 10, 'top');
    const frame = pinFrame({ ...pattern, pinned: () => false });
    expect(frame.away).toEqual([0, -1]);
  });
});

describe('pinsUpRotation', () => {
  it('is a quarter-turn multiple that brings the pins to the top', () => {
    expect(pinsUpRotation(grid(10, 10, 'top'))).toBe(0);
    // Pins on the left: turn clockwise a quarter turn (−π/2) so the left side goes up.
    expect(pinsUpRotation(grid(10, 10, 'left'))).toBeCloseTo(-Math.PI / 2, 12);
    expect(pinsUpRotation(grid(10, 10, 'right'))).toBeCloseTo(Math.PI / 2, 12);
    expect(Math.abs(pinsUpRotation(grid(10, 10, 'bottom')))).toBeCloseTo(Math.PI, 12);
  });

  it('is exact when the pins lie far from a quarter turn', () => {
    // Pins at one corner of a square: the direction to them is 45° from every axis.
    const uvs = Float32Array.from([0, 0, 1, 0, 0, 1, 1, 1]);
    const angle = pinsUpRotation({ uvs, pinned: (v) => v === 3 });
    // Rotating (1, 1)/√2 by the angle gives (0, 1).
    const [x, y] = [
      Math.cos(angle) * Math.SQRT1_2 - Math.sin(angle) * Math.SQRT1_2,
      Math.sin(angle) * Math.SQRT1_2 + Math.cos(angle) * Math.SQRT1_2,
    ];
    expect(x).toBeCloseTo(0, 12);
    expect(y).toBeCloseTo(1, 12);
  });
});
