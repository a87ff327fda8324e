import { assignDefaults } from './assign-defaults.js';
import type { TypedArray } from '@gltf-transform/core';
import { KHRMeshQuantization } from '@gltf-transform/extensions';
import { addPoseChannels } from './add-rig.js';
import { addWeightsAnimation } from './add-weights-animation.js';
import { applyBlend, blendMatrix, morphFrames } from './cape-skin.js';
import type { MorphFrames } from './cape-skin.js';
import { createCapeDocument } from './create-cape-document.js';
import { encodeGlb } from './encode-glb.js';
import { factorOffsets } from './factor-offsets.js';
import type { OffsetFactors } from './factor-offsets.js';
import { dequantizeSnorm, quantizeSnorm } from './quantize-snorm.js';
import { ExportCancelledError, ExportInputError } from './types.js';
import type { AngleError, Bake, ExportError, ProgressCallback } from './types.js';
import { MORPH_TARGET_LIMIT } from './write-glb.js';
import type { GlbOutput } from './write-glb.js';

/** Options of {@link writeCompactGlb}. */
interface WriteCompactGlbOptions {
  /** RMS error bound as a fraction of the largest |offset| (0.005 = 0.5%). */
  relativeError: number;
  /** RMS error bound in metres; overrides relativeError when set. */
  absoluteError?: number;
  /**
   * RMS bound of the normals' angle error, degrees: the normal targets use the fewest weight
   * tracks that meet it (the remaining targets carry no normal deltas and cost no bytes).
   */
  normalError: number;
  /** Most morph targets the file may have (basis shapes + the bias target). */
  maxMorphTargets: number;
  avatar: boolean;
  /**
   * Store targets as normalized integers where the measured error still meets the bound: positions
   * 16-bit, or 8-bit for shapes whose weights are small enough; normals 8-bit.
   */
  quantize: boolean;
  /** Add NORMAL morph targets (the frames' normal deltas projected on the same weights). */
  normals: boolean;
  onProgress?: ProgressCallback;
  signal?: AbortSignal;
}

const WRITE_COMPACT_GLB_DEFAULTS: WriteCompactGlbOptions = {
  relativeError: 0.005,
  normalError: 2,
  maxMorphTargets: MORPH_TARGET_LIMIT,
  avatar: false,
  quantize: true,
  normals: true,
};

/** The compact glb and its factorisation. */
interface CompactGlbOutput extends GlbOutput {
  /** Basis shapes kept (K). */
  components: number;
  /** Basis shapes that carry normal deltas (the others' NORMAL is zero). */
  normalComponents: number;
  /** Basis shapes whose positions are stored in 8 bits. */
  positions8Bit: number;
  /** Whether the basis shapes are full displacements (3 values per vertex) rather than offsets along the directions. */
  displacements: boolean;
  /** Largest |offset| of the bake, metres (what the relative bound refers to). */
  largestOffset: number;
  /** Angle between the normals a player shows and the bake's, degrees (undefined without normals). */
  normalError?: AngleError;
}

/**
 * Share of the bound the scalar model's residual may take before the basis shapes become full
 * displacements: the scalar model is 3× cheaper to factor, and a residual of a tenth of the bound
 * costs 0.5% of the error budget (errors add in quadrature).
 */
const SCALAR_RESIDUAL_SHARE = 0.1;
/** Components computed beyond the K the bound needs: more, coarser-rounded shapes may be smaller. */
const SPARE_COMPONENTS = 12;
/**
 * Share of the rounding budget the 8-bit choice may spend by prediction; the rest absorbs the
 * prediction's error (rounding is not quite uniform noise), checked by measuring afterwards.
 */
const ROUNDING_SAFETY = 0.8;

/**
 * The compact glb: the bake's motion factored by truncated SVD into K basis shapes and their weight
 * tracks, K the smallest meeting the RMS bound (factor-offsets.ts).
 *
 * What is factored: the offsets are scalars along the template normals (docs/model.md §1), so a
 * vertices × frames matrix of scalars is the cheap model. The body's push-out moves vertices off
 * those directions, so when the scalar model's residual (positions − rest − offset × direction) is
 * more than a tenth of the bound, the full displacements (positions − rest, 3 values per vertex)
 * are factored instead: the bound then holds for every scene. On a moving rig the frames factored
 * are the bind-space ones (cape-skin.ts: what a player skins), the cape is skinned to the rig and
 * the error is measured after skinning, against the core's positions.
 *
 * Every weight stays in [0, 1]. A basis track w_k(t) spans some [a_k, b_k] and takes either sign, but
 * DCC tools treat morph weights as 0..1 sliders: Blender 4.5 clamps shape-key values to the slider
 * range, and its glTF importer widens the range only to the first key's value (io_scene_gltf2
 * animation_weight.py reads `coords[1:2]`), so negative or large weights would play wrong. So each
 * basis target is (b_k − a_k)·shape_k with weight (w_k − a_k)/(b_k − a_k), and one extra "bias"
 * target Σ a_k·shape_k has weight 1 throughout: K + 1 targets, the same motion.
 *
 * With `quantize`, each target is divided by its largest component s (so the integers use their
 * whole range) and its weight multiplied by s, which keeps weights in [0, 1]. Positions are 16-bit,
 * or 8-bit for the shapes whose weights are small enough that the predicted rounding fits the error
 * budget, the choice of K and of the 8-bit shapes being the smallest file that meets it; normals
 * 8-bit, and only on the first shapes that the normal bound needs (the others' NORMAL accessor has
 * no data: zeros by the glTF spec). The error is measured against the core's positions exactly as a
 * player reconstructs them from the file; if it misses the bound, 8-bit shapes go back to 16 bits,
 * then floats are used.
 */
export async function writeCompactGlb(bake: Bake, options: Partial<WriteCompactGlbOptions> = {}): Promise<CompactGlbOutput> {
  const o = assignDefaults(WRITE_COMPACT_GLB_DEFAULTS, options);
  // What the morph targets hold: the bake's frames, or on a moving rig the same frames in bind space.
  const morph = morphFrames(bake);
  const played = morph.pose ? { ...bake, positions: morph.positions, normals: morph.normals } : bake;
  const n = bake.vertexCount;
  const F = bake.frameCount;
  const samples = n * F;
  const largestOffset = maxAbs(bake.offsets);
  const bound = o.absoluteError ?? o.relativeError * largestOffset;
  const model = displacementModel(played, bound);
  // The scalar model's residual takes its share of the budget; truncation gets the rest.
  const truncationBound = Math.sqrt(Math.max(0, bound * bound - model.residual / samples));
  const maxComponents = Math.max(1, Math.floor(o.maxMorphTargets) - 1);
  const factors = factorOffsets(model.values, n, F, {
    absoluteError: truncationBound,
    maxComponents,
    valuesPerVertex: model.valuesPerVertex,
    spare: o.quantize ? SPARE_COMPONENTS : 0,
    onProgress: o.onProgress,
    signal: o.signal,
  });
  if (factors.rms > truncationBound) {
    throw new ExportInputError(
      `the compact glb needs more than ${maxComponents} basis shapes for an RMS error of ${mm(bound)} mm: ` +
        `${maxComponents + 1} morph targets with the bias target, the limit (${o.maxMorphTargets}; three.js on mobile GPUs and ` +
        `Filament stop near 256). Raise the error bound, export fewer frames, or use --format vat`,
    );
  }
  if (o.signal?.aborted) throw new ExportCancelledError();
  // Encoding progress in percent: shapes and normal projection 0–30, error measurement 30–90, writing 90–100.
  const tick = (from: number, span: number) => (fraction: number) =>
    o.onProgress?.({ phase: 'encode', done: Math.round(from + span * fraction), total: 100 });
  const shapes = basisShapes(played, factors, o.normals, tick(0, 30));
  const normalsFor = (K: number) => normalTracks(shapes, K, o.normals ? samples : 0, o.normalError);
  const truncation = (K: number) => (factors.discarded[K] + model.residual) / samples;

  let plan = o.quantize ? cheapestPlan(shapes, factors, normalsFor, bound, truncation, n) : undefined;
  let layout = plan
    ? targetLayout(shapes, plan, true, F, bake.restNormals)
    : targetLayout(shapes, floatPlan(factors.components, normalsFor), false, F, bake.restNormals);
  let error = measurePositions(bake, layout, morph, tick(30, 40));
  // The rounding prediction is a model; if the measured error misses the bound, give the 8-bit
  // shapes with the largest predicted rounding back their 16 bits, a third at a time.
  for (let attempt = 0; plan && error.rms > bound && attempt < 4; attempt++) {
    if (o.signal?.aborted) throw new ExportCancelledError();
    plan = plan.eightBit.length > 0 ? fewerEightBit(plan) : moreComponents(plan, factors, normalsFor);
    if (!plan) break;
    layout = targetLayout(shapes, plan, true, F, bake.restNormals);
    error = measurePositions(bake, layout, morph, tick(30, 40));
  }
  if (layout.quantized && error.rms > bound) {
    layout = targetLayout(shapes, floatPlan(factors.components, normalsFor), false, F, bake.restNormals);
    error = measurePositions(bake, layout, morph, tick(30, 40));
  }
  error.bound = bound;
  const normalError = o.normals ? measureNormals(played, layout, tick(70, 20)) : undefined;
  if (o.signal?.aborted) throw new ExportCancelledError();

  const T = layout.targets.length;
  const { document, cape, mesh, primitive, joints } = createCapeDocument(bake, { avatar: o.avatar, format: 'compact', skin: true });
  const buffer = document.getRoot().listBuffers()[0];
  const vec3 = (array: Float32Array | Int16Array | Int8Array) =>
    document
      .createAccessor()
      .setBuffer(buffer)
      .setType('VEC3')
      .setArray(array as TypedArray)
      .setNormalized(!(array instanceof Float32Array));
  for (const t of layout.targets) {
    const target = document.createPrimitiveTarget(t.name);
    target.setAttribute('POSITION', vec3(t.positions));
    // glTF-Transform writes an all-zero sparse accessor with no data at all.
    if (layout.withNormals) {
      const zero = layout.quantized ? new Int8Array(3 * n) : new Float32Array(3 * n);
      target.setAttribute('NORMAL', vec3(t.normals ?? zero).setSparse(t.normals === undefined));
    }
    primitive.addTarget(target);
  }
  if (layout.storedRestNormals)
    primitive
      .getAttribute('NORMAL')!
      .setArray(layout.storedRestNormals as TypedArray)
      .setNormalized(true);
  if (layout.quantized) document.createExtension(KHRMeshQuantization).setRequired(true);
  mesh.setWeights(new Array<number>(T).fill(0)).setExtras({ targetNames: layout.targets.map((t) => t.name) });

  const keys = bake.loop ? F + 1 : F;
  const weights = layout.storedWeights instanceof Uint16Array ? new Uint16Array(keys * T) : new Float32Array(keys * T);
  for (let i = 0; i < keys; i++) weights.set(layout.storedWeights.subarray((i % F) * T, ((i % F) + 1) * T), i * T);
  const { animation, input } = addWeightsAnimation(document, cape, weights, T, { fps: bake.fps, loop: bake.loop });
  if (bake.rig && joints) addPoseChannels(document, animation, input, joints, bake.rig, F);
  o.onProgress?.({ phase: 'encode', done: 90, total: 100 });
  const bytes = await encodeGlb(document);
  o.onProgress?.({ phase: 'encode', done: 100, total: 100 });
  const K = T - 1;
  return {
    bytes,
    morphTargets: T,
    quantized: layout.quantized,
    error,
    components: K,
    normalComponents: layout.withNormals ? layout.targets.filter((t) => t.normals).length - 1 : 0,
    positions8Bit: layout.targets.filter((t) => t.positions instanceof Int8Array).length,
    displacements: model.valuesPerVertex === 3,
    largestOffset,
    normalError,
  };
}

/** What is factored: scalar offsets along the directions, or full displacements. */
interface DisplacementModel {
  /** Frame-major, F × n (scalars) or F × 3n (displacements). */
  values: Float32Array;
  valuesPerVertex: 1 | 3;
  /** Squared error of the model itself, summed over vertices × frames (0 for displacements). */
  residual: number;
}

function displacementModel(bake: Bake, bound: number): DisplacementModel {
  const n = bake.vertexCount;
  const n3 = 3 * n;
  const F = bake.frameCount;
  const directions = bake.offsetDirections ?? bake.restNormals;
  let residual = 0;
  for (let j = 0; j < F; j++) {
    for (let v = 0; v < n; v++) {
      const s = bake.offsets[j * n + v];
      for (let c = 0; c < 3; c++) {
        const i = v * 3 + c;
        const d = bake.positions[j * n3 + i] - bake.restPositions[i] - s * directions[i];
        residual += d * d;
      }
    }
  }
  if (Math.sqrt(residual / (n * F)) <= SCALAR_RESIDUAL_SHARE * bound) return { values: bake.offsets, valuesPerVertex: 1, residual };
  const values = new Float32Array(F * n3);
  for (let j = 0; j < F; j++) for (let i = 0; i < n3; i++) values[j * n3 + i] = bake.positions[j * n3 + i] - bake.restPositions[i];
  return { values, valuesPerVertex: 3, residual: 0 };
}

/** Basis shape k at its unit weight: its range of motion, its weights in [0, 1], its share of the bias. */
interface BasisShape {
  /** 3n position deltas: range_k × shape_k. */
  positions: Float32Array;
  /** 3n normal deltas: range_k × (the normal deltas projected on track k). */
  normals?: Float32Array;
  /** F weights in [0, 1]: (w_k − a_k) / range_k. */
  weights: Float32Array;
  /** a_k / range_k: the bias target holds Σ_k bias_k × positions_k (and normals). */
  bias: number;
  /** Squared normal deltas the track explains, summed over vertices × frames. */
  normalEnergy: number;
  /** Squared normal deltas of the whole bake (the same on every shape), summed over vertices × frames. */
  normalTotal: number;
}

function basisShapes(bake: Bake, factors: OffsetFactors, withNormals: boolean, tick: (fraction: number) => void): BasisShape[] {
  const n = bake.vertexCount;
  const n3 = n * 3;
  const F = bake.frameCount;
  const rows = factors.rows;
  const directions = bake.offsetDirections ?? bake.restNormals;
  const normalDeltas = withNormals ? projectNormalDeltas(bake, factors.temporal, rows, tick) : undefined;
  const out: BasisShape[] = [];
  for (let k = 0; k < rows; k++) {
    const track = factors.temporal.subarray(k * F, (k + 1) * F);
    let a = Infinity;
    let b = -Infinity;
    for (const w of track) {
      a = Math.min(a, w);
      b = Math.max(b, w);
    }
    // A constant track (range 0) moves nothing: its shape goes wholly into the bias.
    const range = b - a;
    const unit = range > 0 ? range : 1;
    const positions = new Float32Array(n3);
    if (factors.valuesPerVertex === 3) {
      for (let i = 0; i < n3; i++) positions[i] = factors.basis[k * n3 + i] * unit;
    } else {
      // The scalar basis along the directions (docs/model.md §1), in the bake's space.
      for (let v = 0; v < n; v++) {
        const s = factors.basis[k * n + v] * unit;
        for (let c = 0; c < 3; c++) positions[v * 3 + c] = s * directions[v * 3 + c];
      }
    }
    let normalEnergy = 0;
    let normals: Float32Array | undefined;
    if (normalDeltas) {
      const p = normalDeltas.projections[k];
      for (let i = 0; i < n3; i++) normalEnergy += p[i] * p[i];
      normals = Float32Array.from(p, (x) => x * unit);
    }
    const weights = Float32Array.from(track, (w) => (range > 0 ? (w - a) / range : 0));
    out.push({ positions, normals, weights, bias: a / unit, normalEnergy, normalTotal: normalDeltas?.energy ?? 0 });
  }
  return out;
}

/**
 * Which of the first K shapes carry normal deltas: the fewest whose normal targets keep the RMS
 * angle error within `degrees`, taken by the normal deltas they explain, largest first. The normal
 * deltas' least-squares residual is their energy minus what the chosen tracks explain (the tracks
 * are orthonormal), and for unit normals a small delta's length is the angle in radians. With
 * `samples` 0 (no normal targets wanted), none.
 */
function normalTracks(shapes: BasisShape[], K: number, samples: number, degrees: number): boolean[] {
  const chosen = shapes.map(() => false);
  if (samples === 0 || K === 0) return chosen;
  const limit = (degrees * Math.PI) / 180;
  let left = shapes[0].normalTotal;
  const order = Array.from({ length: K }, (_, k) => k).sort((a, b) => shapes[b].normalEnergy - shapes[a].normalEnergy);
  for (const k of order) {
    if (Math.sqrt(Math.max(0, left) / samples) <= limit) break;
    chosen[k] = true;
    left -= shapes[k].normalEnergy;
  }
  return chosen;
}

/**
 * Least-squares normal deltas for each weight track: the frames' normal deltas projected on v_k (the
 * temporal rows are orthonormal, so the projection is the least-squares fit), and their total energy.
 * K × F × 3n multiply-adds, done in vertex blocks so the K accumulators of a block stay in cache.
 */
function projectNormalDeltas(
  bake: Bake,
  temporal: Float64Array,
  K: number,
  tick: (fraction: number) => void,
): { projections: Float64Array[]; energy: number } {
  const n3 = bake.vertexCount * 3;
  const F = bake.frameCount;
  const out = Array.from({ length: K }, () => new Float64Array(n3));
  const d = new Float64Array(BLOCK);
  let energy = 0;
  for (let c0 = 0; c0 < n3; c0 += BLOCK) {
    if (c0 % (BLOCK * 8) === 0) tick(c0 / n3);
    const c1 = Math.min(n3, c0 + BLOCK);
    for (let j = 0; j < F; j++) {
      const nrm = bake.normals.subarray(j * n3, (j + 1) * n3);
      for (let i = c0; i < c1; i++) {
        const x = nrm[i] - bake.restNormals[i];
        d[i - c0] = x;
        energy += x * x;
      }
      let k = 0;
      // Four tracks per pass: each delta is loaded once for four multiply-adds.
      for (; k + 3 < K; k += 4) {
        const [w0, w1, w2, w3] = [temporal[k * F + j], temporal[(k + 1) * F + j], temporal[(k + 2) * F + j], temporal[(k + 3) * F + j]];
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
        const w = temporal[k * F + j];
        const acc = out[k];
        for (let i = c0; i < c1; i++) acc[i] += w * d[i - c0];
      }
    }
  }
  return { projections: out, energy };
}

/** Floats per block of the blocked loops: 256 vertices; K blocks of it fit in a 2 MB cache. */
const BLOCK = 768;

/** Which targets the file gets and how each is stored. */
interface Plan {
  /** Basis shapes K (the file has K + 1 targets). */
  components: number;
  /** Per basis shape, whether it carries normal deltas. */
  normals: boolean[];
  /** Shapes stored with 8-bit positions, by predicted rounding error, smallest first. */
  eightBit: number[];
}

function floatPlan(components: number, normalsFor: (K: number) => boolean[]): Plan {
  return { components, normals: normalsFor(components), eightBit: [] };
}

/** Largest integer of a normalized type: 8-bit 127, 16-bit 32767. */
const LEVELS = { 8: 127, 16: 32767 } as const;

/**
 * The smallest file whose predicted error meets the bound: for each K from the one the bound needs
 * to the spare components, the truncation error plus every target's rounding (uniform noise of
 * variance step²/12 per coordinate, step = s / levels for a target divided by its largest
 * component s, times its mean squared weight), 8-bit positions taken for the shapes of least
 * rounding while the budget lasts.
 */
function cheapestPlan(
  shapes: BasisShape[],
  factors: OffsetFactors,
  normalsFor: (K: number) => boolean[],
  bound: number,
  truncation: (K: number) => number,
  n: number,
): Plan | undefined {
  const F = factors.temporal.length / Math.max(1, factors.rows);
  const rounding = (scale: number, meanSquareWeight: number, bits: 8 | 16) =>
    (meanSquareWeight * scale * scale * 3) / (12 * LEVELS[bits] ** 2);
  const positionScale = shapes.map((s) => maxAbs(s.positions));
  const normalScale = shapes.map((s) => (s.normals ? maxAbs(s.normals) : 0));
  const meanSquare = shapes.map((s) => s.weights.reduce((sum, w) => sum + w * w, 0) / F);
  const bias = new Float64Array(shapes[0].positions.length);
  let best: { plan: Plan; bytes: number } | undefined;
  for (let K = 1; K <= factors.rows; K++) {
    const shape = shapes[K - 1];
    for (let i = 0; i < bias.length; i++) bias[i] += shape.bias * shape.positions[i];
    if (K < factors.components) continue;
    if (positionScale.slice(0, K).some((s) => s > 1)) continue;
    const normals = normalsFor(K);
    const shapeScale = positionScale.map((p, k) => Math.min(1, Math.max(p, normals[k] ? normalScale[k] : 0)));
    let spent = truncation(K) + rounding(Math.max(maxAbs(bias), 1e-30), 1, 16);
    for (let k = 0; k < K; k++) spent += rounding(shapeScale[k], meanSquare[k], 16);
    const budget = ROUNDING_SAFETY * (bound * bound - spent);
    if (budget < 0) continue;
    const extra = (k: number) => rounding(shapeScale[k], meanSquare[k], 8) - rounding(shapeScale[k], meanSquare[k], 16);
    const order = Array.from({ length: K }, (_, k) => k).sort((a, b) => extra(a) - extra(b));
    const eightBit: number[] = [];
    let used = 0;
    for (const k of order) {
      if (used + extra(k) > budget) break;
      used += extra(k);
      eightBit.push(k);
    }
    // Bytes per vertex: a 16-bit VEC3 is padded to 8, an 8-bit one to 4 (vertex attributes align to 4).
    // Normal deltas beyond 1 are stored as floats (12 bytes).
    let normalBytes = normals.some(Boolean) ? 4 : 0;
    for (let k = 0; k < K; k++) if (normals[k]) normalBytes += normalScale[k] > shapeScale[k] ? 12 : 4;
    const bytes = n * (8 * (K + 1 - eightBit.length) + 4 * eightBit.length + normalBytes) + 2 * F * (K + 1);
    if (!best || bytes < best.bytes) best = { plan: { components: K, normals, eightBit }, bytes };
  }
  return best?.plan;
}

/** The plan with the third of its 8-bit shapes of largest predicted rounding back at 16 bits. */
function fewerEightBit(plan: Plan): Plan {
  const keep = plan.eightBit.length - Math.ceil(plan.eightBit.length / 3);
  return { ...plan, eightBit: plan.eightBit.slice(0, keep) };
}

/** One more 16-bit shape, if the factorisation has one to spare. */
function moreComponents(plan: Plan, factors: OffsetFactors, normalsFor: (K: number) => boolean[]): Plan | undefined {
  if (plan.components >= factors.rows) return undefined;
  return { components: plan.components + 1, normals: normalsFor(plan.components + 1), eightBit: [] };
}

/** One morph target as written, and as a player reads it back. */
interface StoredTarget {
  name: string;
  positions: Float32Array | Int16Array | Int8Array;
  /** Undefined: no normal deltas (a zero accessor in the file). */
  normals?: Float32Array | Int8Array;
  /** The positions a player reads (dequantised), before the weight. */
  decodedPositions: Float32Array;
  decodedNormals?: Float32Array;
}

/** Targets (bias first, then the K basis shapes) and per-frame weights, all in [0, 1]. */
interface TargetLayout {
  targets: StoredTarget[];
  /** F × T weights, frame-major, as a player reads them from the file. */
  weights: Float32Array;
  /** The same as stored: 16-bit normalized when quantised (steps of 1/65535), else float32. */
  storedWeights: Float32Array | Uint16Array;
  /** Rest normals as a player reads them: 8-bit normalized when quantised. */
  restNormals: Float32Array;
  /** The rest normals as stored, when quantised. */
  storedRestNormals?: Int8Array;
  quantized: boolean;
  withNormals: boolean;
}

function targetLayout(shapes: BasisShape[], plan: Plan, quantize: boolean, F: number, restNormals: Float32Array): TargetLayout {
  const K = plan.components;
  const n3 = shapes[0].positions.length;
  const withNormals = plan.normals.slice(0, K).some(Boolean);
  const biasP = new Float64Array(n3);
  const biasN = new Float64Array(withNormals ? n3 : 0);
  for (let k = 0; k < K; k++) {
    const s = shapes[k];
    for (let i = 0; i < n3; i++) biasP[i] += s.bias * s.positions[i];
    if (plan.normals[k]) for (let i = 0; i < n3; i++) biasN[i] += s.bias * s.normals![i];
  }
  const eightBit = new Set(plan.eightBit);
  const T = K + 1;
  const weights = new Float32Array(F * T);
  const targets: StoredTarget[] = [];
  let quantized = false;
  const add = (
    name: string,
    positions: Float32Array,
    normals: Float32Array | undefined,
    unitWeights: Float32Array | undefined,
    bits: 8 | 16,
  ) => {
    const t = targets.length;
    let scale = Math.min(1, Math.max(maxAbs(positions), normals ? maxAbs(normals) : 0));
    const stored: StoredTarget =
      quantize && scale > 0 && maxAbs(positions) <= 1
        ? quantizedTarget(name, positions, normals, scale, bits)
        : { name, positions, normals, decodedPositions: positions, decodedNormals: normals };
    if (stored.positions instanceof Float32Array) scale = 1;
    else quantized = true;
    for (let j = 0; j < F; j++) weights[j * T + t] = (unitWeights ? unitWeights[j] : 1) * scale;
    targets.push(stored);
  };
  add('bias', Float32Array.from(biasP), withNormals ? Float32Array.from(biasN) : undefined, undefined, 16);
  for (let k = 0; k < K; k++) {
    const s = shapes[k];
    add(`basis_${String(k).padStart(3, '0')}`, s.positions, plan.normals[k] ? s.normals : undefined, s.weights, eightBit.has(k) ? 8 : 16);
  }
  if (!quantized) return { targets, weights, storedWeights: weights, restNormals, quantized, withNormals };
  // Quantised files store the weights in 16 bits and the rest normals in 8 (as the exact glb's
  // normal deltas): the error measured is that of these values.
  const storedWeights = Uint16Array.from(weights, (w) => Math.round(w * 65535));
  const storedRestNormals = quantizeSnorm(restNormals, 8) as Int8Array;
  return {
    targets,
    weights: Float32Array.from(storedWeights, (c) => c / 65535),
    storedWeights,
    restNormals: Float32Array.from(storedRestNormals, (c) => dequantizeSnorm(c, 8)),
    storedRestNormals,
    quantized,
    withNormals,
  };
}

function quantizedTarget(
  name: string,
  positions: Float32Array,
  normals: Float32Array | undefined,
  scale: number,
  bits: 8 | 16,
): StoredTarget {
  const q = quantizeSnorm(positions, bits, scale);
  // Normal deltas beyond the scale (a track's projection may exceed 1, and the scale may not, or
  // its weight would leave [0, 1]) stay float rather than being clipped.
  const qn = normals && maxAbs(normals) <= scale ? (quantizeSnorm(normals, 8, scale) as Int8Array) : undefined;
  const fn = normals && !qn ? Float32Array.from(normals, (x) => x / scale) : undefined;
  return {
    name,
    positions: q,
    normals: qn ?? fn,
    decodedPositions: Float32Array.from(q, (c) => dequantizeSnorm(c, bits)),
    decodedNormals: qn ? Float32Array.from(qn, (c) => dequantizeSnorm(c, 8)) : fn,
  };
}

/**
 * Position error against the core's frames, exactly as a player adds up the targets: the decoded
 * targets × the float32 weights, then on a moving rig the skinning. Blocked over vertices so the T
 * target blocks stay in cache across frames.
 */
function measurePositions(bake: Bake, layout: TargetLayout, morph: MorphFrames, tick: (fraction: number) => void): ExportError {
  const n3 = bake.vertexCount * 3;
  const targets = layout.targets.map((t) => t.decodedPositions);
  let sum = 0;
  let max = 0;
  const pose = morph.pose;
  const m = new Float64Array(12);
  playBlocks(bake, bake.restPositions, targets, layout.weights, tick, (acc, c0, c1, j) => {
    const core = j * n3;
    for (let i = c0; i < c1; i += 3) {
      if (pose) applyBlend(blendMatrix(pose, j, i / 3, m), acc, i - c0);
      const dx = acc[i - c0] - bake.positions[core + i];
      const dy = acc[i - c0 + 1] - bake.positions[core + i + 1];
      const dz = acc[i - c0 + 2] - bake.positions[core + i + 2];
      const e2 = dx * dx + dy * dy + dz * dz;
      sum += e2;
      if (e2 > max) max = e2;
    }
  });
  return { rms: Math.sqrt(sum / (bake.vertexCount * bake.frameCount)), max: Math.sqrt(max) };
}

/** Angle between the normals a player shows (rest + Σ w × decoded deltas, normalised) and the bake's, degrees. */
function measureNormals(bake: Bake, layout: TargetLayout, tick: (fraction: number) => void): AngleError {
  const n3 = bake.vertexCount * 3;
  const targets = layout.withNormals ? layout.targets.map((t) => t.decodedNormals ?? new Float32Array(n3)) : [];
  let sum = 0;
  let max = 0;
  playBlocks(bake, layout.restNormals, targets, layout.weights, tick, (acc, c0, c1, j) => {
    const core = j * n3;
    for (let i = c0; i < c1; i += 3) {
      const [x, y, z] = [acc[i - c0], acc[i - c0 + 1], acc[i - c0 + 2]];
      const [u, v, w] = [bake.normals[core + i], bake.normals[core + i + 1], bake.normals[core + i + 2]];
      // atan2(|a × b|, a · b): accurate at small angles, where acos of the dot product is not.
      const angle = Math.atan2(Math.hypot(y * w - z * v, z * u - x * w, x * v - y * u), x * u + y * v + z * w);
      sum += angle * angle;
      if (angle > max) max = angle;
    }
  });
  const degrees = 180 / Math.PI;
  return { rms: Math.sqrt(sum / (bake.vertexCount * bake.frameCount)) * degrees, max: max * degrees };
}

/**
 * Plays the targets as a player does (rest + Σ w × target) one block of vertices at a time, every
 * frame of a block before the next block, so the block's accumulator and targets stay in cache;
 * `visit` reads the played values of components c0..c1 of frame j from `acc` (index i − c0).
 * With no targets the rest values are played.
 */
function playBlocks(
  bake: Bake,
  rest: Float32Array,
  targets: Float32Array[],
  weights: Float32Array,
  tick: (fraction: number) => void,
  visit: (acc: Float64Array, c0: number, c1: number, frame: number) => void,
): void {
  const n3 = bake.vertexCount * 3;
  const T = targets.length;
  const stride = weights.length / bake.frameCount;
  const acc = new Float64Array(BLOCK);
  for (let c0 = 0; c0 < n3; c0 += BLOCK) {
    if (c0 % (BLOCK * 8) === 0) tick(c0 / n3);
    const c1 = Math.min(n3, c0 + BLOCK);
    for (let j = 0; j < bake.frameCount; j++) {
      for (let i = c0; i < c1; i++) acc[i - c0] = rest[i];
      if (T > 0) blend(acc, targets, weights, j * stride, T, c0, c1);
      visit(acc, c0, c1, j);
    }
  }
}

/** acc[i − c0] += Σ_t weights[row + t] × targets[t][i] for i in c0..c1. */
function blend(acc: Float64Array, targets: Float32Array[], weights: Float32Array, row: number, T: number, c0: number, c1: number): void {
  let t = 0;
  // Four targets per pass: the accumulator is loaded and stored once for four multiply-adds.
  for (; t + 3 < T; t += 4) {
    const [w0, w1, w2, w3] = [weights[row + t], weights[row + t + 1], weights[row + t + 2], weights[row + t + 3]];
    const [t0, t1, t2, t3] = [targets[t], targets[t + 1], targets[t + 2], targets[t + 3]];
    for (let i = c0; i < c1; i++) acc[i - c0] += w0 * t0[i] + w1 * t1[i] + w2 * t2[i] + w3 * t3[i];
  }
  for (; t < T; t++) {
    const w = weights[row + t];
    const target = targets[t];
    for (let i = c0; i < c1; i++) acc[i - c0] += w * target[i];
  }
}

function maxAbs(a: ArrayLike<number>): number {
  let m = 0;
  for (let i = 0; i < a.length; i++) m = Math.max(m, Math.abs(a[i]));
  return m;
}

function mm(metres: number): string {
  return (metres * 1000).toPrecision(3);
}
