import { assignDefaults } from './assign-defaults.js';
import { symmetricEigen } from './symmetric-eigen.js';
import { ExportCancelledError } from './types.js';
import type { ProgressCallback } from './types.js';

/** Options of {@link factorOffsets}. */
interface FactorOffsetsOptions {
  /** RMS error bound as a fraction of the largest |value| (0.005 = 0.5%). Ignored if absoluteError is set. */
  relativeError: number;
  /** RMS error bound in the values' unit (metres); overrides relativeError when set. */
  absoluteError?: number;
  /** Never use more basis shapes than this (the bound may then be missed; `rms` tells). */
  maxComponents: number;
  /**
   * Keep exactly this many components instead of choosing by the bound (clamped to 1..F), e.g. to
   * have spare components at hand when the encoder trades components for coarser rounding.
   */
  components?: number;
  /**
   * Values per vertex in each frame's row: 1 for scalar offsets along fixed directions, 3 for full
   * displacements (x, y, z). The RMS error is per vertex either way: the squared error of a vertex
   * is the sum over its values.
   */
  valuesPerVertex: 1 | 3;
  /**
   * Also compute this many components beyond K (clamped to F and maxComponents), as rows K.. of
   * basis and temporal, for an encoder that may spend more components to round coarser.
   */
  spare: number;
  onProgress?: ProgressCallback;
  signal?: AbortSignal;
}

const FACTOR_OFFSETS_DEFAULTS: FactorOffsetsOptions = {
  relativeError: 0.005,
  maxComponents: Infinity,
  valuesPerVertex: 1,
  spare: 0,
};

/** A truncated SVD of the values × frames matrix A: A ≈ Σ_k basis_k ⊗ temporal_k. */
export interface OffsetFactors {
  /** Number of components kept. */
  components: number;
  /** Rows of basis and temporal: K plus the spare components asked for. */
  rows: number;
  /** Values per vertex in a basis row (1 or 3, as asked). */
  valuesPerVertex: 1 | 3;
  /** components × m (m = vertices × valuesPerVertex), row k = A·v_k (= σ_k u_k): basis shape k. */
  basis: Float64Array;
  /** components × F, row k = v_k: the weight of basis shape k at each frame (unit length rows). */
  temporal: Float64Array;
  /** All singular values, largest first (length F). */
  singularValues: Float64Array;
  /**
   * discarded[k] = the squared error summed over all vertices × frames when keeping k components
   * (0..F): the energy of the components left out (Eckart–Young).
   */
  discarded: Float64Array;
  /** Predicted RMS error of the kept components over all vertices × frames (truncation only). */
  rms: number;
  /** The bound that K was chosen to meet. */
  bound: number;
  /** Largest |value| in the matrix. */
  largestOffset: number;
}

/**
 * Truncated SVD of a frame-major matrix (F rows of m values: scalar offsets, or displacements):
 * K is the smallest number of components whose RMS error per vertex is within the bound.
 *
 * Method: eigen-decomposition of the F × F Gram matrix AᵀA (F is the small side for any real bake).
 * The squared singular values are its eigenvalues; the discarded energy Σ_{k≥K} σ_k² is the squared
 * Frobenius error of the rank-K approximation (Eckart–Young), hence the RMS error without
 * reconstructing anything.
 */
export function factorOffsets(
  values: Float32Array,
  vertexCount: number,
  frameCount: number,
  options: Partial<FactorOffsetsOptions> = {},
): OffsetFactors {
  const o = assignDefaults(FACTOR_OFFSETS_DEFAULTS, options);
  const m = vertexCount * o.valuesPerVertex;
  const F = frameCount;
  if (values.length !== m * F) throw new RangeError(`factorOffsets: ${values.length} values, expected ${F} frames × ${m}`);
  let largestOffset = 0;
  for (let i = 0; i < values.length; i++) largestOffset = Math.max(largestOffset, Math.abs(values[i]));
  const bound = o.absoluteError ?? o.relativeError * largestOffset;

  const gram = new Float64Array(F * F);
  for (let i = 0; i < F; i++) {
    if (o.signal?.aborted) throw new ExportCancelledError();
    const a = values.subarray(i * m, (i + 1) * m);
    for (let j = i; j < F; j++) {
      const b = values.subarray(j * m, (j + 1) * m);
      let s = 0;
      for (let v = 0; v < m; v++) s += a[v] * b[v];
      gram[i * F + j] = s;
      gram[j * F + i] = s;
    }
    o.onProgress?.({ phase: 'factor', done: i + 1, total: F + 1 });
  }
  const { values: eigenvalues, vectors } = symmetricEigen(gram, F);
  const energy = Array.from(eigenvalues, (x) => Math.max(0, x));
  // discarded[k] = energy left out when keeping k components, summed from the small end for accuracy.
  const discarded = new Float64Array(F + 1);
  for (let k = F - 1; k >= 0; k--) discarded[k] = discarded[k + 1] + energy[k];
  const samples = vertexCount * F;
  const limit = Math.max(1, Math.min(F, o.maxComponents));
  let K = 1;
  while (K < limit && Math.sqrt(discarded[K] / samples) > bound) K++;
  if (o.components !== undefined) K = Math.max(1, Math.min(F, Math.round(o.components)));

  const rows = Math.max(K, Math.min(F, limit, K + Math.max(0, Math.round(o.spare))));
  const basis = new Float64Array(rows * m);
  const temporal = new Float64Array(rows * F);
  for (let k = 0; k < rows; k++) {
    for (let j = 0; j < F; j++) temporal[k * F + j] = vectors[j * F + k];
    const row = basis.subarray(k * m, (k + 1) * m);
    for (let j = 0; j < F; j++) {
      const w = vectors[j * F + k];
      if (w === 0) continue;
      const a = values.subarray(j * m, (j + 1) * m);
      for (let v = 0; v < m; v++) row[v] += w * a[v];
    }
  }
  o.onProgress?.({ phase: 'factor', done: F + 1, total: F + 1 });
  return {
    components: K,
    rows,
    valuesPerVertex: o.valuesPerVertex,
    basis,
    temporal,
    singularValues: Float64Array.from(energy, Math.sqrt),
    discarded,
    rms: Math.sqrt(discarded[K] / samples),
    bound,
    largestOffset,
  };
}
