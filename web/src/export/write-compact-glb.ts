import { assignDefaults } from './assign-defaults.js';
import type { TypedArray } from '@gltf-transform/core';
import { KHRMeshQuantization } from '@gltf-transform/extensions';
import { addWeightsAnimation } from './add-weights-animation.js';
import { createCapeDocument } from './create-cape-document.js';
import { encodeGlb } from './encode-glb.js';
import { factorOffsets } from './factor-offsets.js';
import type { OffsetFactors } from './factor-offsets.js';
import { dequantizeSnorm, quantizeSnorm } from './quantize-snorm.js';
import { ExportCancelledError } from './types.js';
import type { Bake, ExportError, ProgressCallback } from './types.js';
import type { GlbOutput } from './write-glb.js';

/** Options of {@link writeCompactGlb}. */
interface WriteCompactGlbOptions {
  /** RMS error bound as a fraction of the largest |offset| (0.005 = 0.5%). */
  relativeError: number;
  /** RMS error bound in metres; overrides relativeError when set. */
  absoluteError?: number;
  /** Upper limit on basis shapes (some mobile GPUs stop at a few hundred morph targets). */
  maxComponents: number;
  avatar: boolean;
  /** Store basis shapes as normalized integers (positions 16-bit, normals 8-bit) when the measured error still meets the bound. */
  quantize: boolean;
  /** Add NORMAL morph targets (the frames' normal deltas projected on the same weights). */
  normals: boolean;
  onProgress?: ProgressCallback;
  signal?: AbortSignal;
}

const WRITE_COMPACT_GLB_DEFAULTS: WriteCompactGlbOptions = {
  relativeError: 0.005,
  maxComponents: Infinity,
  avatar: false,
  quantize: true,
  normals: true,
};

/** The compact glb and its factorisation. */
interface CompactGlbOutput extends GlbOutput {
  /** Basis shapes kept (K). */
  components: number;
  /** Largest |offset| of the bake, metres (what the relative bound refers to). */
  largestOffset: number;
}

/**
 * The compact glb: the offsets matrix (vertices × frames) factored by truncated SVD into K basis
 * shapes (scalar basis × template normal) and their weight tracks, K the smallest meeting the RMS
 * bound (factor-offsets.ts).
 *
 * Every weight stays in [0, 1]. A basis track w_k(t) spans some [a_k, b_k] and takes either sign, but
 * DCC tools treat morph weights as 0..1 sliders: Blender 4.5 clamps shape-key values to the slider
 * range, and its glTF importer widens the range only to the first key's value (io_scene_gltf2
 * animation_weight.py reads `coords[1:2]`), so negative or large weights would play wrong. So each
 * basis target is stored as (b_k − a_k)·shape_k with weight (w_k − a_k)/(b_k − a_k), and one extra
 * "bias" target Σ a_k·shape_k has weight 1 throughout: K + 1 targets, the same motion.
 *
 * With `quantize`, targets are SHORT (positions) / BYTE (normals) normalized wherever they fit in
 * [-1, 1]; the error is measured against the core's positions exactly as a player reconstructs them
 * from the file, and floats are used instead if quantising would break the bound.
 */
export async function writeCompactGlb(bake: Bake, options: Partial<WriteCompactGlbOptions> = {}): Promise<CompactGlbOutput> {
  const o = assignDefaults(WRITE_COMPACT_GLB_DEFAULTS, options);
  const factorOptions = {
    relativeError: o.relativeError,
    absoluteError: o.absoluteError,
    maxComponents: o.maxComponents,
    signal: o.signal,
    // 16-bit normalized targets hold [-1, 1] m in steps of 1/32767 m.
    roundingStep: o.quantize ? 1 / 32767 : undefined,
  };
  let factors = factorOffsets(bake.offsets, bake.vertexCount, bake.frameCount, { ...factorOptions, onProgress: o.onProgress });
  if (o.signal?.aborted) throw new ExportCancelledError();
  // Encoding progress in percent: normal projection 0–45, error measurement 45–90, writing 90–100.
  const progress = (stage: 0 | 1) => (fraction: number) =>
    o.onProgress?.({ phase: 'encode', done: Math.round(45 * stage + 45 * fraction), total: 100 });
  let layout = unitWeightLayout(bake, factors, o.normals, progress(0));
  let stored = storeTargets(layout, o.quantize);
  let error = reconstructionError(bake, layout, stored, progress(1));
  // The rounding prediction is a model; if the measured error misses the bound, spend a few more
  // components, as long as the quantised file stays smaller than the float one (a quantised target
  // takes half the bytes), else store floats at the K the bound alone needs.
  for (let attempt = 0; stored.quantized && error.rms > factors.bound && attempt < 3; attempt++) {
    const K = Math.min(bake.frameCount, factors.components + Math.max(1, Math.ceil(0.02 * factors.components)));
    if (K === factors.components || K >= 2 * factors.componentsWithoutRounding) break;
    if (o.signal?.aborted) throw new ExportCancelledError();
    factors = factorOffsets(bake.offsets, bake.vertexCount, bake.frameCount, { ...factorOptions, components: K });
    layout = unitWeightLayout(bake, factors, o.normals, progress(0));
    stored = storeTargets(layout, true);
    error = reconstructionError(bake, layout, stored, progress(1));
  }
  if (stored.quantized && error.rms > factors.bound) {
    factors = factorOffsets(bake.offsets, bake.vertexCount, bake.frameCount, { ...factorOptions, roundingStep: undefined });
    layout = unitWeightLayout(bake, factors, o.normals, progress(0));
    stored = storeTargets(layout, false);
    error = reconstructionError(bake, layout, stored, progress(1));
  }
  error.bound = factors.bound;
  if (o.signal?.aborted) throw new ExportCancelledError();

  const F = bake.frameCount;
  const T = layout.positions.length;
  const { document, cape, mesh, primitive } = createCapeDocument(bake, { avatar: o.avatar, format: 'compact' });
  const buffer = document.getRoot().listBuffers()[0];
  const vec3 = (array: Float32Array | Int16Array | Int8Array) =>
    document
      .createAccessor()
      .setBuffer(buffer)
      .setType('VEC3')
      .setArray(array as TypedArray)
      .setNormalized(!(array instanceof Float32Array));
  const names = layout.names;
  for (let t = 0; t < T; t++) {
    const target = document.createPrimitiveTarget(names[t]);
    target.setAttribute('POSITION', vec3(stored.positions[t]));
    if (stored.normals) target.setAttribute('NORMAL', vec3(stored.normals[t]));
    primitive.addTarget(target);
  }
  if (stored.quantized) document.createExtension(KHRMeshQuantization).setRequired(true);
  mesh.setWeights(new Array<number>(T).fill(0)).setExtras({ targetNames: names });

  const keys = bake.loop ? F + 1 : F;
  const weights = new Float32Array(keys * T);
  for (let i = 0; i < keys; i++) weights.set(layout.weights.subarray((i % F) * T, ((i % F) + 1) * T), i * T);
  addWeightsAnimation(document, cape, weights, T, { fps: bake.fps, loop: bake.loop });
  o.onProgress?.({ phase: 'encode', done: 90, total: 100 });
  const bytes = await encodeGlb(document);
  o.onProgress?.({ phase: 'encode', done: 100, total: 100 });
  return {
    bytes,
    morphTargets: T,
    quantized: stored.quantized,
    error,
    components: factors.components,
    largestOffset: factors.largestOffset,
  };
}

/** Targets (bias first, then the K basis shapes) and per-frame weights, all in [0, 1]. */
interface UnitWeightLayout {
  names: string[];
  /** T × 3n position deltas at weight 1. */
  positions: Float32Array[];
  /** T × 3n normal deltas at weight 1, or undefined. */
  normals?: Float32Array[];
  /** F × T weights, frame-major; the bias column is 1. */
  weights: Float32Array;
}

function unitWeightLayout(bake: Bake, factors: OffsetFactors, withNormals: boolean, tick?: (fraction: number) => void): UnitWeightLayout {
  const n = bake.vertexCount;
  const n3 = n * 3;
  const F = bake.frameCount;
  const K = factors.components;
  const T = K + 1;
  const biasP = new Float64Array(n3);
  const biasN = new Float64Array(n3);
  const positions: Float32Array[] = [];
  const normals: Float32Array[] = [];
  const weights = new Float32Array(F * T);
  const names = ['bias'];
  for (let j = 0; j < F; j++) weights[j * T] = 1;
  const normalProjections = withNormals ? projectNormalDeltas(bake, factors, tick) : [];
  const directions = bake.offsetDirections ?? bake.restNormals;
  for (let k = 0; k < K; k++) {
    const track = factors.temporal.subarray(k * F, (k + 1) * F);
    let a = Infinity;
    let b = -Infinity;
    for (const w of track) {
      a = Math.min(a, w);
      b = Math.max(b, w);
    }
    const range = b - a;
    // Shape k at weight 1: the scalar basis along the template normal (docs/model.md §1), in the
    // bake's space.
    const shape = new Float64Array(n3);
    for (let v = 0; v < n; v++) {
      const s = factors.basis[k * n + v];
      for (let c = 0; c < 3; c++) shape[v * 3 + c] = s * directions[v * 3 + c];
    }
    for (let i = 0; i < n3; i++) biasP[i] += a * shape[i];
    positions.push(Float32Array.from(shape, (x) => x * range));
    if (withNormals) {
      const nk = normalProjections[k];
      for (let i = 0; i < n3; i++) biasN[i] += a * nk[i];
      normals.push(Float32Array.from(nk, (x) => x * range));
    }
    for (let j = 0; j < F; j++) weights[j * T + k + 1] = range > 0 ? (track[j] - a) / range : 0;
    names.push(`basis_${String(k).padStart(3, '0')}`);
  }
  positions.unshift(Float32Array.from(biasP));
  if (withNormals) normals.unshift(Float32Array.from(biasN));
  return { names, positions, normals: withNormals ? normals : undefined, weights };
}

/**
 * Least-squares normal deltas for each weight track: the frames' normal deltas projected on v_k (the
 * temporal rows are orthonormal, so the projection is the least-squares fit). K × F × 3n multiply-adds,
 * done in vertex blocks so the K accumulators of a block stay in cache.
 */
function projectNormalDeltas(bake: Bake, factors: OffsetFactors, tick?: (fraction: number) => void): Float64Array[] {
  const n3 = bake.vertexCount * 3;
  const F = bake.frameCount;
  const K = factors.components;
  const out = Array.from({ length: K }, () => new Float64Array(n3));
  const d = new Float64Array(BLOCK);
  for (let c0 = 0; c0 < n3; c0 += BLOCK) {
    if (c0 % (BLOCK * 8) === 0) tick?.(c0 / n3);
    const c1 = Math.min(n3, c0 + BLOCK);
    for (let j = 0; j < F; j++) {
      const nrm = bake.normals.subarray(j * n3, (j + 1) * n3);
      for (let i = c0; i < c1; i++) d[i - c0] = nrm[i] - bake.restNormals[i];
      let k = 0;
      // Four tracks per pass: each delta is loaded once for four multiply-adds.
      for (; k + 3 < K; k += 4) {
        const [w0, w1, w2, w3] = [
          factors.temporal[k * F + j],
          factors.temporal[(k + 1) * F + j],
          factors.temporal[(k + 2) * F + j],
          factors.temporal[(k + 3) * F + j],
        ];
        const [a0, a1, a2, a3] = [out[k], out[k + 1], out[k + 2], out[k + 3]];
        for (let i = c0; i < c1; i++) {
          const x = d[i - c0];
          a0[i] += w0 * x;
          a1[i] += w1 * x;
          a2[i] += w2 * x;
          a3[i] += w3 * x;
        }
      }
      for (; k < K; k++) {
        const w = factors.temporal[k * F + j];
        const acc = out[k];
        for (let i = c0; i < c1; i++) acc[i] += w * d[i - c0];
      }
    }
  }
  return out;
}

/** Floats per block of the blocked loops: 256 vertices; K blocks of it fit in a 2 MB cache. */
const BLOCK = 768;

/** The target arrays as written to the file. */
interface StoredTargets {
  positions: (Float32Array | Int16Array)[];
  normals?: (Float32Array | Int8Array)[];
  quantized: boolean;
}

function storeTargets(layout: UnitWeightLayout, quantize: boolean): StoredTargets {
  let quantized = false;
  const store = <B extends 8 | 16>(values: Float32Array, bits: B) => {
    if (quantize && maxAbs(values) <= 1) {
      quantized = true;
      return quantizeSnorm(values, bits) as B extends 8 ? Int8Array : Int16Array;
    }
    return values;
  };
  const positions = layout.positions.map((p) => store(p, 16));
  const normals = layout.normals?.map((p) => store(p, 8));
  return { positions, normals, quantized };
}

function reconstructionError(bake: Bake, layout: UnitWeightLayout, stored: StoredTargets, tick?: (fraction: number) => void): ExportError {
  const n3 = bake.vertexCount * 3;
  const F = bake.frameCount;
  const T = stored.positions.length;
  // Exactly what a player adds up: the dequantised targets × the float32 weights. Blocked over
  // vertices (like projectNormalDeltas) so the T target blocks stay in cache across frames.
  const targets = stored.positions.map((p) => (p instanceof Float32Array ? p : Float32Array.from(p, (c) => dequantizeSnorm(c, 16))));
  const acc = new Float64Array(BLOCK);
  let sum = 0;
  let max = 0;
  for (let c0 = 0; c0 < n3; c0 += BLOCK) {
    if (c0 % (BLOCK * 8) === 0) tick?.(c0 / n3);
    const c1 = Math.min(n3, c0 + BLOCK);
    for (let j = 0; j < F; j++) {
      for (let i = c0; i < c1; i++) acc[i - c0] = bake.restPositions[i];
      let t = 0;
      // Four targets per pass: the accumulator is loaded and stored once for four multiply-adds.
      for (; t + 3 < T; t += 4) {
        const [w0, w1, w2, w3] = [
          layout.weights[j * T + t],
          layout.weights[j * T + t + 1],
          layout.weights[j * T + t + 2],
          layout.weights[j * T + t + 3],
        ];
        const [t0, t1, t2, t3] = [targets[t], targets[t + 1], targets[t + 2], targets[t + 3]];
        for (let i = c0; i < c1; i++) acc[i - c0] += w0 * t0[i] + w1 * t1[i] + w2 * t2[i] + w3 * t3[i];
      }
      for (; t < T; t++) {
        const w = layout.weights[j * T + t];
        const target = targets[t];
        for (let i = c0; i < c1; i++) acc[i - c0] += w * target[i];
      }
      const core = j * n3;
      for (let i = c0; i < c1; i += 3) {
        const dx = acc[i - c0] - bake.positions[core + i];
        const dy = acc[i - c0 + 1] - bake.positions[core + i + 1];
        const dz = acc[i - c0 + 2] - bake.positions[core + i + 2];
        const e2 = dx * dx + dy * dy + dz * dz;
        sum += e2;
        if (e2 > max) max = e2;
      }
    }
  }
  return { rms: Math.sqrt(sum / (bake.vertexCount * F)), max: Math.sqrt(max) };
}

function maxAbs(a: ArrayLike<number>): number {
  let m = 0;
  for (let i = 0; i < a.length; i++) m = Math.max(m, Math.abs(a[i]));
  return m;
}
