// The VAT export read back by decoders not written here, following only the sidecar JSON and the
// rest glb's TEXCOORD_1: the 16-bit PNGs by pngjs, the EXRs by three.js's EXRLoader, the glb by the
// Khronos glTF-Validator and three.js's GLTFLoader. Positions and normals are compared with the
// bake (synthetic, and the real core's default scene) within each encoding's quantisation bound;
// the player's per-vertex math (vat-player.ts, mirrored by its GLSL) is run on the CPU the same way.
import { Mesh } from 'three';
import type { BufferAttribute } from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { EXRLoader } from 'three/examples/jsm/loaders/EXRLoader.js';
import { FloatType } from 'three';
import { PNG } from 'pngjs';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { Billow, defaultParams } from '../src/core/billow.js';
import { bakeFrames } from '../src/export/bake-frames.js';
import { encodeBake, exportAnimation } from '../src/export/export-animation.js';
import { ExportInputError } from '../src/export/types.js';
import type { Bake, ExportResult } from '../src/export/types.js';
import { encodeExr } from '../src/export/encode-exr.js';
import { vatLayout, VAT_MAX_SIZE } from '../src/export/write-vat.js';
import type { VatSidecar } from '../src/export/write-vat.js';
import { vatDecode, vatFrameAt, vatTexelCoord, vatTextureFromExr } from '../src/export/vat-player.js';
import { syntheticSource, validateGlb } from './export-helpers.js';
import { loadTestCore } from './load-core.js';

/** An image as a reader we did not write decodes it: width, height and 4 channels per pixel, rows from the top. */
interface Decoded {
  width: number;
  height: number;
  /** RGBA per pixel, each channel as the stored value s in 0…1. */
  rgba: Float64Array;
}

function decodePng(bytes: Uint8Array): Decoded {
  const png = PNG.sync.read(Buffer.from(bytes), { skipRescale: true });
  // pngjs hands 16-bit samples back as a Uint16Array when asked not to rescale them to 8 bits.
  const data = png.data as unknown as Uint16Array;
  expect(data).toBeInstanceOf(Uint16Array);
  return { width: png.width, height: png.height, rgba: Float64Array.from(data, (q) => q / 65535) };
}

function decodeExr(bytes: Uint8Array): Decoded {
  const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength) as ArrayBuffer;
  const parsed = new EXRLoader().setDataType(FloatType).parse(buffer) as unknown as { width: number; height: number; data: Float32Array };
  // EXRLoader stores the file's top row last (GL's bottom-up order): put the rows back in the file's order.
  const { width, height, data } = parsed;
  const rgba = new Float64Array(data.length);
  for (let y = 0; y < height; y++) rgba.set(data.subarray((height - 1 - y) * width * 4, (height - y) * width * 4), y * width * 4);
  return { width, height, rgba };
}

interface ReadVat {
  sidecar: VatSidecar;
  remapInfo: { 'os-remap': { Min: number[]; Max: number[]; Frames: number } };
  glb: Uint8Array;
  /** TEXCOORD_1 as three.js's GLTFLoader reads it (the `uv1` attribute). */
  uv1: BufferAttribute;
  rest: BufferAttribute;
  texcoord0: BufferAttribute;
  capeName: string;
  sceneExtras: Record<string, unknown>;
  position: { png: Decoded; exr: Decoded };
  normal: { png: Decoded; exr: Decoded };
}

async function readVat(result: ExportResult): Promise<ReadVat> {
  const file = (name: string) => {
    const found = result.files.find((f) => f.name === name);
    if (!found) throw new Error(`no ${name} among ${result.files.map((f) => f.name).join(', ')}`);
    return found.bytes;
  };
  const sidecar = JSON.parse(new TextDecoder().decode(file('billow.json'))) as VatSidecar;
  const remapInfo = JSON.parse(new TextDecoder().decode(file('billow-remap_info.json'))) as ReadVat['remapInfo'];
  const glb = file(sidecar.mesh);
  const gltf = await new GLTFLoader().parseAsync(glb.buffer.slice(glb.byteOffset, glb.byteOffset + glb.byteLength) as ArrayBuffer, '');
  let cape: Mesh | undefined;
  gltf.scene.traverse((o) => {
    if (o instanceof Mesh && !cape) cape = o;
  });
  const geometry = cape!.geometry;
  return {
    sidecar,
    remapInfo,
    glb,
    uv1: geometry.getAttribute('uv1') as BufferAttribute,
    rest: geometry.getAttribute('position') as BufferAttribute,
    texcoord0: geometry.getAttribute('uv') as BufferAttribute,
    capeName: cape!.name,
    sceneExtras: gltf.scene.userData,
    position: { png: decodePng(file(sidecar.position.png)), exr: decodeExr(file(sidecar.position.exr)) },
    normal: { png: decodePng(file(sidecar.normal.png)), exr: decodeExr(file(sidecar.normal.exr)) },
  };
}

/** The stored value of vertex v at frame j, found through its TEXCOORD_1 and the sidecar's height. */
function texel(image: Decoded, vat: ReadVat, v: number, frame: number): [number, number, number] {
  const [u, t] = vatTexelCoord([vat.uv1.getX(v), vat.uv1.getY(v)], frame, vat.sidecar.height);
  const x = Math.floor(u * image.width);
  const y = Math.floor(t * image.height);
  const at = (y * image.width + x) * 4;
  return [image.rgba[at], image.rgba[at + 1], image.rgba[at + 2]];
}

/** Largest per-axis error, over all vertices and frames, of decoded positions (rest + offset) against the bake. */
function positionError(vat: ReadVat, image: Decoded, bake: Bake): [number, number, number] {
  const err: [number, number, number] = [0, 0, 0];
  const n = bake.vertexCount;
  for (let j = 0; j < bake.frameCount; j++) {
    for (let v = 0; v < n; v++) {
      const d = vatDecode(texel(image, vat, v, j), vat.sidecar.position.min, vat.sidecar.position.max);
      for (let c = 0; c < 3; c++) {
        const p = vat.rest.getComponent(v, c) + d[c];
        err[c] = Math.max(err[c], Math.abs(p - bake.positions[(j * n + v) * 3 + c]));
      }
    }
  }
  return err;
}

function normalError(vat: ReadVat, image: Decoded, bake: Bake): number {
  let err = 0;
  const n = bake.vertexCount;
  for (let j = 0; j < bake.frameCount; j++) {
    for (let v = 0; v < n; v++) {
      const d = vatDecode(texel(image, vat, v, j), vat.sidecar.normal.min, vat.sidecar.normal.max);
      for (let c = 0; c < 3; c++) err = Math.max(err, Math.abs(d[c] - bake.normals[(j * n + v) * 3 + c]));
    }
  }
  return err;
}

/** The checks every VAT export must pass, on any bake. */
function checkVat(getBake: () => Bake, getResult: () => ExportResult, getVat: () => ReadVat) {
  {
    it('lays the vertices out as the sidecar says: blocks of width vertices, one row per frame, frame 0 on top', () => {
      const { sidecar } = getVat();
      const bake = getBake();
      expect(sidecar.vertices).toBe(bake.vertexCount);
      expect(sidecar.frames).toBe(bake.frameCount);
      expect(sidecar.blocks).toBe(Math.ceil(bake.vertexCount / sidecar.width));
      // More vertices than one row holds, so the layout wraps into blocks (what this test is for).
      expect(sidecar.blocks).toBeGreaterThan(1);
      expect(sidecar.height).toBe(sidecar.blocks * sidecar.frames);
      expect(Math.log2(sidecar.width) % 1).toBe(0);
      for (const image of [getVat().position.png, getVat().position.exr, getVat().normal.png, getVat().normal.exr]) {
        expect([image.width, image.height]).toEqual([sidecar.width, sidecar.height]);
      }
      const vat = getVat();
      for (const v of [0, sidecar.width - 1, sidecar.width, bake.vertexCount - 1]) {
        // TEXCOORD_1 is the texel centre of frame 0: column v mod width, row block × frames (from the top).
        expect(vat.uv1.getX(v)).toBeCloseTo(((v % sidecar.width) + 0.5) / sidecar.width, 6);
        expect(vat.uv1.getY(v)).toBeCloseTo((Math.floor(v / sidecar.width) * sidecar.frames + 0.5) / sidecar.height, 6);
      }
    });

    it('decodes from the 16-bit PNG within half a step of the remap, per axis', () => {
      const vat = getVat();
      const err = positionError(vat, vat.position.png, getBake());
      for (let c = 0; c < 3; c++) {
        const range = vat.sidecar.position.max[c] - vat.sidecar.position.min[c];
        // Rounding to 65535 steps: half a step; 1e-7 m for the float32 rest and bake positions.
        expect(err[c]).toBeLessThanOrEqual(range / 65535 / 2 + 1e-7);
      }
      // The export reports the PNG's error, which these decoded positions give.
      expect(getResult().error.max).toBeLessThanOrEqual(Math.hypot(...err) + 1e-7);
    });

    it('decodes from the float32 EXR within float32 rounding of the remap', () => {
      const vat = getVat();
      const err = positionError(vat, vat.position.exr, getBake());
      for (let c = 0; c < 3; c++) {
        const range = vat.sidecar.position.max[c] - vat.sidecar.position.min[c];
        // s in 0…1 stored as float32: within 2^-24 of the exact value, times the range; 1e-7 m as above.
        expect(err[c]).toBeLessThanOrEqual(range * 2 ** -24 + 1e-7);
      }
    });

    it('decodes the normals from both textures within their bound', () => {
      const vat = getVat();
      // [−1, 1] in 65535 steps: half a step is 1/65535; float32 in 0…1: 2 × 2^-24, plus float32 rounding of the bake.
      expect(normalError(vat, vat.normal.png, getBake())).toBeLessThanOrEqual(1 / 65535 + 1e-7);
      expect(normalError(vat, vat.normal.exr, getBake())).toBeLessThanOrEqual(2 * 2 ** -24 + 1e-7);
    });

    it("writes OpenVAT's remap block, the same in the sidecar and in -remap_info.json", () => {
      const { sidecar, remapInfo } = getVat();
      expect(remapInfo).toEqual({ 'os-remap': { Min: sidecar.position.min, Max: sidecar.position.max, Frames: sidecar.frames } });
      expect(sidecar['os-remap']).toEqual(remapInfo['os-remap']);
    });

    it('writes a rest glb that passes glTF-Validator', async () => {
      const report = await validateGlb(getVat().glb);
      expect(report.issues.numErrors, JSON.stringify(report.issues.messages)).toBe(0);
      expect(report.issues.numWarnings, JSON.stringify(report.issues.messages)).toBe(0);
    });
  }
}

describe('vatLayout', () => {
  it('picks the power-of-two width closest to square', () => {
    // 600 vertices × 40 frames: width 128 gives 5 blocks, 200 rows (ratio 1.56); 256 gives 120 rows (2.1).
    expect(vatLayout(600, 40)).toEqual({ width: 128, height: 200, blocks: 5, vertices: 600, frames: 40 });
    // 6000 vertices × 240 frames (the default scene's loop): 1024 × 1440, six blocks.
    expect(vatLayout(6000, 240)).toEqual({ width: 1024, height: 1440, blocks: 6, vertices: 6000, frames: 240 });
    // A single vertex: one column.
    expect(vatLayout(1, 10)).toEqual({ width: 1, height: 10, blocks: 1, vertices: 1, frames: 10 });
  });

  it('fills the largest texture before refusing', () => {
    // 8192 frames of 8192 vertices fill 8192 × 8192 exactly.
    expect(vatLayout(VAT_MAX_SIZE, VAT_MAX_SIZE)).toMatchObject({ width: VAT_MAX_SIZE, height: VAT_MAX_SIZE });
    expect(() => vatLayout(VAT_MAX_SIZE + 1, VAT_MAX_SIZE)).toThrow(/8193 vertices × 8192 frames/);
    expect(() => vatLayout(100, VAT_MAX_SIZE + 1)).toThrow(/at most 8192 frames/);
  });
});

describe('encodeExr', () => {
  it('writes ZIP_COMPRESSION that EXRLoader reads back to the same floats as raw scanlines', () => {
    // 37 × 21: the last 16-line chunk is partial, and the values cover signs, fractions and zero.
    const width = 37;
    const height = 21;
    const rgb = Float32Array.from({ length: width * height * 3 }, (_, i) => (i % 7 === 0 ? 0 : Math.sin(i * 0.37) * (i % 5)));
    for (const compression of ['none', 'zip'] as const) {
      const image = decodeExr(encodeExr(width, height, rgb, { compression }));
      expect([image.width, image.height]).toEqual([width, height]);
      for (let p = 0; p < width * height; p++) {
        for (let c = 0; c < 3; c++) expect(image.rgba[p * 4 + c]).toBe(rgb[p * 3 + c]);
      }
    }
  });
});

describe('bad VAT requests', () => {
  it('refuses more vertices × frames than 8192² with a message naming them, and writes no file', async () => {
    // 600 vertices: 8192 × 8192 holds floor(8192 / 1000) × 8192 = 65536 vertices at 1000 frames, so 600 fit;
    // at 8193 frames no layout has room (one row per frame).
    const error = await exportAnimation(syntheticSource(30, 20), { format: 'vat', frameCount: VAT_MAX_SIZE + 1 }).catch((e: unknown) => e);
    expect(error).toBeInstanceOf(ExportInputError);
    expect((error as Error).message).toMatch(/600 vertices × 8193 frames/);
  });

  it('refuses zero frames', async () => {
    const error = await exportAnimation(syntheticSource(30, 20), { format: 'vat', frameCount: 0 }).catch((e: unknown) => e);
    expect(error).toBeInstanceOf(ExportInputError);
  });
});

describe('synthetic cape, 600 vertices × 40 frames, looping', () => {
  let bake: Bake;
  let result: ExportResult;
  let vat: ReadVat;
  beforeAll(async () => {
    const source = syntheticSource(30, 20);
    bake = bakeFrames(syntheticSource(30, 20), { startFrame: 0, frameCount: 40, fps: 24, loop: true });
    result = await exportAnimation(source, { format: 'vat', frameCount: 40, fps: 24, loop: true });
    vat = await readVat(result);
  });

  checkVat(
    () => bake,
    () => result,
    () => vat,
  );

  it('writes the seven files named from the base name', () => {
    expect(result.files.map((f) => f.name)).toEqual([
      'billow.glb',
      'billow-position.png',
      'billow-position.exr',
      'billow-normal.png',
      'billow-normal.exr',
      'billow.json',
      'billow-remap_info.json',
    ]);
  });

  it('marks the loop in the sidecar and the glb, with no extra row (the player wraps)', () => {
    expect(vat.sidecar.loop).toBe(true);
    expect(vat.sidecar.height).toBe(vat.sidecar.blocks * 40);
    expect((vat.sceneExtras.billow as { loop: boolean }).loop).toBe(true);
    expect((vat.sceneExtras.vat as { loop: boolean }).loop).toBe(true);
  });

  it("plays in the player's math: blended frames, wrapping from the last frame to the first", () => {
    const texture = vatTextureFromExr(toExrBuffer(result));
    const image = texture.image as { data: Float32Array; width: number; height: number };
    const n = bake.vertexCount;
    const n3 = n * 3;
    // Times in frames: on a frame, between two, and between the last frame and the loop's end (frame 0).
    for (const frames of [0, 7, 12.25, 39.5]) {
      const { frame0, frame1, blend } = vatFrameAt(frames / 24, vat.sidecar);
      expect(frame0).toBe(Math.floor(frames));
      expect(frame1).toBe((Math.floor(frames) + 1) % 40);
      let err = 0;
      for (let v = 0; v < n; v++) {
        const at = (k: number) => {
          const [u, t] = vatTexelCoord([vat.uv1.getX(v), vat.uv1.getY(v)], k, vat.sidecar.height);
          const i = (Math.floor(t * image.height) * image.width + Math.floor(u * image.width)) * 4;
          return vatDecode(image.data.subarray(i, i + 3), vat.sidecar.position.min, vat.sidecar.position.max);
        };
        const a = at(frame0);
        const b = at(frame1);
        for (let c = 0; c < 3; c++) {
          const shown = vat.rest.getComponent(v, c) + a[c] + blend * (b[c] - a[c]);
          const pa = bake.positions[frame0 * n3 + v * 3 + c];
          const expected = pa + blend * (bake.positions[frame1 * n3 + v * 3 + c] - pa);
          err = Math.max(err, Math.abs(shown - expected));
        }
      }
      // float32 EXR: as in the decode test (range below 0.1 m here: 0.04 m bumps), with slack for the blend's arithmetic.
      expect(err).toBeLessThan(1e-6);
    }
  });
});

/** The position EXR's bytes of an export, as an ArrayBuffer. */
function toExrBuffer(result: ExportResult): ArrayBuffer {
  const bytes = result.files.find((f) => f.name === 'billow-position.exr')!.bytes;
  return bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength) as ArrayBuffer;
}

describe('the default scene, 60 frames, from the core', () => {
  let core: Billow;
  let bake: Bake;
  let result: ExportResult;
  let vat: ReadVat;
  beforeAll(async () => {
    loadTestCore();
    core = new Billow(defaultParams());
    bake = bakeFrames(core, { startFrame: 0, frameCount: 60, fps: 30, loop: false });
    result = await encodeBake(bake, { format: 'vat' });
    vat = await readVat(result);
  }, 120_000);
  afterAll(() => core?.dispose());

  checkVat(
    () => bake,
    () => result,
    () => vat,
  );

  it('keeps the cape mesh of the glb export: node Cape, the core rest positions and material coordinates', () => {
    expect(vat.capeName).toBe('Cape');
    expect(vat.sidecar.loop).toBe(false);
    for (const v of [0, 1234, bake.vertexCount - 1]) {
      for (let c = 0; c < 3; c++) expect(vat.rest.getComponent(v, c)).toBe(bake.restPositions[v * 3 + c]);
      expect(vat.texcoord0.getX(v)).toBe(bake.uvs[v * 2]);
    }
  });
});
