import { assignDefaults } from './assign-defaults.js';
import type { TypedArray } from '@gltf-transform/core';
import { KHRMeshQuantization } from '@gltf-transform/extensions';
import { addWeightsAnimation } from './add-weights-animation.js';
import { createCapeDocument } from './create-cape-document.js';
import { encodeGlb } from './encode-glb.js';
import { factorOffsets } from './factor-offsets.js';
import type { OffsetFactors } from './factor-offsets.js';
import { measureError } from './measure-error.js';
import { dequantizeSnorm, quantizeSnorm } from './quantize-snorm.js';
import { ExportCancelledError } from './types.js';
import type { Bake, ExportError, ProgressCallback } from './types.js';
import type { GlbOutput } from './write-glb.js';

/** Options of {@link writeCompactGlb}. */
export interface WriteCompactGlbOptions {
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

export const WRITE_COMPACT_GLB_DEFAULTS: WriteCompactGlbOptions = {
  relativeError: 0.005,
  maxComponents: Infinity,
  avatar: false,
  quantize: true,
  normals: true,
};

/** The compact glb and its factorisation. */
export interface CompactGlbOutput extends GlbOutput {
  /** Basis shapes kept (K). */
  components: number;
  /** Largest |offset| of the bake, metres (what the relative bound refers to). */
  largestOffset: number;
}

/**
 * The compact glb: the offsets matrix (vertices × frames) factored by truncated SVD into K basis
 * shapes (morph targets: scalar basis × template normal) and a K-weight LINEAR track. K is the
 * smallest meeting the RMS bound. With `quantize`, basis shapes are stored as SHORT normalized, each
 * scaled to fill [-1, 1], the scale moved into its weights; the error is then measured against the
 * core's positions exactly as a player reconstructs them, and floats are used instead if it would
 * break the bound.
 */
export async function writeCompactGlb(bake: Bake, options: Partial<WriteCompactGlbOptions> = {}): Promise<CompactGlbOutput> {
  const o = assignDefaults(WRITE_COMPACT_GLB_DEFAULTS, options);
  const factors = factorOffsets(bake.offsets, bake.vertexCount, bake.frameCount, {
    relativeError: o.relativeError,
    absoluteError: o.absoluteError,
    maxComponents: o.maxComponents,
    onProgress: o.onProgress,
    signal: o.signal,
  });
  if (o.signal?.aborted) throw new ExportCancelledError();
  const shapes = basisShapes(bake, factors, o.normals);
  let quantized = o.quantize;
  let error = reconstructionError(bake, factors, shapes, quantized);
  if (quantized && error.rms > factors.bound) {
    quantized = false;
    error = reconstructionError(bake, factors, shapes, false);
  }
  error.bound = factors.bound;
  if (o.signal?.aborted) throw new ExportCancelledError();

  const K = factors.components;
  const F = bake.frameCount;
  const { document, cape, mesh, primitive } = createCapeDocument(bake, { avatar: o.avatar, format: 'compact' });
  const buffer = document.getRoot().listBuffers()[0];
  const vec3 = (array: Float32Array | Int16Array | Int8Array) =>
    document.createAccessor().setBuffer(buffer).setType('VEC3').setArray(array as TypedArray).setNormalized(!(array instanceof Float32Array));
  const names: string[] = [];
  for (let k = 0; k < K; k++) {
    const target = document.createPrimitiveTarget(`basis_${k}`);
    const scale = quantized ? shapes.scales[k] : 1;
    target.setAttribute('POSITION', vec3(quantized ? quantizeSnorm(shapes.positions[k], 16, scale) : shapes.positions[k]));
    if (shapes.normals) {
      target.setAttribute('NORMAL', vec3(quantized ? quantizeSnorm(shapes.normals[k], 8, scale) : shapes.normals[k]));
    }
    primitive.addTarget(target);
    names.push(`basis_${String(k).padStart(3, '0')}`);
  }
  if (quantized) document.createExtension(KHRMeshQuantization).setRequired(true);
  mesh.setWeights(new Array(K).fill(0)).setExtras({ targetNames: names });

  const keys = bake.loop ? F + 1 : F;
  const weights = new Float32Array(keys * K);
  for (let i = 0; i < keys; i++) {
    for (let k = 0; k < K; k++) weights[i * K + k] = keyWeight(factors, shapes, k, i % F, quantized);
  }
  addWeightsAnimation(document, cape, weights, K, { fps: bake.fps, loop: bake.loop });
  o.onProgress?.({ phase: 'encode', done: 1, total: 2 });
  const bytes = await encodeGlb(document);
  o.onProgress?.({ phase: 'encode', done: 2, total: 2 });
  return { bytes, morphTargets: K, quantized, error, components: K, largestOffset: factors.largestOffset };
}

interface BasisShapes {
  /** K × 3n position deltas of each basis shape at weight 1. */
  positions: Float32Array[];
  /** K × 3n normal deltas, or undefined. */
  normals?: Float32Array[];
  /** Per shape, the largest |component| of its position and normal deltas (the quantisation scale). */
  scales: Float64Array;
}

function basisShapes(bake: Bake, factors: OffsetFactors, withNormals: boolean): BasisShapes {
  const n = bake.vertexCount;
  const n3 = n * 3;
  const F = bake.frameCount;
  const K = factors.components;
  const positions: Float32Array[] = [];
  const normals: Float32Array[] = [];
  const scales = new Float64Array(K);
  for (let k = 0; k < K; k++) {
    const p = new Float32Array(n3);
    for (let v = 0; v < n; v++) {
      const s = factors.basis[k * n + v];
      for (let c = 0; c < 3; c++) p[v * 3 + c] = s * bake.restNormals[v * 3 + c];
    }
    positions.push(p);
    let scale = maxAbs(p);
    if (withNormals) {
      // Least-squares normal deltas for these weights: project the frames' normal deltas on v_k
      // (the temporal rows are orthonormal, so the projection is the least-squares fit).
      const acc = new Float64Array(n3);
      for (let j = 0; j < F; j++) {
        const w = factors.temporal[k * F + j];
        const nrm = bake.normals.subarray(j * n3, (j + 1) * n3);
        for (let i = 0; i < n3; i++) acc[i] += w * (nrm[i] - bake.restNormals[i]);
      }
      const q = Float32Array.from(acc);
      normals.push(q);
      scale = Math.max(scale, maxAbs(q));
    }
    scales[k] = scale > 0 ? scale : 1;
  }
  return { positions, normals: withNormals ? normals : undefined, scales };
}

function keyWeight(factors: OffsetFactors, shapes: BasisShapes, k: number, frame: number, quantized: boolean): number {
  const F = factors.temporal.length / factors.components;
  const w = factors.temporal[k * F + frame];
  return quantized ? w * shapes.scales[k] : w;
}

function reconstructionError(bake: Bake, factors: OffsetFactors, shapes: BasisShapes, quantized: boolean): ExportError {
  const K = factors.components;
  const n3 = bake.vertexCount * 3;
  // Exactly what a player adds up: dequantised target × the stored (float32) weight.
  const stored = shapes.positions.map((p, k) => {
    if (!quantized) return p;
    // The scale itself is in the weight (keyWeight), as in the file.
    const q = quantizeSnorm(p, 16, shapes.scales[k]);
    return Float32Array.from(q, (c) => dequantizeSnorm(c, 16));
  });
  return measureError(bake, (j, out) => {
    out.set(bake.restPositions);
    for (let k = 0; k < K; k++) {
      const w = Math.fround(keyWeight(factors, shapes, k, j, quantized));
      const t = stored[k];
      for (let i = 0; i < n3; i++) out[i] += w * t[i];
    }
  });
}

function maxAbs(a: Float32Array): number {
  let m = 0;
  for (let i = 0; i < a.length; i++) m = Math.max(m, Math.abs(a[i]));
  return m;
}
