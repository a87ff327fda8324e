// The paint overlay: a per-vertex value on the pattern (the deformability k, or the painted
// response) drawn as colour, with pinned vertices outlined, while the brush is in use. The value is
// quantised to a few levels and each level's triangles are filled as one path: a 100k-triangle cape
// costs LEVELS fills per redraw, not one per triangle, so it keeps up with a stroke.

/** Colour levels of the ramp (and fills per redraw). */
export const OVERLAY_LEVELS = 24;

/** What the overlay shows. */
export type OverlayValue = 'deformability' | 'response';

/**
 * The ramp, from 0 (held still: dark blue) to 1 (free: warm yellow), as sRGB stops a colour-blind
 * viewer can still read by lightness.
 */
const RAMP: readonly (readonly [number, number, number])[] = [
  [40, 30, 110],
  [40, 110, 160],
  [60, 170, 120],
  [240, 210, 60],
];

/** The ramp's colour at `t` (clamped to 0–1), as `rgb(r, g, b)`. */
export function rampColour(t: number): string {
  const x = Math.min(1, Math.max(0, Number.isFinite(t) ? t : 0)) * (RAMP.length - 1);
  const i = Math.min(RAMP.length - 2, Math.floor(x));
  const f = x - i;
  const [r, g, b] = RAMP[i].map((c, k) => Math.round(c + (RAMP[i + 1][k] - c) * f));
  return `rgb(${r}, ${g}, ${b})`;
}

/** Each triangle's level: the mean of its vertices' values, quantised to `levels` (0 … levels − 1). */
export function triangleLevels(indices: Uint32Array, values: Float32Array, levels = OVERLAY_LEVELS): Uint8Array {
  const out = new Uint8Array(indices.length / 3);
  for (let t = 0; t < out.length; t++) {
    const mean = (values[indices[3 * t]] + values[indices[3 * t + 1]] + values[indices[3 * t + 2]]) / 3;
    const clamped = Math.min(1, Math.max(0, Number.isFinite(mean) ? mean : 0));
    out[t] = Math.min(levels - 1, Math.floor(clamped * levels));
  }
  return out;
}

/**
 * Draws the overlay on `ctx`, whose transform maps metres (material space) to the canvas; `px` is
 * one CSS pixel in metres. `pins`, when given, marks pinned vertices with a dot.
 */
export function drawPaintOverlay(
  ctx: CanvasRenderingContext2D,
  uvs: Float32Array,
  indices: Uint32Array,
  values: Float32Array,
  pins: Uint8Array | undefined,
  px: number,
): void {
  const levels = triangleLevels(indices, values);
  const paths = Array.from({ length: OVERLAY_LEVELS }, () => new Path2D());
  for (let t = 0; t < levels.length; t++) {
    const path = paths[levels[t]];
    const a = indices[3 * t];
    const b = indices[3 * t + 1];
    const c = indices[3 * t + 2];
    path.moveTo(uvs[2 * a], uvs[2 * a + 1]);
    path.lineTo(uvs[2 * b], uvs[2 * b + 1]);
    path.lineTo(uvs[2 * c], uvs[2 * c + 1]);
    path.closePath();
  }
  ctx.save();
  ctx.globalAlpha = 0.75;
  paths.forEach((path, level) => {
    ctx.fillStyle = rampColour((level + 0.5) / OVERLAY_LEVELS);
    ctx.fill(path);
  });
  ctx.restore();
  if (!pins) return;
  const dots = new Path2D();
  const r = 1.5 * px;
  for (let i = 0; i < pins.length; i++) {
    if (pins[i] === 0) continue;
    dots.moveTo(uvs[2 * i] + r, uvs[2 * i + 1]);
    dots.arc(uvs[2 * i], uvs[2 * i + 1], r, 0, 2 * Math.PI);
  }
  ctx.fillStyle = 'rgba(255, 255, 255, 0.85)';
  ctx.fill(dots);
}
