// The emitter handles' geometry: the arrow's length is the distance travelled in
// EMITTER_ARROW_SECONDS, so dragging the tip sets the speed; the base moves without a jump.
import { beforeAll, describe, expect, it } from 'vitest';
import { defaultParams, paramLimits } from '../src/core/billow';
import type { EmitterParams, ParamLimits } from '../src/core/billow';
import { aimedEmitter, arrowTip, movedOrigin } from '../src/editor/emitter-handles';
import { EMITTER_ARROW_SECONDS } from '../src/editor/draw-emitter-arrow';
import { loadTestCore } from './load-core';

let limits: ParamLimits;
let emitter: EmitterParams;

beforeAll(() => {
  loadTestCore();
  limits = paramLimits();
  emitter = defaultParams().emitters[0];
});

describe('emitter handles', () => {
  const frameRate = 30;

  it('draws the tip where the peaks are after EMITTER_ARROW_SECONDS', () => {
    const tip = arrowTip(emitter, { frameRate, minArrowLength: 0 });
    const travel = emitter.speed * frameRate * EMITTER_ARROW_SECONDS;
    expect(tip[0]).toBeCloseTo(emitter.origin[0], 12);
    expect(tip[1]).toBeCloseTo(emitter.origin[1] - travel, 12); // default direction is straight down
    // A calm emitter's arrow is still as long as the shortest drawn arrow.
    expect(arrowTip({ ...emitter, speed: 0 }, { frameRate, minArrowLength: 0.05 })[1]).toBeCloseTo(emitter.origin[1] - 0.05, 12);
  });

  it('turns the tip position back into the same direction and speed', () => {
    const rules = { frameRate, minArrowLength: 0, limits };
    const tip = arrowTip(emitter, rules);
    const aimed = aimedEmitter(emitter, { u: tip[0], v: tip[1] }, rules);
    expect(aimed.speed).toBe(emitter.speed);
    expect(aimed.direction).toEqual([0, -1]);
  });

  it('sets speed from length and direction from angle, on the slider grid and in range', () => {
    const rules = { frameRate, minArrowLength: 0, limits };
    const { origin } = emitter;
    // 0.3 m to the right in one second at 30 fps: 0.01 m per frame.
    const right = aimedEmitter(emitter, { u: origin[0] + 0.3, v: origin[1] }, rules);
    expect(right.direction).toEqual([1, 0]);
    expect(right.speed).toBe(0.01);
    // Far away: clamped to the core's maximum speed.
    expect(aimedEmitter(emitter, { u: origin[0] + 100, v: origin[1] }, rules).speed).toBe(limits.fields['emitters[].speed'].max);
    // Shift snaps to 15°: 10° up from +u becomes 15°.
    const snapped = aimedEmitter(emitter, { u: origin[0] + Math.cos(0.1745), v: origin[1] + Math.sin(0.1745) }, rules, { snapAngle: true });
    expect(Math.atan2(snapped.direction[1], snapped.direction[0]) * (180 / Math.PI)).toBeCloseTo(15, 3);
    // On the origin: speed 0, direction kept.
    const still = aimedEmitter(emitter, { u: origin[0], v: origin[1] }, rules);
    expect(still.speed).toBe(0);
    expect(still.direction).toEqual([0, -1]);
  });

  it('moves the origin by the drag, not to the pointer (no jump on grab)', () => {
    const moved = movedOrigin(emitter, { u: 0.4, v: 1.21 }, { u: 0.5, v: 1.01 }, limits);
    expect(moved).toEqual([0.48, 1]);
  });
});
