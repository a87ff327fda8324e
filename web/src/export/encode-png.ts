import { zlibSync } from 'fflate';

/** Options of {@link encodePng16}. */
interface EncodePng16Options {
  /** zlib level, 0 (store) … 9 (smallest); 6 is zlib's own default balance of time and size. */
  level: 0 | 1 | 2 | 3 | 4 | 5 | 6 | 7 | 8 | 9;
}

const ENCODE_PNG16_DEFAULTS: EncodePng16Options = { level: 6 };

const SIGNATURE = [0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a];
/** Bytes per pixel of 16-bit RGB, the distance the Sub filter looks back. */
const PIXEL_BYTES = 6;

/**
 * A 16-bit RGB PNG (colour type 2, bit depth 16, no interlace) of `width × height` pixels from
 * `rgb` (3 values 0…65535 per pixel, rows from the image's top). PNG stores 16-bit samples
 * big-endian. Each row takes the filter (None, Sub or Up) whose bytes have the smallest sum of
 * absolute values as signed bytes, the heuristic the PNG specification recommends. No gAMA, sRGB or
 * iCCP chunk: the samples are data, not colours. Pure TypeScript over fflate, so it runs in the
 * export worker as in Node.
 */
export function encodePng16(width: number, height: number, rgb: Uint16Array, options: Partial<EncodePng16Options> = {}): Uint8Array {
  const o = { ...ENCODE_PNG16_DEFAULTS, ...options };
  if (!(Number.isInteger(width) && Number.isInteger(height) && width >= 1 && height >= 1)) {
    throw new RangeError(`a PNG needs a whole width and height of at least 1 (got ${width} × ${height})`);
  }
  if (rgb.length !== width * height * 3)
    throw new RangeError(`${width} × ${height} RGB pixels need ${width * height * 3} samples, got ${rgb.length}`);
  const rowBytes = width * PIXEL_BYTES;
  const raw = new Uint8Array(height * (rowBytes + 1));
  let previous = new Uint8Array(rowBytes);
  let current = new Uint8Array(rowBytes);
  const sub = new Uint8Array(rowBytes);
  const up = new Uint8Array(rowBytes);
  for (let y = 0; y < height; y++) {
    for (let i = 0, s = y * width * 3; i < rowBytes; i += 2, s++) {
      current[i] = rgb[s] >>> 8;
      current[i + 1] = rgb[s] & 0xff;
    }
    let costNone = 0;
    let costSub = 0;
    let costUp = 0;
    for (let i = 0; i < rowBytes; i++) {
      sub[i] = (current[i] - (i >= PIXEL_BYTES ? current[i - PIXEL_BYTES] : 0)) & 0xff;
      up[i] = (current[i] - previous[i]) & 0xff;
      costNone += signedCost(current[i]);
      costSub += signedCost(sub[i]);
      costUp += signedCost(up[i]);
    }
    const at = y * (rowBytes + 1);
    if (costSub <= costNone && costSub <= costUp) {
      raw[at] = 1;
      raw.set(sub, at + 1);
    } else if (costUp <= costNone) {
      raw[at] = 2;
      raw.set(up, at + 1);
    } else {
      raw[at] = 0;
      raw.set(current, at + 1);
    }
    [previous, current] = [current, previous];
  }
  const header = new Uint8Array(13);
  const view = new DataView(header.buffer);
  view.setUint32(0, width);
  view.setUint32(4, height);
  header.set([16, 2, 0, 0, 0], 8);
  const parts = [
    Uint8Array.from(SIGNATURE),
    chunk('IHDR', header),
    chunk('IDAT', zlibSync(raw, { level: o.level })),
    chunk('IEND', new Uint8Array(0)),
  ];
  const out = new Uint8Array(parts.reduce((s, p) => s + p.length, 0));
  let offset = 0;
  for (const p of parts) {
    out.set(p, offset);
    offset += p.length;
  }
  return out;
}

function signedCost(byte: number): number {
  return byte < 128 ? byte : 256 - byte;
}

/** One PNG chunk: length, type, data, CRC-32 of type and data (all big-endian). */
function chunk(type: string, data: Uint8Array): Uint8Array {
  const out = new Uint8Array(12 + data.length);
  const view = new DataView(out.buffer);
  view.setUint32(0, data.length);
  for (let i = 0; i < 4; i++) out[4 + i] = type.charCodeAt(i);
  out.set(data, 8);
  view.setUint32(8 + data.length, crc32(out.subarray(4, 8 + data.length)));
  return out;
}

let crcTable: Uint32Array | undefined;

/** CRC-32 (polynomial 0xEDB88320, as PNG and zlib's crc32 use). */
function crc32(bytes: Uint8Array): number {
  if (!crcTable) {
    crcTable = new Uint32Array(256);
    for (let n = 0; n < 256; n++) {
      let c = n;
      for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
      crcTable[n] = c >>> 0;
    }
  }
  let crc = 0xffffffff;
  for (let i = 0; i < bytes.length; i++) crc = crcTable[(crc ^ bytes[i]) & 0xff] ^ (crc >>> 8);
  return (crc ^ 0xffffffff) >>> 0;
}
