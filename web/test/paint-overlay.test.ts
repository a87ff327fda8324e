// The paint overlay's colours and the paint panel's mapping: what a painter reads off the pattern.
import { describe, expect, it } from 'vitest';
import { OVERLAY_LEVELS, rampColour, triangleLevels } from '../src/editor/paint-overlay';
import { optionsFromFields } from '../src/ui/paint-panel';

describe('paint overlay', () => {
  it('colours held cloth dark and free cloth light, and survives bad values', () => {
    expect(rampColour(0)).toBe('rgb(40, 30, 110)');
    expect(rampColour(1)).toBe('rgb(240, 210, 60)');
    expect(rampColour(-3)).toBe(rampColour(0));
    expect(rampColour(Number.NaN)).toBe(rampColour(0));
    expect(rampColour(7)).toBe(rampColour(1));
  });

  it('puts each triangle at the level of its vertices’ mean value', () => {
    const indices = new Uint32Array([0, 1, 2, 1, 2, 3]);
    const values = new Float32Array([0, 0, 0, 1]);
    const levels = triangleLevels(indices, values);
    expect(Array.from(levels)).toEqual([0, Math.floor(OVERLAY_LEVELS / 3)]); // means 0 and 1/3
    expect(triangleLevels(new Uint32Array([0, 1, 2]), new Float32Array([1, 1, 1]))[0]).toBe(OVERLAY_LEVELS - 1); // 1 is the top level
  });
});

describe('paint panel', () => {
  it('turns centimetres and percent into the brush’s metres and fractions, clamped', () => {
    expect(optionsFromFields({ painting: true, mode: 'pin', radiusCm: 8, value: 0.3, softness: 50, overlay: 'response' })).toEqual({
      painting: true,
      brush: { mode: 'pin', radius: 0.08, value: 0.3, falloff: 0.5 },
      overlay: 'response',
    });
    const clamped = optionsFromFields({
      painting: false,
      mode: 'response',
      radiusCm: 0,
      value: 2,
      softness: 300,
      overlay: 'deformability',
    });
    expect(clamped.brush).toEqual({ mode: 'response', radius: 0.005, value: 1, falloff: 1 });
  });
});
