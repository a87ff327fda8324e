// The keyed trails: where each emitter with a keyed origin or direction goes over its keys' span,
// drawn faintly under the arrows. The positions are the core's (emitterPaths); this module only
// chooses the frames to sample and what of them the editor draws.
import { emitterPaths } from '../core/billow';
import type { Params } from '../core/billow';
import { emitterOf } from '../keys/track-edits';

/** The most samples one trail takes over its span. */
export const MAX_TRAIL_SAMPLES = 300;

/** How many direction ticks a trail carries over its span (one every tenth of it, both ends included). */
const TICKS = 10;

/** One emitter's trail: its origin sampled over its keys' span, direction ticks and a dot per key frame. */
export interface KeyedTrail {
  emitter: number;
  /** The origin's u, v per sample, from the first key frame to the last. */
  points: Float32Array;
  /** Every tenth of the span: the origin's u, v and the unit direction's x, y. */
  ticks: [number, number, number, number][];
  /** The origin's u, v at each key frame. */
  keyDots: [number, number][];
}

/** The frames of emitter `emitter`'s origin and direction keys, in order, without repeats. */
export function trailKeyFrames(params: Params, emitter: number): number[] {
  const frames = params.tracks
    .filter((t) => emitterOf(t.field) === emitter && /\.(origin|direction)$/.test(t.field))
    .flatMap((t) => t.keys.map((k) => k.frame));
  return [...new Set(frames)].sort((a, b) => a - b);
}

/** The step (frames) that samples `first`..`last` in at most MAX_TRAIL_SAMPLES samples, both ends on a sample when it can. */
export function trailStep(first: number, last: number): number {
  return Math.max(1, (last - first) / (MAX_TRAIL_SAMPLES - 1));
}

/** The trails of every emitter whose origin or direction is keyed over more than one frame. */
export function keyedTrails(params: Params): KeyedTrail[] {
  const trails: KeyedTrail[] = [];
  const count = params.emitters.length;
  for (let emitter = 0; emitter < count; emitter++) {
    const frames = trailKeyFrames(params, emitter);
    if (frames.length < 2) continue;
    const first = frames[0];
    const last = frames[frames.length - 1];
    const step = trailStep(first, last);
    const paths = emitterPaths(params, first, last, step);
    const samples = Math.floor(paths.length / (4 * count));
    if (samples < 2) continue;
    const at = (s: number): number => 4 * (s * count + emitter);
    const points = new Float32Array(2 * samples);
    for (let s = 0; s < samples; s++) points.set(paths.subarray(at(s), at(s) + 2), 2 * s);
    // A fractional sample (frame → position between samples), read linearly between its neighbours.
    const sampleAt = (frame: number): [number, number, number, number] => {
      const x = Math.min(samples - 1, Math.max(0, (frame - first) / step));
      const s = Math.min(samples - 2, Math.floor(x));
      const f = x - s;
      const a = at(s);
      const b = at(s + 1);
      return [0, 1, 2, 3].map((c) => paths[a + c] + f * (paths[b + c] - paths[a + c])) as [number, number, number, number];
    };
    const ticks = Array.from({ length: TICKS + 1 }, (_, i) => sampleAt(first + ((last - first) * i) / TICKS));
    const keyDots = frames.map((frame) => sampleAt(frame).slice(0, 2) as [number, number]);
    trails.push({ emitter, points, ticks, keyDots });
  }
  return trails;
}

/** The trails of the last parameters asked about, computed again only when their emitters or tracks change. */
export class KeyedTrailCache {
  private params: Params | undefined;
  private source = '';
  private trails: KeyedTrail[] = [];

  of(params: Params): KeyedTrail[] {
    if (params === this.params) return this.trails;
    this.params = params;
    const source = JSON.stringify([params.emitters, params.tracks]);
    if (source !== this.source) {
      this.source = source;
      this.trails = keyedTrails(params);
    }
    return this.trails;
  }
}
