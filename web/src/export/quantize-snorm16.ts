/**
 * Quantises values to glTF SHORT normalized: stored integer round(x / scale · 32767), read back by
 * every loader as max(c / 32767, -1) · scale (the scale is carried elsewhere, e.g. by the weights).
 * Values must satisfy |x| <= scale; the rounding error is at most scale / 65534.
 */
export function quantizeSnorm16(values: ArrayLike<number>, scale = 1): Int16Array {
  const out = new Int16Array(values.length);
  const k = 32767 / scale;
  for (let i = 0; i < values.length; i++) out[i] = Math.max(-32767, Math.min(32767, Math.round(values[i] * k)));
  return out;
}

/** What a loader reads back from {@link quantizeSnorm16} (without the scale). */
export function dequantizeSnorm16(c: number): number {
  return Math.max(c / 32767, -1);
}
