// Direct manipulation of the wind (the paper's emitter object): drag an arrow's base to move its
// origin, drag its tip to aim it and set its speed. The arrow is as long as the distance its peaks
// travel in EMITTER_ARROW_SECONDS, so its length *is* the speed: |tip − origin| / (fps · seconds).
//
// The geometry is pure (unit-tested); createEmitterDragHandlers wires it to the editor's
// DragHandler hook and sends every change through the host (the app's one edit path).
import type { EmitterParams, ParamLimits, Params } from '../core/billow';
import { EMITTER_ARROW_SECONDS } from './draw-emitter-arrow';
import type { DragHandler } from './pointer-input';
import type { ModelPoint } from './view-transform';

/** Angle increment (degrees) with Shift held while aiming. */
const SNAP_DEGREES = 15;

/** Directions are stored to this many decimals: exact enough for any angle, short in a link. */
const DIRECTION_DECIMALS = 6;

/** How a drag turns into parameters. */
interface HandleRules {
  frameRate: number;
  /** The shortest arrow drawn, in metres at the current zoom (it is MIN_ARROW_PX on screen). */
  minArrowLength: number;
  /** The core's limits: speeds are kept in range and on the slider's grid. */
  limits: ParamLimits;
}

/** Where the tip of an emitter's arrow is drawn (material space). */
export function arrowTip(emitter: EmitterParams, rules: Pick<HandleRules, 'frameRate' | 'minArrowLength'>): [number, number] {
  const [dx, dy] = emitter.direction;
  const norm = Math.hypot(dx, dy) || 1;
  const length = Math.max(rules.minArrowLength, emitter.speed * rules.frameRate * EMITTER_ARROW_SECONDS);
  return [emitter.origin[0] + (dx / norm) * length, emitter.origin[1] + (dy / norm) * length];
}

/** The origin after dragging the base from `grab` to `at`, on the limits' grid. */
export function movedOrigin(start: EmitterParams, grab: ModelPoint, at: ModelPoint, limits: ParamLimits): [number, number] {
  const limit = limits.fields['emitters[].origin'];
  const fit = (x: number): number => snap(clamp(x, limit?.min ?? -Infinity, limit?.max ?? Infinity), limit?.increment ?? 0);
  return [fit(start.origin[0] + at.u - grab.u), fit(start.origin[1] + at.v - grab.v)];
}

/**
 * Direction and speed after dragging the tip to `tip` (material space). The speed is the arrow's
 * length over the distance per EMITTER_ARROW_SECONDS, snapped to the slider grid and kept in range;
 * a tip dropped on the origin keeps the previous direction.
 */
export function aimedEmitter(
  start: EmitterParams,
  tip: ModelPoint,
  rules: HandleRules,
  options: { snapAngle?: boolean } = {},
): Pick<EmitterParams, 'direction' | 'speed'> {
  const dx = tip.u - start.origin[0];
  const dy = tip.v - start.origin[1];
  const length = Math.hypot(dx, dy);
  let angle = length > 1e-9 ? Math.atan2(dy, dx) : Math.atan2(start.direction[1], start.direction[0]);
  if (options.snapAngle) angle = snap(angle, (SNAP_DEGREES * Math.PI) / 180);
  const limit = rules.limits.fields['emitters[].speed'];
  // Inside the shortest drawn arrow the drag means "slower", down to zero at the origin.
  const speed = clamp(
    snap(length / (rules.frameRate * EMITTER_ARROW_SECONDS), limit?.increment ?? 0),
    limit?.min ?? 0,
    limit?.max ?? Infinity,
  );
  return { direction: [roundDecimals(Math.cos(angle)), roundDecimals(Math.sin(angle))], speed };
}

function roundDecimals(x: number): number {
  const scale = 10 ** DIRECTION_DECIMALS;
  // Dividing by the integer scale gives the double nearest the decimal, and no "-0".
  return Math.round(x * scale) / scale + 0;
}

function snap(x: number, quantum: number): number {
  if (!(quantum > 0)) return x;
  // A grid like 0.005 = 1/200: divide by the integer, which gives the double nearest the decimal.
  const perUnit = Math.round(1 / quantum);
  if (perUnit > 0 && Math.abs(perUnit - 1 / quantum) < 1e-9 * perUnit) return Math.round(x * perUnit) / perUnit + 0;
  return Math.round(x / quantum) * quantum + 0;
}

function clamp(x: number, lo: number, hi: number): number {
  return Math.min(hi, Math.max(lo, x));
}

/** What the drag handlers need from the app. */
interface EmitterEditHost {
  params(): Params;
  rules(): HandleRules;
  /** Applies an edit; all changes of one drag share `group` (one undo step). */
  requestParams(next: Params, group: string): void;
  /** The drag ended: its undo entry is complete. */
  endGesture(): void;
  select(index: number): void;
}

/** Drag handlers for the editor's `emitter-origin` and `emitter-tip` hit targets. */
export function createEmitterDragHandlers(host: EmitterEditHost): { origin: DragHandler; tip: DragHandler } {
  let drag: { index: number; start: EmitterParams; grab: ModelPoint; tipOffset: ModelPoint; group: string } | undefined;
  let gestures = 0;

  const begin = (index: number, at: ModelPoint): void => {
    const start = host.params().emitters[index];
    if (!start) return;
    const tip = arrowTip(start, host.rules());
    host.select(index);
    // Keep the point grabbed under the pointer: no jump when the press is off the handle's centre.
    drag = {
      index,
      start: structuredClone(start),
      grab: at,
      tipOffset: { u: tip[0] - at.u, v: tip[1] - at.v },
      group: `emitter-drag-${++gestures}`,
    };
  };

  const edit = (change: (e: EmitterParams) => Partial<EmitterParams>): void => {
    if (!drag) return;
    const params = host.params();
    const current = params.emitters[drag.index];
    if (!current) return;
    params.emitters[drag.index] = { ...current, ...change(drag.start) };
    host.requestParams(params, drag.group);
  };

  const end = (): void => {
    if (!drag) return;
    drag = undefined;
    host.endGesture();
  };

  return {
    origin: {
      cursor: 'move',
      start: (target, at) => begin(target.index, at),
      move: (at) => {
        const grab = drag?.grab;
        if (grab) edit((start) => ({ origin: movedOrigin(start, grab, at, host.rules().limits) }));
      },
      end,
    },
    tip: {
      cursor: 'crosshair',
      start: (target, at) => begin(target.index, at),
      move: (at, event) => {
        const offset = drag?.tipOffset;
        if (!offset) return;
        const tip = { u: at.u + offset.u, v: at.v + offset.v };
        edit((start) => aimedEmitter(start, tip, host.rules(), { snapAngle: event?.shiftKey === true }));
      },
      end,
    },
  };
}
