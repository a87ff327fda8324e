import { zlibSync } from 'fflate';

/** Options of {@link encodeExr}. */
interface EncodeExrOptions {
  /**
   * `zip`: OpenEXR's ZIP_COMPRESSION (blocks of 16 scanlines, bytes split into halves and
   * delta-coded, then zlib), lossless and read by every OpenEXR reader; `none` (default): raw scanlines. A VAT's floats are close to random in their low bytes,
   * so ZIP saves about an eighth of the size for twenty times the time (1024 × 1440 texels: 0.5 s
   * raw against 13 s with fflate's zlib, 15.6 MB against 17.7 MB).
   */
  compression: 'none' | 'zip';
}

const ENCODE_EXR_DEFAULTS: EncodeExrOptions = { compression: 'none' };

/** Scanlines per chunk: 1 uncompressed, 16 for ZIP_COMPRESSION (the OpenEXR file layout's values). */
const LINES = { none: 1, zip: 16 } as const;
const COMPRESSION_CODE = { none: 0, zip: 3 } as const;
/** OpenEXR's pixel type FLOAT (32-bit IEEE). */
const PIXEL_FLOAT = 2;

/**
 * A single-part scanline OpenEXR file of `width × height` float32 RGB pixels from `rgb` (3 floats
 * per pixel, rows from the image's top: EXR's y runs down). The header has the attributes every
 * reader requires, in the order OpenEXR writes them: `channels` (B, G, R: channels are listed
 * alphabetically, and each line stores them in that order), `compression`, `dataWindow`,
 * `displayWindow`, `lineOrder` (increasing y), `pixelAspectRatio`, `screenWindowCenter`,
 * `screenWindowWidth`; then the offset table (one uint64 per chunk) and the chunks. Little-endian
 * throughout, as the format is. Pure TypeScript over fflate, so it runs in the export worker too.
 */
export function encodeExr(width: number, height: number, rgb: Float32Array, options: Partial<EncodeExrOptions> = {}): Uint8Array {
  const o = { ...ENCODE_EXR_DEFAULTS, ...options };
  if (!(Number.isInteger(width) && Number.isInteger(height) && width >= 1 && height >= 1)) {
    throw new RangeError(`an EXR needs a whole width and height of at least 1 (got ${width} × ${height})`);
  }
  if (rgb.length !== width * height * 3)
    throw new RangeError(`${width} × ${height} RGB pixels need ${width * height * 3} floats, got ${rgb.length}`);
  const header = new HeaderWriter();
  header.bytes([0x76, 0x2f, 0x31, 0x01]); // magic number 20000630
  header.int32(2); // version 2, single-part scanline, short names
  const channels = ['B', 'G', 'R'];
  header.attribute('channels', 'chlist', channels.length * 18 + 1, () => {
    for (const name of channels) {
      header.string(name);
      header.int32(PIXEL_FLOAT);
      header.bytes([0, 0, 0, 0]); // pLinear 0, three reserved bytes
      header.int32(1); // x sampling
      header.int32(1); // y sampling
    }
    header.bytes([0]);
  });
  header.attribute('compression', 'compression', 1, () => header.bytes([COMPRESSION_CODE[o.compression]]));
  const box = () => [0, 0, width - 1, height - 1].forEach((v) => header.int32(v));
  header.attribute('dataWindow', 'box2i', 16, box);
  header.attribute('displayWindow', 'box2i', 16, box);
  header.attribute('lineOrder', 'lineOrder', 1, () => header.bytes([0]));
  header.attribute('pixelAspectRatio', 'float', 4, () => header.float32(1));
  header.attribute('screenWindowCenter', 'v2f', 8, () => {
    header.float32(0);
    header.float32(0);
  });
  header.attribute('screenWindowWidth', 'float', 4, () => header.float32(1));
  header.bytes([0]); // end of header

  const lines = LINES[o.compression];
  const chunkCount = Math.ceil(height / lines);
  const lineBytes = width * channels.length * 4;
  // RGB in, B G R planes out: a line holds each channel's `width` values in turn.
  const plane = [2, 1, 0];
  const chunks: Uint8Array[] = [];
  for (let c = 0; c < chunkCount; c++) {
    const y0 = c * lines;
    const count = Math.min(lines, height - y0);
    const raw = new Uint8Array(count * lineBytes);
    const view = new DataView(raw.buffer);
    for (let l = 0; l < count; l++) {
      const row = (y0 + l) * width * 3;
      for (let p = 0; p < 3; p++) {
        const at = l * lineBytes + p * width * 4;
        for (let x = 0; x < width; x++) view.setFloat32(at + x * 4, rgb[row + x * 3 + plane[p]], true);
      }
    }
    let data = raw;
    if (o.compression === 'zip') {
      const packed = zlibSync(splitAndDelta(raw), { level: 6 });
      // A reader takes a chunk no smaller than its raw size as stored raw, as OpenEXR writes it.
      if (packed.length < raw.length) data = packed;
    }
    const out = new Uint8Array(8 + data.length);
    const chunkView = new DataView(out.buffer);
    chunkView.setInt32(0, y0, true);
    chunkView.setInt32(4, data.length, true);
    out.set(data, 8);
    chunks.push(out);
  }
  const head = header.finish();
  const total = head.length + chunkCount * 8 + chunks.reduce((s, c) => s + c.length, 0);
  const file = new Uint8Array(total);
  const view = new DataView(file.buffer);
  file.set(head, 0);
  let offset = head.length + chunkCount * 8;
  for (let c = 0; c < chunkCount; c++) {
    view.setBigUint64(head.length + c * 8, BigInt(offset), true);
    file.set(chunks[c], offset);
    offset += chunks[c].length;
  }
  return file;
}

/**
 * ZIP_COMPRESSION's preprocessing: the even-indexed bytes, then the odd-indexed ones (so the high
 * bytes of neighbouring values sit together), then each byte replaced by its difference from the
 * previous one plus 128.
 */
function splitAndDelta(raw: Uint8Array): Uint8Array {
  const out = new Uint8Array(raw.length);
  const half = Math.floor((raw.length + 1) / 2);
  for (let i = 0, a = 0, b = half; i < raw.length; i++) {
    if (i % 2 === 0) out[a++] = raw[i];
    else out[b++] = raw[i];
  }
  let previous = out[0];
  for (let i = 1; i < out.length; i++) {
    const value = out[i];
    out[i] = (value - previous + 128 + 256) & 0xff;
    previous = value;
  }
  return out;
}

/** Little-endian bytes of an EXR header. */
class HeaderWriter {
  private readonly parts: number[] = [];
  private readonly scratch = new DataView(new ArrayBuffer(4));

  bytes(values: ArrayLike<number>): void {
    for (let i = 0; i < values.length; i++) this.parts.push(values[i]);
  }
  int32(value: number): void {
    this.scratch.setInt32(0, value, true);
    this.bytes(new Uint8Array(this.scratch.buffer));
  }
  float32(value: number): void {
    this.scratch.setFloat32(0, value, true);
    this.bytes(new Uint8Array(this.scratch.buffer));
  }
  /** A null-terminated ASCII string. */
  string(text: string): void {
    for (let i = 0; i < text.length; i++) this.parts.push(text.charCodeAt(i));
    this.parts.push(0);
  }
  /** name, type, size, then the value `write` adds (which must be `size` bytes). */
  attribute(name: string, type: string, size: number, write: () => void): void {
    this.string(name);
    this.string(type);
    this.int32(size);
    const before = this.parts.length;
    write();
    if (this.parts.length - before !== size)
      throw new Error(`EXR attribute ${name}: wrote ${this.parts.length - before} bytes, declared ${size}`);
  }
  finish(): Uint8Array {
    return Uint8Array.from(this.parts);
  }
}
