// The editor's model→screen mapping. Model = material space (metres, v up); screen = CSS pixels
// of the canvas (y down). Everything the editor draws or hit-tests goes through one instance, so a
// handle lands under the cursor at every pan, zoom and rotation.
//
// The view may be rotated (a UV layout is not always upright: the pins go at the top). Model points
// are first turned by `rotation` about the model origin into the *view frame* (p, q), which is then
// panned and zoomed; at rotation 0 the view frame is the model.

/** An axis-aligned box in material space: [minU, minV, maxU, maxV]. */
export type Bounds = readonly [number, number, number, number];

interface ScreenPoint {
  x: number;
  y: number;
}

export interface ModelPoint {
  u: number;
  v: number;
}

/** Zoom limits in pixels per metre: from a whole 10 m scene on a phone to a millimetre per 5 px. */
export const MIN_SCALE = 20;
export const MAX_SCALE = 5000;

export class ViewTransform {
  /** Pixels per metre. */
  scale = 300;
  /** The view-frame point at the centre of the canvas (the model point when rotation is 0). */
  centerU = 0;
  centerV = 0;
  /** Counter-clockwise turn of the pattern on screen, radians. */
  private angle = 0;
  private cos = 1;
  private sin = 0;

  get rotation(): number {
    return this.angle;
  }

  /** Turns the view (radians, counter-clockwise); the caller re-fits or pans as it wants. */
  setRotation(angle: number): void {
    const a = Number.isFinite(angle) ? Math.atan2(Math.sin(angle), Math.cos(angle)) : 0;
    this.angle = a;
    // Exact quarter turns keep exact axes (no 6e-17 in place of 0).
    const quarter = Math.round(a / (Math.PI / 2));
    if (Math.abs(a - (quarter * Math.PI) / 2) < 1e-12) {
      const k = ((quarter % 4) + 4) % 4;
      this.cos = [1, 0, -1, 0][k];
      this.sin = [0, 1, 0, -1][k];
    } else {
      this.cos = Math.cos(a);
      this.sin = Math.sin(a);
    }
  }

  /** A model point in the view frame. */
  toView(u: number, v: number): { p: number; q: number } {
    return { p: this.cos * u - this.sin * v, q: this.sin * u + this.cos * v };
  }

  /** A model direction on screen (pixels per metre of it; y down). */
  toScreenDirection(du: number, dv: number): ScreenPoint {
    return { x: (this.cos * du - this.sin * dv) * this.scale, y: -(this.sin * du + this.cos * dv) * this.scale };
  }
  /** Canvas size in CSS pixels. */
  width = 1;
  height = 1;

  setSize(width: number, height: number): void {
    this.width = Math.max(1, width);
    this.height = Math.max(1, height);
  }

  /** A view-frame p as a screen x (the model u when rotation is 0). */
  toScreenX(p: number): number {
    return this.width / 2 + (p - this.centerU) * this.scale;
  }

  /** A view-frame q as a screen y (the model v when rotation is 0). */
  toScreenY(q: number): number {
    return this.height / 2 - (q - this.centerV) * this.scale;
  }

  toScreen(u: number, v: number): ScreenPoint {
    return { x: this.toScreenX(this.cos * u - this.sin * v), y: this.toScreenY(this.sin * u + this.cos * v) };
  }

  /** A screen point in the view frame. */
  toViewAt(x: number, y: number): { p: number; q: number } {
    return { p: this.centerU + (x - this.width / 2) / this.scale, q: this.centerV - (y - this.height / 2) / this.scale };
  }

  toModel(x: number, y: number): ModelPoint {
    const { p, q } = this.toViewAt(x, y);
    return { u: this.cos * p + this.sin * q, v: -this.sin * p + this.cos * q };
  }

  /** A length in metres as pixels. */
  toScreenLength(metres: number): number {
    return metres * this.scale;
  }

  /** Moves the view so the content follows the pointer by (dx, dy) pixels. */
  panBy(dx: number, dy: number): void {
    this.centerU -= dx / this.scale;
    this.centerV += dy / this.scale;
  }

  /** Zooms by `factor` keeping the model point under screen point (x, y) fixed. */
  zoomAt(x: number, y: number, factor: number): void {
    const anchor = this.toViewAt(x, y);
    this.scale = Math.min(MAX_SCALE, Math.max(MIN_SCALE, this.scale * factor));
    this.centerU = anchor.p - (x - this.width / 2) / this.scale;
    this.centerV = anchor.q + (y - this.height / 2) / this.scale;
  }

  /** Frames `bounds` in the canvas with `margin` pixels free on every side. */
  fit(bounds: Bounds, margin = 32): void {
    const [minU, minV, maxU, maxV] = this.viewBounds(bounds);
    const w = Math.max(maxU - minU, 1e-3);
    const h = Math.max(maxV - minV, 1e-3);
    const sx = (this.width - 2 * margin) / w;
    const sy = (this.height - 2 * margin) / h;
    this.scale = Math.min(MAX_SCALE, Math.max(MIN_SCALE, Math.min(sx, sy)));
    this.centerU = (minU + maxU) / 2;
    this.centerV = (minV + maxV) / 2;
  }

  /** A model box as the view frame's box around its turned corners. */
  private viewBounds(bounds: Bounds): [number, number, number, number] {
    const [minU, minV, maxU, maxV] = bounds;
    if (this.sin === 0 && this.cos === 1) return [minU, minV, maxU, maxV];
    const corners = [this.toView(minU, minV), this.toView(maxU, minV), this.toView(minU, maxV), this.toView(maxU, maxV)];
    return [
      Math.min(...corners.map((c) => c.p)),
      Math.min(...corners.map((c) => c.q)),
      Math.max(...corners.map((c) => c.p)),
      Math.max(...corners.map((c) => c.q)),
    ];
  }

  /**
   * The canvas 2D transform that maps model coordinates to device pixels, for drawing whole paths
   * built in metres (then line widths must be divided by `scale * dpr`).
   */
  canvasMatrix(dpr: number): [number, number, number, number, number, number] {
    const s = this.scale * dpr;
    const e = (this.width / 2 - this.centerU * this.scale) * dpr;
    const f = (this.height / 2 + this.centerV * this.scale) * dpr;
    // x = s(cos·u − sin·v) + e, y = −s(sin·u + cos·v) + f, as setTransform(a, b, c, d, e, f) reads it.
    return [s * this.cos, -s * this.sin, -s * this.sin, -s * this.cos, e, f];
  }
}

/** The union of boxes, ignoring non-finite ones. */
export function unionBounds(...boxes: Bounds[]): [number, number, number, number] {
  let minU = Infinity;
  let minV = Infinity;
  let maxU = -Infinity;
  let maxV = -Infinity;
  for (const [a, b, c, d] of boxes) {
    if (![a, b, c, d].every(Number.isFinite)) continue;
    minU = Math.min(minU, a);
    minV = Math.min(minV, b);
    maxU = Math.max(maxU, c);
    maxV = Math.max(maxV, d);
  }
  return Number.isFinite(minU) ? [minU, minV, maxU, maxV] : [0, 0, 1, 1];
}
