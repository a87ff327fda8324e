/**
 * Quantises values to glTF BYTE (8 bits) or SHORT (16 bits) normalized: stored integer
 * round(x / scale · M) with M = 127 or 32767, read back by every loader as max(c / M, -1) · scale
 * (the scale is carried elsewhere, e.g. by the animation weights). Values must satisfy |x| <= scale;
 * the rounding error is at most scale / (2M).
 */
export function quantizeSnorm(values: ArrayLike<number>, bits: 8 | 16, scale = 1): Int8Array | Int16Array {
  const m = bits === 8 ? 127 : 32767;
  const out = bits === 8 ? new Int8Array(values.length) : new Int16Array(values.length);
  const k = m / scale;
  for (let i = 0; i < values.length; i++) out[i] = Math.max(-m, Math.min(m, Math.round(values[i] * k)));
  return out;
}

/** What a loader reads back from {@link quantizeSnorm} (without the scale). */
export function dequantizeSnorm(c: number, bits: 8 | 16): number {
  return Math.max(c / (bits === 8 ? 127 : 32767), -1);
}
