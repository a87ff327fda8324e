// Where the emitters go on a new pattern, and which way up the pattern is shown: both follow the
// pins. The default cape's emitters sit 0.1 m above its pinned neckline (a tenth of the pattern's
// height past it) at 29 % and 71 % of its width, blowing away from the pins; an imported pattern
// gets the same layout in the frame its pins define, so on the default cape this gives the
// default emitters back.
import type { EmitterParams } from '../core/billow';

/** The pattern the placement reads: material-space UVs (metres) and which vertices are pinned. */
export interface PinnedPattern {
  /** u, v per vertex, metres. */
  uvs: Float32Array;
  /** Per vertex: true when pinned (deformability 0 or a painted pin). */
  pinned: (vertex: number) => boolean;
}

/** How far past the pinned edge the emitters sit, as a share of the pattern's length away from it. */
const MARGIN_SHARE = 0.1 / 1.1;
/** The first and last emitter across the pattern, as shares of its width. */
const ACROSS = [0.29, 0.71] as const;

/** The pins' side of a pattern: `away` points from the pins into the cloth (unit). */
export interface PinFrame {
  away: [number, number];
  /** Centroid of the pinned vertices (of the whole pattern when none is pinned). */
  pins: [number, number];
}

/** The direction from the pins into the cloth. No pins, or pins at the centroid: straight down. */
export function pinFrame(pattern: PinnedPattern): PinFrame {
  const { uvs } = pattern;
  const n = uvs.length / 2;
  let cu = 0,
    cv = 0,
    pu = 0,
    pv = 0,
    pinnedCount = 0;
  for (let i = 0; i < n; i++) {
    cu += uvs[2 * i];
    cv += uvs[2 * i + 1];
    if (pattern.pinned(i)) {
      pu += uvs[2 * i];
      pv += uvs[2 * i + 1];
      pinnedCount++;
    }
  }
  if (n === 0) return { away: [0, -1], pins: [0, 0] };
  cu /= n;
  cv /= n;
  if (pinnedCount === 0) return { away: [0, -1], pins: [cu, cv] };
  pu /= pinnedCount;
  pv /= pinnedCount;
  const du = cu - pu,
    dv = cv - pv;
  const length = Math.hypot(du, dv);
  // A ring of pins round the middle says nothing about a direction: fall back to down.
  if (!(length > 1e-6)) return { away: [0, -1], pins: [pu, pv] };
  return { away: snapToAxis(du / length, dv / length), pins: [pu, pv] };
}

/** Within 2° of an axis, the axis: the vertex centroid of an irregular mesh wanders a little off the axis its layout has. */
const AXIS_SNAP = Math.sin((2 * Math.PI) / 180);

function snapToAxis(u: number, v: number): [number, number] {
  if (Math.abs(u) < AXIS_SNAP) return [0, Math.sign(v)];
  if (Math.abs(v) < AXIS_SNAP) return [Math.sign(u), 0];
  return [u, v];
}

/**
 * Emitters for a new pattern: as many as `template` has, each keeping its speed, spacing, heights,
 * weights, jitter and ridge, placed past the pinned edge and aimed away from it.
 */
export function placeEmitters(pattern: PinnedPattern, template: readonly EmitterParams[]): EmitterParams[] {
  const { away } = pinFrame(pattern);
  const across: [number, number] = [-away[1], away[0]];
  const { uvs } = pattern;
  let alongMin = Infinity,
    alongMax = -Infinity,
    acrossMin = Infinity,
    acrossMax = -Infinity,
    pinnedAlongMin = Infinity;
  for (let i = 0; i < uvs.length / 2; i++) {
    const along = uvs[2 * i] * away[0] + uvs[2 * i + 1] * away[1];
    const side = uvs[2 * i] * across[0] + uvs[2 * i + 1] * across[1];
    alongMin = Math.min(alongMin, along);
    alongMax = Math.max(alongMax, along);
    acrossMin = Math.min(acrossMin, side);
    acrossMax = Math.max(acrossMax, side);
    if (pattern.pinned(i)) pinnedAlongMin = Math.min(pinnedAlongMin, along);
  }
  if (!Number.isFinite(alongMin)) return template.map((e) => structuredClone(e));
  // Past the pinned vertex farthest towards the pins (the pattern's edge there when none is pinned).
  const edge = Number.isFinite(pinnedAlongMin) ? pinnedAlongMin : alongMin;
  const along = edge - MARGIN_SHARE * (alongMax - alongMin);
  const count = template.length;
  return template.map((emitter, i) => {
    const share = count === 1 ? 0.5 : ACROSS[0] + ((ACROSS[1] - ACROSS[0]) * i) / (count - 1);
    const side = acrossMin + share * (acrossMax - acrossMin);
    return {
      ...structuredClone(emitter),
      origin: [round(along * away[0] + side * across[0]), round(along * away[1] + side * across[1])],
      direction: [round(away[0]), round(away[1])],
    };
  });
}

/** Below this many degrees from a quarter turn, the view snaps to it (a UV layout is usually axis-aligned). */
const SNAP_DEGREES = 15;

/**
 * The rotation (radians, counter-clockwise on screen) that shows the pins at the top of the
 * pattern view: a quarter-turn multiple when the pins are within 15° of one, else exact.
 */
export function pinsUpRotation(pattern: PinnedPattern): number {
  const { away } = pinFrame(pattern);
  // Rotate the direction towards the pins, −away, onto screen up (0, 1).
  let angle = Math.PI / 2 - Math.atan2(-away[1], -away[0]);
  angle = Math.atan2(Math.sin(angle), Math.cos(angle));
  const quarter = Math.round(angle / (Math.PI / 2)) * (Math.PI / 2);
  return Math.abs(angle - quarter) <= (SNAP_DEGREES * Math.PI) / 180 ? normalizeAngle(quarter) : angle;
}

function normalizeAngle(a: number): number {
  const r = Math.atan2(Math.sin(a), Math.cos(a));
  // −π and π are the same turn; and −0 reads as 0.
  return Math.abs(r + Math.PI) < 1e-12 ? Math.PI : r === 0 ? 0 : r;
}

/** Millimetre rounding keeps the link short and the numbers readable in the panel. */
function round(x: number): number {
  return Math.round(x * 1000) / 1000;
}
