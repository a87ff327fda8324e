import { assignDefaults } from './assign-defaults.js';
import type { ExportFormat } from './types.js';
import { MORPH_TARGET_LIMIT } from './write-glb.js';
import { vatLayout } from './write-vat.js';

/** What an export's size depends on: the options of {@link estimateExportSize}. */
export interface EstimateExportSizeOptions {
  format: ExportFormat;
  vertexCount: number;
  triangleCount: number;
  frameCount: number;
  loop: boolean;
  quantize: boolean;
  normals: boolean;
  avatar: boolean;
}

const ESTIMATE_EXPORT_SIZE_DEFAULTS: EstimateExportSizeOptions = {
  format: 'glb',
  vertexCount: 6000,
  triangleCount: 12000,
  frameCount: 240,
  loop: false,
  quantize: true,
  normals: true,
  avatar: false,
};

/** A size prediction in bytes; for compact only an upper bound is known before factoring. */
interface SizeEstimate {
  bytes: number;
  /** True when `bytes` is an upper bound rather than an estimate (compact: K ≤ frames). */
  upperBound: boolean;
}

/**
 * Predicts the file size from the layout the encoders write, without baking: shown in the export
 * dialog before anything runs. Exact for PC2, within a few kB for the exact glb (JSON overhead),
 * an upper bound for compact (K = frames; the real K is known after factoring), within a few per
 * cent for USD text (the length of each number's text varies).
 */
export function estimateExportSize(options: Partial<EstimateExportSizeOptions> = {}): SizeEstimate {
  const o = assignDefaults(ESTIMATE_EXPORT_SIZE_DEFAULTS, options);
  const n = o.vertexCount;
  const keys = o.frameCount + (o.loop ? 1 : 0);
  if (o.format === 'pc2') {
    // PC2 header + float32 xyz per vertex per sample; the OBJ at roughly 90 bytes per vertex and 40 per triangle.
    return { bytes: 32 + keys * n * 12 + n * 90 + o.triangleCount * 40, upperBound: false };
  }
  if (o.format === 'usd') {
    // Measured on the default cape: about 39 bytes per vertex per sampled attribute (three shortest
    // float32 texts and their punctuation), 21 per triangle, 26 per vertex for st; the mannequin 0.8 MB.
    const attributes = o.normals ? 2 : 1;
    const avatar = o.avatar ? 820_000 : 0;
    return { bytes: 3000 + keys * (n * attributes * 39 + 80) + o.triangleCount * 21 + n * 26 + avatar, upperBound: false };
  }
  if (o.format === 'vat') {
    // Four textures of 6 bytes (PNG, before zlib) or 12 (float32 EXR, before ZIP) per texel, the rest
    // mesh with its second UV set, and the JSON; an upper bound, since both images compress.
    const texels = vatTexels(n, o.frameCount);
    return { bytes: texels * (6 + 12) * 2 + n * (12 + 12 + 8 + 8) + o.triangleCount * 3 * (n <= 65535 ? 2 : 4) + 4000, upperBound: true };
  }
  const restMesh = n * (12 + 12 + 8) + o.triangleCount * 3 * (n <= 65535 ? 2 : 4);
  // The default avatar: about 17 capsules of ~15 kB each.
  const avatar = o.avatar ? 250_000 : 0;
  const json = 2000 + (o.avatar ? 1000 : 0);
  // The compact glb keeps its basis shapes and bias target under the morph-target limit.
  const targets = o.format === 'compact' ? Math.min(o.frameCount, MORPH_TARGET_LIMIT) : o.frameCount;
  // Quantised: a 16-bit position VEC3 padded to 8 bytes, an 8-bit normal VEC3 padded to 4.
  const perTarget = n * (o.quantize ? 8 + (o.normals ? 4 : 0) : 12 * (o.normals ? 2 : 1)) + 200;
  // Weights: bytes for the exact glb's 0/1 keys; 16-bit (quantised) or float for compact.
  const weights = o.format === 'glb' ? keys * targets : keys * targets * (o.quantize ? 2 : 4);
  return {
    bytes: json + restMesh + avatar + targets * perTarget + weights + keys * 4,
    upperBound: o.format === 'compact',
  };
}

/** Texels of a VAT's layout, or of the ideal one when the bake does not fit (the dialog then names the problem). */
function vatTexels(vertices: number, frames: number): number {
  try {
    const layout = vatLayout(vertices, frames);
    return layout.width * layout.height;
  } catch {
    return vertices * frames;
  }
}
