import { ExportInputError } from './types.js';

/** Exact powers of ten (a double holds 10^p exactly up to p = 22). */
const POW10 = Array.from({ length: 23 }, (_, p) => 10 ** p);

/** Largest text we build: a browser's ArrayBuffer may not grow past about 2 GB. */
export const MAX_USDA_BYTES = 2 ** 31 - 1;

/**
 * The shortest decimal that reads back as the same float32 as `f` when parsed as a double and
 * rounded to float32, which is how USD's text reader (and JavaScript's Math.fround(Number(text)))
 * read a `float`. Returned as the integer digits `k` and the power `p` of the value k · 10^−p,
 * trailing zeros stripped; undefined beyond 10^±22 (the caller falls back to String). Nine
 * significant digits always identify a float32; fewer are tried from eight down until one fails
 * (if d digits read back, so do d + 1: the nearer rounding stays inside the float's interval), so
 * the typical coordinate costs two or three tries. Integer arithmetic throughout: String(double) is
 * the slow part of writing millions of coordinates.
 */
function shortestFloat32(f: number): { k: number; p: number } | undefined {
  const a = Math.abs(f);
  const e = Math.floor(Math.log10(a));
  if (8 - e > 22 || -e < -22) return undefined;
  let k = 0;
  let p = 0;
  for (let d = 9; d >= 1; d--) {
    const pd = d - 1 - e;
    const kd = pd >= 0 ? Math.round(a * POW10[pd]) : Math.round(a / POW10[-pd]);
    // kd / 10^pd (or kd · 10^−pd) is the correctly rounded double of the decimal, as a parser makes it.
    const x = pd >= 0 ? kd / POW10[pd] : kd * POW10[-pd];
    if (Math.fround(x) !== a) break;
    k = kd;
    p = pd;
  }
  // A wrong guess of the exponent e (log10 near a power of ten) can leave nine digits short: fall back.
  if (k === 0) return undefined;
  while (k % 10 === 0) {
    k /= 10;
    p--;
  }
  return { k, p };
}

/** {@link shortestFloat32} as text (the writer emits the same bytes without making strings). */
export function formatFloat32(f: number): string {
  const w = new UsdaWriter(32);
  w.f32(f);
  return w.text();
}

/**
 * A valid USD prim name (an identifier: a letter or underscore, then letters, digits and
 * underscores) for a name from the user's file: other characters become underscores, a leading digit
 * gets an underscore in front, and an empty name becomes `fallback`.
 */
export function usdIdentifier(name: string, fallback: string): string {
  const cleaned = name.replace(/[^A-Za-z0-9_]/g, '_');
  if (cleaned === '' || /^_*$/.test(cleaned)) return fallback;
  return /^[0-9]/.test(cleaned) ? `_${cleaned}` : cleaned;
}

/** A usda string literal: double quotes, with backslash, quote and control characters escaped. */
export function usdString(text: string): string {
  // eslint-disable-next-line no-control-regex
  const escaped = text.replace(/[\\"\u0000-\u001f\u007f]/g, (c) => {
    switch (c) {
      case '\\':
        return '\\\\';
      case '"':
        return '\\"';
      case '\n':
        return '\\n';
      case '\r':
        return '\\r';
      case '\t':
        return '\\t';
      default:
        return `\\x${c.charCodeAt(0).toString(16).padStart(2, '0')}`;
    }
  });
  return `"${escaped}"`;
}

/**
 * A usda file built as bytes in one growing buffer (doubling as it fills), so a bake of hundreds of
 * megabytes of text never becomes one JavaScript string or a chain of concatenations. Past
 * {@link MAX_USDA_BYTES} it stops with an {@link ExportInputError}.
 */
export class UsdaWriter {
  private bytes: Uint8Array;
  private at = 0;
  private readonly encoder = new TextEncoder();

  constructor(capacity: number) {
    this.bytes = new Uint8Array(Math.max(256, Math.min(MAX_USDA_BYTES, Math.ceil(capacity))));
  }

  /** Bytes written so far. */
  get length(): number {
    return this.at;
  }

  private reserve(more: number): void {
    const need = this.at + more;
    if (need <= this.bytes.length) return;
    if (need > MAX_USDA_BYTES) {
      throw new ExportInputError(
        `the USD text would exceed ${(MAX_USDA_BYTES / 2 ** 30).toFixed(0)} GB; export fewer frames or vertices, or use the point cache (pc2)`,
      );
    }
    const grown = new Uint8Array(Math.min(MAX_USDA_BYTES, Math.max(need, this.bytes.length * 2)));
    grown.set(this.bytes.subarray(0, this.at));
    this.bytes = grown;
  }

  /** ASCII text (keywords, punctuation, identifiers): one byte per character. */
  ascii(s: string): this {
    this.reserve(s.length);
    for (let i = 0; i < s.length; i++) this.bytes[this.at++] = s.charCodeAt(i);
    return this;
  }

  /** Any text, as UTF-8 (string literals from the user's file or the recipe). */
  utf8(s: string): this {
    this.reserve(s.length * 3);
    this.at += this.encoder.encodeInto(s, this.bytes.subarray(this.at)).written;
    return this;
  }

  /** A whole number (counts, indices, time codes), without making a string. */
  int(n: number): this {
    this.reserve(24);
    if (n < 0) {
      this.bytes[this.at++] = 45; // '-'
      n = -n;
    }
    if (!Number.isSafeInteger(n)) return this.ascii(String(n));
    this.digits(n, n === 0 ? 1 : Math.floor(Math.log10(n)) + 1);
    return this;
  }

  /** A double as JavaScript's shortest round-trip text (matrices, frame rates: few of them). */
  f64(x: number): this {
    if (!Number.isFinite(x)) return this.ascii(Number.isNaN(x) ? 'nan' : x > 0 ? 'inf' : '-inf');
    return this.ascii(Object.is(x, -0) ? '0' : String(x));
  }

  /** A float32 in its shortest round-trip text ({@link shortestFloat32}); NaN and infinities as usda spells them. */
  f32(x: number): this {
    const f = Math.fround(x);
    // −0 keeps its sign (a normal's zero component may be one), so the text reads back bit for bit.
    if (f === 0) return this.ascii(Object.is(f, -0) ? '-0' : '0');
    if (!Number.isFinite(f)) return this.ascii(Number.isNaN(f) ? 'nan' : f > 0 ? 'inf' : '-inf');
    const s = shortestFloat32(f);
    if (!s) return this.ascii(String(f));
    this.reserve(32);
    if (f < 0) this.bytes[this.at++] = 45; // '-'
    const { k, p } = s;
    const nd = Math.floor(Math.log10(k)) + 1;
    // Decimal exponent of the leading digit; plain notation from 1e-7 to 1e21, as JavaScript prints.
    const lead = nd - 1 - p;
    if (lead < -7 || lead >= 21) {
      this.digits(Math.floor(k / POW10[nd - 1]), 1);
      if (nd > 1) {
        this.bytes[this.at++] = 46; // '.'
        this.digits(k % POW10[nd - 1], nd - 1);
      }
      this.bytes[this.at++] = 101; // 'e'
      this.ascii(lead < 0 ? '-' : '+');
      return this.int(Math.abs(lead));
    }
    if (p <= 0) {
      this.digits(k, nd);
      for (let i = 0; i < -p; i++) this.bytes[this.at++] = 48;
    } else if (p >= nd) {
      this.bytes[this.at++] = 48; // '0'
      this.bytes[this.at++] = 46; // '.'
      for (let i = 0; i < p - nd; i++) this.bytes[this.at++] = 48;
      this.digits(k, nd);
    } else {
      this.digits(Math.floor(k / POW10[p]), nd - p);
      this.bytes[this.at++] = 46;
      this.digits(k % POW10[p], p);
    }
    return this;
  }

  /** `count` decimal digits of a non-negative integer, leading zeros kept. */
  private digits(n: number, count: number): void {
    this.reserve(count);
    const bytes = this.bytes;
    const end = this.at + count;
    if (n <= 0x7fffffff) {
      // Small integers (every float's digits, most indices) in int32 arithmetic: fast division.
      let m = n | 0;
      for (let i = end - 1; i >= this.at; i--) {
        const q = (m / 10) | 0;
        bytes[i] = 48 + m - q * 10;
        m = q;
      }
    } else {
      for (let i = end - 1; i >= this.at; i--) {
        bytes[i] = 48 + (n % 10);
        n = Math.floor(n / 10);
      }
    }
    this.at = end;
  }

  /** The bytes written: trimmed by a copy when the slack is large, else a view (no second copy of a big file). */
  finish(): Uint8Array {
    return this.at < this.bytes.length * 0.875 ? this.bytes.slice(0, this.at) : this.bytes.subarray(0, this.at);
  }

  /** What was written, as text (for small pieces and tests). */
  text(): string {
    return new TextDecoder().decode(this.bytes.subarray(0, this.at));
  }
}
