// The paint brush: a stroke across the pattern paints pins on or off, or a response (0–1, the
// factor on the deformability), on the vertices under it. Pure: the editor feeds it pattern-space
// points (material space, metres, as the core's uvs) and reads the paint back.
//
// A stroke is order-free: each vertex takes the strongest brush weight any sample of the stroke
// gave it, and its value is its value before the stroke blended toward the brush's by that weight.
// Going over the same place twice in one stroke therefore changes nothing more, and a stroke is one
// undo step whose result does not depend on how fast the pointer moved. Samples further apart than
// a quarter of the radius are filled in along the segment, so a quick drag leaves no gaps.
//
// Welded vertices (co-located copies along a UV seam) are one point of the cape: whatever the brush
// does to one copy it does to all, so the core never sees a seam with pins on one side only.

/** What a stroke paints. */
export type PaintMode = 'pin' | 'unpin' | 'response';

export interface BrushSettings {
  mode: PaintMode;
  /** Metres in material space. */
  radius: number;
  /** The response painted in 'response' mode, 0–1. */
  value: number;
  /**
   * The soft part of the brush, as a fraction of its radius (0 = hard edge, 1 = soft from the
   * centre). Response blends by the weight; pins switch where the weight is at least one half.
   */
  falloff: number;
}

export const BRUSH_DEFAULTS: BrushSettings = { mode: 'response', radius: 0.08, value: 0, falloff: 0.5 };

/** Pins (1 pinned, 0 free) and response (0–1) per vertex. */
export interface Paint {
  pins: Uint8Array;
  response: Float32Array;
}

export interface PatternPoint {
  u: number;
  v: number;
}

/** A copy of a paint (strokes never change the arrays they were given). */
export function clonePaint(paint: Paint): Paint {
  return { pins: new Uint8Array(paint.pins), response: new Float32Array(paint.response) };
}

/** The brush's weight at `distance` from its centre: 1 inside the hard core, a smoothstep to 0 at the rim. */
export function brushWeight(distance: number, radius: number, falloff: number): number {
  if (!(distance < radius)) return 0;
  const soft = Math.min(1, Math.max(0, falloff)) * radius;
  const hard = radius - soft;
  if (distance <= hard) return 1;
  const t = (radius - distance) / soft;
  return t * t * (3 - 2 * t);
}

/**
 * The vertices' uvs binned in a uniform grid, so a brush sample visits only the vertices near it.
 * Built once per template.
 */
export class VertexGrid {
  private readonly minU: number;
  private readonly minV: number;
  private readonly cell: number;
  private readonly cols: number;
  private readonly rows: number;
  private readonly start: Uint32Array;
  private readonly items: Uint32Array;

  constructor(readonly uvs: Float32Array) {
    const n = uvs.length >> 1;
    let minU = Infinity;
    let minV = Infinity;
    let maxU = -Infinity;
    let maxV = -Infinity;
    for (let i = 0; i < n; i++) {
      minU = Math.min(minU, uvs[2 * i]);
      maxU = Math.max(maxU, uvs[2 * i]);
      minV = Math.min(minV, uvs[2 * i + 1]);
      maxV = Math.max(maxV, uvs[2 * i + 1]);
    }
    if (n === 0) minU = minV = maxU = maxV = 0;
    // About four vertices per cell on an even mesh; at most 1024 cells a side whatever the spread.
    const area = Math.max((maxU - minU) * (maxV - minV), 1e-12);
    const side = Math.max(maxU - minU, maxV - minV, 1e-6);
    this.cell = Math.max(Math.sqrt((4 * area) / Math.max(n, 1)), side / 1024);
    this.minU = minU;
    this.minV = minV;
    this.cols = Math.floor((maxU - minU) / this.cell) + 1;
    this.rows = Math.floor((maxV - minV) / this.cell) + 1;
    const counts = new Uint32Array(this.cols * this.rows + 1);
    const cellOf = new Uint32Array(n);
    for (let i = 0; i < n; i++) {
      const c = this.cellIndex(uvs[2 * i], uvs[2 * i + 1]);
      cellOf[i] = c;
      counts[c + 1]++;
    }
    for (let c = 1; c < counts.length; c++) counts[c] += counts[c - 1];
    this.start = counts;
    this.items = new Uint32Array(n);
    const fill = counts.slice(0, -1);
    for (let i = 0; i < n; i++) this.items[fill[cellOf[i]]++] = i;
  }

  get vertexCount(): number {
    return this.uvs.length >> 1;
  }

  /** Calls `visit(vertex, distance)` for every vertex closer than `radius` to `p`. */
  forEachWithin(p: PatternPoint, radius: number, visit: (vertex: number, distance: number) => void): void {
    const { uvs } = this;
    const c0 = Math.max(0, Math.floor((p.u - radius - this.minU) / this.cell));
    const c1 = Math.min(this.cols - 1, Math.floor((p.u + radius - this.minU) / this.cell));
    const r0 = Math.max(0, Math.floor((p.v - radius - this.minV) / this.cell));
    const r1 = Math.min(this.rows - 1, Math.floor((p.v + radius - this.minV) / this.cell));
    const r2 = radius * radius;
    for (let r = r0; r <= r1; r++) {
      for (let c = c0; c <= c1; c++) {
        const cell = r * this.cols + c;
        for (let k = this.start[cell]; k < this.start[cell + 1]; k++) {
          const i = this.items[k];
          const du = uvs[2 * i] - p.u;
          const dv = uvs[2 * i + 1] - p.v;
          const d2 = du * du + dv * dv;
          if (d2 < r2) visit(i, Math.sqrt(d2));
        }
      }
    }
  }

  private cellIndex(u: number, v: number): number {
    const c = Math.min(this.cols - 1, Math.max(0, Math.floor((u - this.minU) / this.cell)));
    const r = Math.min(this.rows - 1, Math.max(0, Math.floor((v - this.minV) / this.cell)));
    return r * this.cols + c;
  }
}

/** Each weld group's members, from `welds` (each vertex's representative, the core's `welds()`). */
export class WeldGroups {
  private readonly start: Uint32Array;
  private readonly members: Uint32Array;

  constructor(readonly representative: Uint32Array) {
    const n = representative.length;
    const counts = new Uint32Array(n + 1);
    for (let i = 0; i < n; i++) counts[representative[i] + 1]++;
    for (let i = 1; i <= n; i++) counts[i] += counts[i - 1];
    this.start = counts;
    this.members = new Uint32Array(n);
    const fill = counts.slice(0, -1);
    for (let i = 0; i < n; i++) this.members[fill[representative[i]]++] = i;
  }

  /** Calls `visit` for every vertex welded to `vertex` (itself included). */
  forEachMember(vertex: number, visit: (member: number) => void): void {
    const rep = this.representative[vertex];
    for (let k = this.start[rep]; k < this.start[rep + 1]; k++) visit(this.members[k]);
  }
}

/** What one stroke changed: for undo. */
export interface StrokeChange {
  vertices: Uint32Array;
  before: Paint;
  after: Paint;
}

/** One stroke of the brush, from pointer down to pointer up. */
export class PaintStroke {
  /** The paint as the stroke leaves it so far (a copy of the paint it started from). */
  readonly paint: Paint;
  private readonly before: Paint;
  /**
   * The strongest weight a sample gave each vertex (0 = untouched). f64: an f32 would round a
   * weight just under 1 up to 1 and keep the full weight a later sample brings from being taken.
   */
  private readonly weight: Float64Array;
  private readonly touched: number[] = [];
  private last: PatternPoint | undefined;
  private changedSinceTake = false;
  private readonly settings: BrushSettings;

  constructor(
    private readonly grid: VertexGrid,
    start: Paint,
    settings: BrushSettings,
    private readonly welds?: WeldGroups,
  ) {
    if (start.pins.length !== grid.vertexCount || start.response.length !== grid.vertexCount) {
      throw new RangeError(
        `the paint has ${start.pins.length} pins and ${start.response.length} responses for ${grid.vertexCount} vertices`,
      );
    }
    this.settings = {
      ...settings,
      radius: Math.max(1e-6, settings.radius),
      value: Math.min(1, Math.max(0, settings.value)),
      falloff: Math.min(1, Math.max(0, settings.falloff)),
    };
    this.before = clonePaint(start);
    this.paint = clonePaint(start);
    this.weight = new Float64Array(grid.vertexCount);
  }

  /** Paints at `p`, and along the way from the previous sample of the stroke. */
  addSample(p: PatternPoint): void {
    if (!Number.isFinite(p.u) || !Number.isFinite(p.v)) return;
    const from = this.last;
    this.last = p;
    if (from === undefined) {
      this.dab(p);
      return;
    }
    const length = Math.hypot(p.u - from.u, p.v - from.v);
    const steps = Math.max(1, Math.ceil(length / (this.settings.radius / 4)));
    for (let s = 1; s <= steps; s++) {
      const t = s / steps;
      this.dab({ u: from.u + (p.u - from.u) * t, v: from.v + (p.v - from.v) * t });
    }
  }

  /** Whether the paint changed since the last call (the app sends it to the core at most once a frame). */
  takeChanged(): boolean {
    const changed = this.changedSinceTake;
    this.changedSinceTake = false;
    return changed;
  }

  /** What the stroke changed, or undefined when it changed nothing. */
  change(): StrokeChange | undefined {
    const vertices = Uint32Array.from(
      this.touched.filter((i) => this.paint.pins[i] !== this.before.pins[i] || this.paint.response[i] !== this.before.response[i]),
    ).sort();
    if (vertices.length === 0) return undefined;
    const pick = (paint: Paint): Paint => ({
      pins: Uint8Array.from(vertices, (i) => paint.pins[i]),
      response: Float32Array.from(vertices, (i) => paint.response[i]),
    });
    return { vertices, before: pick(this.before), after: pick(this.paint) };
  }

  private dab(p: PatternPoint): void {
    const { radius, falloff } = this.settings;
    this.grid.forEachWithin(p, radius, (i, d) => {
      const w = brushWeight(d, radius, falloff);
      if (this.welds) this.welds.forEachMember(i, (m) => this.raise(m, w));
      else this.raise(i, w);
    });
  }

  private raise(i: number, w: number): void {
    if (w <= this.weight[i]) return;
    if (this.weight[i] === 0) this.touched.push(i);
    this.weight[i] = w;
    const { mode, value } = this.settings;
    if (mode === 'response') {
      const before = this.before.response[i];
      const next = Math.fround(before + (value - before) * w);
      if (next !== this.paint.response[i]) {
        this.paint.response[i] = next;
        this.changedSinceTake = true;
      }
    } else if (w >= 0.5) {
      const pin = mode === 'pin' ? 1 : 0;
      if (this.paint.pins[i] !== pin) {
        this.paint.pins[i] = pin;
        this.changedSinceTake = true;
      }
    }
  }
}
