import { assignDefaults } from './assign-defaults.js';
import { createCapeDocument } from './create-cape-document.js';
import { encodeExr } from './encode-exr.js';
import { encodeGlb } from './encode-glb.js';
import { encodePng16 } from './encode-png.js';
import { measureError } from './measure-error.js';
import { ExportCancelledError, ExportInputError } from './types.js';
import type { Bake, ExportError, ExportFile, ProgressCallback } from './types.js';

/** The largest texture side a VAT may have: what desktop and mobile GPUs (and Unity, Unreal) all take. */
export const VAT_MAX_SIZE = 8192;

/** Largest value of a 16-bit PNG sample. */
const PNG_MAX = 65535;

/** Where each vertex and frame sits in the textures (see {@link vatLayout}). */
export interface VatLayout {
  /** Texels per row: a power of two, at most {@link VAT_MAX_SIZE}. */
  width: number;
  /** Rows: blocks × frames, at most {@link VAT_MAX_SIZE}. */
  height: number;
  /** Blocks of `width` vertices, each `frames` rows tall. */
  blocks: number;
  vertices: number;
  frames: number;
}

/**
 * The texture layout OpenVAT uses: vertex i in column i mod width, one row per frame, and vertices
 * past the width wrapping into further blocks of rows, so block b = floor(i / width) holds frames
 * 0 … F − 1 in rows b·F … b·F + F − 1, counted from the image's top. The width is the power of two
 * (at most 8192) that makes the texture closest to square (the ratio of the longer side to the
 * shorter smallest; on a tie, fewer texels), because square-ish textures waste the least of the
 * last block and stay within every engine's limit longest. Refuses, with a message naming vertices
 * × frames, a bake no such layout holds within 8192 × 8192, and zero frames.
 */
export function vatLayout(vertices: number, frames: number): VatLayout {
  if (!Number.isInteger(frames) || frames < 1) throw new ExportInputError(`a VAT needs at least 1 frame (got ${frames})`);
  if (!Number.isInteger(vertices) || vertices < 1) throw new ExportInputError(`a VAT needs at least 1 vertex (got ${vertices})`);
  let best: VatLayout | undefined;
  let bestRatio = Infinity;
  for (let width = 1; width <= VAT_MAX_SIZE; width *= 2) {
    const blocks = Math.ceil(vertices / width);
    const height = blocks * frames;
    if (height > VAT_MAX_SIZE) continue;
    const ratio = Math.max(width / height, height / width);
    if (ratio < bestRatio || (ratio === bestRatio && best && width * height < best.width * best.height)) {
      best = { width, height, blocks, vertices, frames };
      bestRatio = ratio;
    }
    if (width >= vertices) break;
  }
  if (!best) {
    const maxVertices = Math.floor(VAT_MAX_SIZE / frames) * VAT_MAX_SIZE;
    throw new ExportInputError(
      frames > VAT_MAX_SIZE
        ? `${vertices} vertices × ${frames} frames do not fit a vertex animation texture: one row per frame allows at most ${VAT_MAX_SIZE} frames`
        : `${vertices} vertices × ${frames} frames do not fit a vertex animation texture of at most ${VAT_MAX_SIZE} × ${VAT_MAX_SIZE} texels ` +
            `(at ${frames} frames it holds ${maxVertices} vertices): export fewer frames or a coarser cape`,
    );
  }
  return best;
}

/** One texture's remap: a stored value s in 0…1 (a PNG's sample / 65535, an EXR's float) means min + s × (max − min), per axis. */
export interface VatRemap {
  min: [number, number, number];
  max: [number, number, number];
}

/** The JSON sidecar (`FILE.json`): the layout and how to decode the textures, with OpenVAT's keys. */
export interface VatSidecar extends VatLayout {
  format: 'billow-vat';
  version: 1;
  fps: number;
  /** Core frame of row 0 of each block. */
  startFrame: number;
  /** Whether frame `frames` is frame 0 again: a player wraps from the last row to the first. */
  loop: boolean;
  /** Which row holds frame 0: the image's top row (the first a PNG stores, EXR's y = 0), for block 0. */
  frame0Row: 'top';
  /** TEXCOORD_1 of vertex i: u = (i mod width + 0.5) / width, v = (floor(i / width) · frames + 0.5) / height, v down from the top (glTF). */
  texcoord: 'TEXCOORD_1';
  /** Offsets (deformed − rest position) in the mesh's units and axes. */
  position: VatRemap & { png: string; exr: string };
  /** Unit normals, remapped from [−1, 1]. */
  normal: VatRemap & { png: string; exr: string };
  /** The rest mesh, whose TEXCOORD_1 addresses the textures. */
  mesh: string;
  /** OpenVAT's remap block, as its `-remap_info.json` holds it. */
  'os-remap': { Min: [number, number, number]; Max: [number, number, number]; Frames: number };
}

/** Options of {@link writeVat}. */
interface WriteVatOptions {
  /** File name without extension; the files are `NAME.glb`, `NAME-position.png`, … (see docs/export.md). */
  baseName: string;
  onProgress?: ProgressCallback;
  signal?: AbortSignal;
}

const WRITE_VAT_DEFAULTS: WriteVatOptions = { baseName: 'billow' };

/** A VAT export: its files and the error of the 16-bit PNG's reconstruction. */
export interface VatOutput {
  files: ExportFile[];
  sidecar: VatSidecar;
  /** Position error of the 16-bit PNG (the float32 EXR's is within float32 rounding of the remap). */
  error: ExportError;
}

/**
 * Vertex animation textures of a bake: the rest mesh as a glb (the glb export's cape, with each
 * vertex's texel centre as TEXCOORD_1), the offsets from it and the normals, each as a 16-bit RGB
 * PNG and a float32 EXR in the layout of {@link vatLayout}, and the sidecar JSON twice: `NAME.json`
 * (layout, remap, files, loop) and `NAME-remap_info.json` (OpenVAT's `os-remap` block, under the
 * name OpenVAT gives it). Both textures are remapped per axis to 0…1, the PNG as 0…65535, so one
 * decode (min + s × (max − min)) serves both and OpenVAT's decoders read either. The user's cape keeps
 * its file's terms as in the glb export; offsets and normals are then in the node's space.
 */
export async function writeVat(bake: Bake, options: Partial<WriteVatOptions> = {}): Promise<VatOutput> {
  const o = assignDefaults(WRITE_VAT_DEFAULTS, options);
  const n = bake.vertexCount;
  const F = bake.frameCount;
  const layout = vatLayout(n, F);
  const { width, height } = layout;
  const n3 = n * 3;
  const names = {
    mesh: `${o.baseName}.glb`,
    positionPng: `${o.baseName}-position.png`,
    positionExr: `${o.baseName}-position.exr`,
    normalPng: `${o.baseName}-normal.png`,
    normalExr: `${o.baseName}-normal.exr`,
    sidecar: `${o.baseName}.json`,
    remapInfo: `${o.baseName}-remap_info.json`,
  };
  const check = () => {
    if (o.signal?.aborted) throw new ExportCancelledError();
  };

  const min: [number, number, number] = [Infinity, Infinity, Infinity];
  const max: [number, number, number] = [-Infinity, -Infinity, -Infinity];
  for (let j = 0; j < F; j++) {
    for (let i = 0; i < n3; i++) {
      const d = bake.positions[j * n3 + i] - bake.restPositions[i];
      const c = i % 3;
      if (d < min[c]) min[c] = d;
      if (d > max[c]) max[c] = d;
    }
  }
  // Math.fround: the remap's ends are float32 in every shader that reads them.
  for (let c = 0; c < 3; c++) {
    min[c] = Math.fround(min[c]);
    max[c] = Math.fround(max[c]);
  }
  const range = [max[0] - min[0], max[1] - min[1], max[2] - min[2]];
  const unit: VatRemap = { min: [-1, -1, -1], max: [1, 1, 1] };

  const texels = width * height * 3;
  const positionPng = new Uint16Array(texels);
  const positionExr = new Float32Array(texels);
  const normalPng = new Uint16Array(texels);
  const normalExr = new Float32Array(texels);
  for (let j = 0; j < F; j++) {
    check();
    for (let v = 0; v < n; v++) {
      const row = Math.floor(v / width) * F + j;
      const at = (row * width + (v % width)) * 3;
      for (let c = 0; c < 3; c++) {
        const d = bake.positions[j * n3 + v * 3 + c] - bake.restPositions[v * 3 + c];
        // An axis along which nothing moves has range 0: every sample 0 decodes to min, the one offset.
        const s = range[c] > 0 ? Math.min(1, Math.max(0, (d - min[c]) / range[c])) : 0;
        positionExr[at + c] = s;
        positionPng[at + c] = Math.round(s * PNG_MAX);
        const m = Math.min(1, Math.max(0, (bake.normals[j * n3 + v * 3 + c] + 1) / 2));
        normalExr[at + c] = m;
        normalPng[at + c] = Math.round(m * PNG_MAX);
      }
    }
    o.onProgress?.({ phase: 'encode', done: j + 1, total: F + 5 });
  }

  const sidecar: VatSidecar = {
    format: 'billow-vat',
    version: 1,
    ...layout,
    fps: bake.fps,
    startFrame: bake.startFrame,
    loop: bake.loop,
    frame0Row: 'top',
    texcoord: 'TEXCOORD_1',
    position: { min: [min[0], min[1], min[2]], max: [max[0], max[1], max[2]], png: names.positionPng, exr: names.positionExr },
    normal: { ...unit, png: names.normalPng, exr: names.normalExr },
    mesh: names.mesh,
    'os-remap': { Min: [min[0], min[1], min[2]], Max: [max[0], max[1], max[2]], Frames: F },
  };

  const { document, primitive } = createCapeDocument(bake, { format: 'vat' });
  const texcoord = new Float32Array(n * 2);
  for (let v = 0; v < n; v++) {
    texcoord[v * 2] = ((v % width) + 0.5) / width;
    texcoord[v * 2 + 1] = (Math.floor(v / width) * F + 0.5) / height;
  }
  const buffer = document.getRoot().listBuffers()[0];
  primitive.setAttribute('TEXCOORD_1', document.createAccessor().setBuffer(buffer).setType('VEC2').setArray(texcoord));
  const scene = document.getRoot().getDefaultScene()!;
  // The layout travels with the mesh too, for tools that find the glb first.
  const vatExtras: Partial<VatSidecar> = { ...sidecar };
  delete vatExtras['os-remap'];
  scene.setExtras({ ...scene.getExtras(), vat: vatExtras });

  const error = measureError(bake, (j, out) => {
    for (let v = 0; v < n; v++) {
      const at = ((Math.floor(v / width) * F + j) * width + (v % width)) * 3;
      for (let c = 0; c < 3; c++) out[v * 3 + c] = bake.restPositions[v * 3 + c] + min[c] + (positionPng[at + c] / PNG_MAX) * range[c];
    }
  });

  const files: ExportFile[] = [];
  const step = (k: number) => {
    check();
    o.onProgress?.({ phase: 'encode', done: F + k, total: F + 5 });
  };
  files.push({ name: names.mesh, mimeType: 'model/gltf-binary', bytes: await encodeGlb(document) });
  step(1);
  files.push({ name: names.positionPng, mimeType: 'image/png', bytes: encodePng16(width, height, positionPng) });
  step(2);
  files.push({ name: names.positionExr, mimeType: 'image/x-exr', bytes: encodeExr(width, height, positionExr) });
  step(3);
  files.push({ name: names.normalPng, mimeType: 'image/png', bytes: encodePng16(width, height, normalPng) });
  step(4);
  files.push({ name: names.normalExr, mimeType: 'image/x-exr', bytes: encodeExr(width, height, normalExr) });
  const json = (value: unknown) => new TextEncoder().encode(`${JSON.stringify(value, null, 2)}\n`);
  files.push({ name: names.sidecar, mimeType: 'application/json', bytes: json(sidecar) });
  files.push({ name: names.remapInfo, mimeType: 'application/json', bytes: json({ 'os-remap': sidecar['os-remap'] }) });
  step(5);
  return { files, sidecar, error };
}
