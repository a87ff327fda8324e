// What the views read of the core. A `Billow` has all of it; so has the page's copy of what the
// core worker last sent (core-client.ts), which is what the app hands the views: they read the
// same getters whether the core runs here or in the worker.

/** The cape's template as the 3D view and the pattern editor draw it. */
export interface TemplateReadout {
  readonly vertexCount: number;
  /** xyz per vertex, metres. */
  restPositions(): Float32Array;
  /** uv per vertex, metres. */
  uvs(): Float32Array;
  indices(): Uint32Array;
  /** The pattern's boundary loops, each [u, v, u, v, ...]. */
  boundary(): Float32Array[];
  /** [minU, minV, maxU, maxV]. */
  patternBounds(): [number, number, number, number];
  /** k_v per vertex, 0 = pinned. */
  deformability(): Float32Array;
}

/**
 * Floats per peak in {@link FrameReadout.peaks}: its position u, v, height, weight, emitter index,
 * and its ridge (ridgeU, ridgeV): across its travel, as long as the crest's ridge ratio (1 for a
 * round crest), so the crest reaches weight × that length along it.
 */
export const PEAK_STRIDE = 7;

/** The frame shown: what the 3D view uploads and the pattern editor draws over the template. */
export interface FrameReadout {
  readonly vertexCount: number;
  positions(): Float32Array;
  normals(): Float32Array;
  /** Signed offset along the template normal per vertex, metres. */
  offsets(): Float32Array;
  /** Stride PEAK_STRIDE: u, v, height, weight, emitterIndex, ridgeU, ridgeV. */
  peaks(): Float32Array;
  /** Stride 2, in the order of peaks(): each peak's key in its stream, and its life (0–1). */
  peakKeys(): Float64Array;
  /** Stride 4: u0, v0, u1, v1. */
  cellEdges(): Float32Array;
  /** Stride 4: u, v, height, weight. */
  valleys(): Float32Array;
  /** The body posed for this frame while a clip plays (stride 7: a, b, radius); empty while standing. */
  posedCapsules(): Float32Array;
}
