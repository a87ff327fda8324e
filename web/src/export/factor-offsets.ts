import { assignDefaults } from './assign-defaults.js';
import { symmetricEigen } from './symmetric-eigen.js';
import { ExportCancelledError } from './types.js';
import type { ProgressCallback } from './types.js';

/** Options of {@link factorOffsets}. */
interface FactorOffsetsOptions {
  /** RMS error bound as a fraction of the largest |offset| (0.005 = 0.5%). Ignored if absoluteError is set. */
  relativeError: number;
  /** RMS error bound in metres; overrides relativeError when set. */
  absoluteError?: number;
  /** Never use more basis shapes than this (the bound may then be missed; `rms` tells). */
  maxComponents: number;
  /**
   * Keep exactly this many components instead of choosing by the bound (clamped to 1..F), e.g. to
   * leave room in the error budget for quantisation.
   */
  components?: number;
  /**
   * Choose K for targets that will be stored rounded to this absolute step (metres) with their
   * weights remapped to [0, 1] (write-compact-glb.ts): K is then the smallest with
   * truncation² + rounding² ≤ bound², the rounding of each target counted as uniform noise of
   * variance step²/12 per coordinate, scaled by its mean squared weight; the bias target adds one
   * more at weight 1. A prediction: the encoder measures the real error afterwards.
   */
  roundingStep?: number;
  onProgress?: ProgressCallback;
  signal?: AbortSignal;
}

const FACTOR_OFFSETS_DEFAULTS: FactorOffsetsOptions = {
  relativeError: 0.005,
  maxComponents: Infinity,
};

/** A truncated SVD of the vertices × frames offset matrix A: A ≈ Σ_k basis_k ⊗ temporal_k. */
export interface OffsetFactors {
  /** Number of components kept. */
  components: number;
  /** components × n, row k = A·v_k (= σ_k u_k): the scalar offset of basis shape k per vertex. */
  basis: Float64Array;
  /** components × F, row k = v_k: the weight of basis shape k at each frame (unit length rows). */
  temporal: Float64Array;
  /** All singular values, largest first (length F). */
  singularValues: Float64Array;
  /** Predicted RMS error of the kept components over all vertices × frames, metres (truncation only). */
  rms: number;
  /** K that the bound alone would need, without rounding (equals components without roundingStep). */
  componentsWithoutRounding: number;
  /** The bound that K was chosen to meet, metres. */
  bound: number;
  /** Largest |offset| in the bake, metres. */
  largestOffset: number;
}

/**
 * Truncated SVD of the offsets (frame-major, F × n): K is the smallest number of components whose
 * RMS error is within the bound. The offsets are scalars along unit template normals
 * (docs/model.md §1), so the scalar error of a vertex is its position error and factoring the
 * n × F scalar matrix is 3× cheaper than factoring positions, with the same result.
 *
 * Method: eigen-decomposition of the F × F Gram matrix AᵀA (F is the small side for any real bake).
 * The squared singular values are its eigenvalues; the discarded energy Σ_{k≥K} σ_k² is the squared
 * Frobenius error of the rank-K approximation (Eckart–Young), hence the RMS error without
 * reconstructing anything.
 */
export function factorOffsets(
  offsets: Float32Array,
  vertexCount: number,
  frameCount: number,
  options: Partial<FactorOffsetsOptions> = {},
): OffsetFactors {
  const o = assignDefaults(FACTOR_OFFSETS_DEFAULTS, options);
  const n = vertexCount;
  const F = frameCount;
  let largestOffset = 0;
  for (let i = 0; i < offsets.length; i++) largestOffset = Math.max(largestOffset, Math.abs(offsets[i]));
  const bound = o.absoluteError ?? o.relativeError * largestOffset;

  const gram = new Float64Array(F * F);
  for (let i = 0; i < F; i++) {
    if (o.signal?.aborted) throw new ExportCancelledError();
    const a = offsets.subarray(i * n, (i + 1) * n);
    for (let j = i; j < F; j++) {
      const b = offsets.subarray(j * n, (j + 1) * n);
      let s = 0;
      for (let v = 0; v < n; v++) s += a[v] * b[v];
      gram[i * F + j] = s;
      gram[j * F + i] = s;
    }
    o.onProgress?.({ phase: 'factor', done: i + 1, total: F + 1 });
  }
  const { values, vectors } = symmetricEigen(gram, F);
  const energy = Array.from(values, (x) => Math.max(0, x));
  // tail[k] = energy discarded when keeping k components, summed from the small end for accuracy.
  const tail = new Float64Array(F + 1);
  for (let k = F - 1; k >= 0; k--) tail[k] = tail[k + 1] + energy[k];
  const samples = n * F;
  const limit = Math.max(1, Math.min(F, o.maxComponents));
  let plainK = 1;
  while (plainK < limit && Math.sqrt(tail[plainK] / samples) > bound) plainK++;
  let K = plainK;
  if (o.components !== undefined) K = Math.max(1, Math.min(F, Math.round(o.components)));
  else if (o.roundingStep !== undefined) {
    // rounding[k] = predicted mean squared rounding error of k targets plus the bias target.
    const perUnitWeight = (3 * o.roundingStep ** 2) / 12;
    let rounding = perUnitWeight;
    K = 0;
    do {
      let a = Infinity;
      let b = -Infinity;
      for (let j = 0; j < F; j++) {
        a = Math.min(a, vectors[j * F + K]);
        b = Math.max(b, vectors[j * F + K]);
      }
      let meanSquare = 0;
      for (let j = 0; j < F; j++) meanSquare += b > a ? ((vectors[j * F + K] - a) / (b - a)) ** 2 / F : 0;
      rounding += perUnitWeight * meanSquare;
      K++;
    } while (K < limit && tail[K] / samples + rounding > bound * bound);
  }

  const basis = new Float64Array(K * n);
  const temporal = new Float64Array(K * F);
  for (let k = 0; k < K; k++) {
    for (let j = 0; j < F; j++) temporal[k * F + j] = vectors[j * F + k];
    const row = basis.subarray(k * n, (k + 1) * n);
    for (let j = 0; j < F; j++) {
      const w = vectors[j * F + k];
      if (w === 0) continue;
      const a = offsets.subarray(j * n, (j + 1) * n);
      for (let v = 0; v < n; v++) row[v] += w * a[v];
    }
  }
  o.onProgress?.({ phase: 'factor', done: F + 1, total: F + 1 });
  return {
    components: K,
    basis,
    temporal,
    singularValues: Float64Array.from(energy, Math.sqrt),
    rms: Math.sqrt(tail[K] / samples),
    componentsWithoutRounding: plainK,
    bound,
    largestOffset,
  };
}
