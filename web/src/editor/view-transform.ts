// The editor's model→screen mapping. Model = material space (metres, v up); screen = CSS pixels
// of the canvas (y down). Everything the editor draws or hit-tests goes through one instance, so a
// handle lands under the cursor at every pan and zoom.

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
  /** The model point at the centre of the canvas. */
  centerU = 0;
  centerV = 0;
  /** Canvas size in CSS pixels. */
  width = 1;
  height = 1;

  setSize(width: number, height: number): void {
    this.width = Math.max(1, width);
    this.height = Math.max(1, height);
  }

  toScreenX(u: number): number {
    return this.width / 2 + (u - this.centerU) * this.scale;
  }

  toScreenY(v: number): number {
    return this.height / 2 - (v - this.centerV) * this.scale;
  }

  toScreen(u: number, v: number): ScreenPoint {
    return { x: this.toScreenX(u), y: this.toScreenY(v) };
  }

  toModel(x: number, y: number): ModelPoint {
    return {
      u: this.centerU + (x - this.width / 2) / this.scale,
      v: this.centerV - (y - this.height / 2) / this.scale,
    };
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
    const anchor = this.toModel(x, y);
    this.scale = Math.min(MAX_SCALE, Math.max(MIN_SCALE, this.scale * factor));
    this.centerU = anchor.u - (x - this.width / 2) / this.scale;
    this.centerV = anchor.v + (y - this.height / 2) / this.scale;
  }

  /** Frames `bounds` in the canvas with `margin` pixels free on every side. */
  fit(bounds: Bounds, margin = 32): void {
    const [minU, minV, maxU, maxV] = bounds;
    const w = Math.max(maxU - minU, 1e-3);
    const h = Math.max(maxV - minV, 1e-3);
    const sx = (this.width - 2 * margin) / w;
    const sy = (this.height - 2 * margin) / h;
    this.scale = Math.min(MAX_SCALE, Math.max(MIN_SCALE, Math.min(sx, sy)));
    this.centerU = (minU + maxU) / 2;
    this.centerV = (minV + maxV) / 2;
  }

  /**
   * The canvas 2D transform that maps model coordinates to device pixels, for drawing whole paths
   * built in metres (then line widths must be divided by `scale * dpr`).
   */
  canvasMatrix(dpr: number): [number, number, number, number, number, number] {
    const s = this.scale * dpr;
    return [s, 0, 0, -s, (this.width / 2 - this.centerU * this.scale) * dpr, (this.height / 2 + this.centerV * this.scale) * dpr];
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
