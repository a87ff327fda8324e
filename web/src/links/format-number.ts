// Numbers in links: as short as possible, and exact for the core.
//
// The core holds every real-valued parameter as an f32 (it parses the JSON number as a double and
// rounds it to f32). Two decimals that round to the same f32 give the same frames, bit for bit, so a
// link only needs the shortest decimal that rounds back to that f32: 0.006 rather than
// 0.006000000052154064. Whole numbers are printed exactly instead (u32 fields such as the seed go
// beyond f32's 24-bit integers, and a whole number rounds to the same f32 either way).

/**
 * The shortest decimal text that reads back (as a double, then rounded to f32) as the same f32 as
 * `x`; whole numbers exactly. `-0` prints as `0`, as JSON.stringify (the app's path to the core)
 * does. Not meant for NaN or infinities (no valid parameter is one).
 */
export function formatF32(x: number): string {
  if (Object.is(x, -0)) return '0';
  if (Number.isInteger(x)) return String(x);
  const f = Math.fround(x);
  // 9 significant digits always identify an f32; most values need far fewer.
  for (let digits = 1; digits <= 9; digits++) {
    const text = f.toPrecision(digits);
    // Number(...) then String(...) drops toPrecision's trailing zeros and exponent forms like 1.0e-3.
    if (Math.fround(Number(text)) === f) return String(Number(text));
  }
  return String(f);
}

/**
 * Strict decimal syntax: no hex, no "Infinity", no empty string, no whitespace. Each run of digits
 * has one way to match (the fraction's digits only after a point), so a long run that fails at its
 * end is rejected in linear time: `\d+\.?\d*` would try every split of the run between its two
 * digit groups.
 */
const DECIMAL = /^[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:e[+-]?\d+)?$/i;

/** Reads a number written by {@link formatF32} (or typed by hand); undefined if it is not one. */
export function parseDecimal(text: string): number | undefined {
  if (!DECIMAL.test(text)) return undefined;
  const x = Number(text);
  return Number.isFinite(x) ? x : undefined;
}
