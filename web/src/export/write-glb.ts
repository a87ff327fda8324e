import { assignDefaults } from './assign-defaults.js';
import type { TypedArray } from '@gltf-transform/core';
import { KHRMeshQuantization } from '@gltf-transform/extensions';
import { addPoseChannels } from './add-rig.js';
import { addWeightsAnimation } from './add-weights-animation.js';
import { morphFrames, skinFrame } from './cape-skin.js';
import { createCapeDocument } from './create-cape-document.js';
import { encodeGlb } from './encode-glb.js';
import { measureError } from './measure-error.js';
import { dequantizeSnorm, quantizeSnorm } from './quantize-snorm.js';
import { ExportCancelledError, ExportInputError } from './types.js';
import type { Bake, ExportError, ProgressCallback } from './types.js';

/** Options of {@link writeGlb}. */
interface WriteGlbOptions {
  /** Include the avatar as a static mesh. */
  avatar: boolean;
  /**
   * Store morph targets as normalized integers (KHR_mesh_quantization): position deltas in 16 bits
   * (error at most 1/65534 m per coordinate, 2.6e-5 m per vertex), normal deltas in 8 bits (as
   * gltfpack does; a fraction of a degree). Half the size of floats: a 16-bit VEC3 is padded to 8
   * bytes (glTF aligns vertex attributes to 4), an 8-bit VEC3 to 4. Falls back to floats for any
   * target whose deltas leave [-1, 1].
   */
  quantize: boolean;
  /** Add NORMAL morph targets so shading follows the waves (players otherwise keep the rest normals). */
  normals: boolean;
  onProgress?: ProgressCallback;
  signal?: AbortSignal;
}

const WRITE_GLB_DEFAULTS: WriteGlbOptions = { avatar: false, quantize: true, normals: true };

/**
 * Most morph targets a glb export writes on one mesh. three.js (WebGL2) keeps one texture layer per
 * target and loops over all of them per vertex, and meshes with more than 241 targets vanish on
 * several Android GPUs; Filament stops at 256 (the array layers GLES 3.0 guarantees). 240 stays
 * under both (docs/export.md has the table of engines).
 */
export const MORPH_TARGET_LIMIT = 240;

/** A glb and what it holds. */
export interface GlbOutput {
  bytes: Uint8Array;
  morphTargets: number;
  quantized: boolean;
  error: ExportError;
}

/**
 * The exact glb: one morph target per baked frame (target j = frame j − rest) and one LINEAR weights
 * animation whose key j is 1 on target j and 0 elsewhere, so playback between keys blends the two
 * neighbouring frames. With `bake.loop` a closing key at time F / fps shows frame 0 again. A bake
 * that rides a clip skins the cape to the rig, its targets in bind space (cape-skin.ts), and the
 * same animation poses the joints; the error is measured on the skinned cape.
 */
export async function writeGlb(bake: Bake, options: Partial<WriteGlbOptions> = {}): Promise<GlbOutput> {
  const o = assignDefaults(WRITE_GLB_DEFAULTS, options);
  if (bake.frameCount > MORPH_TARGET_LIMIT) throw new ExportInputError(morphTargetLimitMessage(bake.frameCount));
  const { document, cape, mesh, primitive, joints } = createCapeDocument(bake, { avatar: o.avatar, format: 'glb', skin: true });
  const buffer = document.getRoot().listBuffers()[0];
  const n3 = bake.vertexCount * 3;
  const F = bake.frameCount;
  const morph = morphFrames(bake);
  const delta = new Float32Array(n3);
  let quantized = false;
  const names: string[] = [];
  for (let j = 0; j < F; j++) {
    if (o.signal?.aborted) throw new ExportCancelledError();
    const target = document.createPrimitiveTarget(`frame_${j}`);
    const pos = morph.positions.subarray(j * n3, (j + 1) * n3);
    for (let i = 0; i < n3; i++) delta[i] = pos[i] - bake.restPositions[i];
    target.setAttribute('POSITION', deltaAccessor(delta, o.quantize, 16));
    if (o.normals) {
      const nrm = morph.normals.subarray(j * n3, (j + 1) * n3);
      const nd = new Float32Array(n3);
      for (let i = 0; i < n3; i++) nd[i] = nrm[i] - bake.restNormals[i];
      target.setAttribute('NORMAL', deltaAccessor(nd, o.quantize, 8));
    }
    primitive.addTarget(target);
    names.push(`frame_${String(bake.startFrame + j).padStart(4, '0')}`);
    o.onProgress?.({ phase: 'encode', done: j + 1, total: F + 1 });
  }

  function deltaAccessor(values: Float32Array, wantQuantized: boolean, bits: 8 | 16) {
    const accessor = document.createAccessor().setBuffer(buffer).setType('VEC3');
    let fits = wantQuantized;
    for (let i = 0; fits && i < values.length; i++) fits = Math.abs(values[i]) <= 1;
    if (fits) {
      const q = quantizeSnorm(values, bits);
      accessor.setArray(q as TypedArray).setNormalized(true);
      quantized = true;
      return accessor;
    }
    return accessor.setArray(Float32Array.from(values));
  }

  if (quantized) document.createExtension(KHRMeshQuantization).setRequired(true);
  mesh.setWeights(new Array<number>(F).fill(0)).setExtras({ targetNames: names });

  const keys = bake.loop ? F + 1 : F;
  // 0/1 weights are exact as UNSIGNED_BYTE normalized: 4× smaller than floats at no cost.
  const weights = new Uint8Array(keys * F);
  for (let i = 0; i < keys; i++) weights[i * F + (i % F)] = 255;
  const { animation, input } = addWeightsAnimation(document, cape, weights, F, { fps: bake.fps, loop: bake.loop });
  if (bake.rig && joints) addPoseChannels(document, animation, input, joints, bake.rig, F);

  const error = measureError(bake, (j, out) => {
    const accessor = primitive.listTargets()[j].getAttribute('POSITION')!;
    const array = accessor.getArray()!;
    const normalized = accessor.getNormalized();
    for (let i = 0; i < n3; i++) {
      out[i] = bake.restPositions[i] + (normalized ? dequantizeSnorm(array[i], 16) : array[i]);
    }
    if (morph.pose) skinFrame(morph.pose, j, out);
  });
  const bytes = await encodeGlb(document);
  o.onProgress?.({ phase: 'encode', done: F + 1, total: F + 1 });
  return { bytes, morphTargets: F, quantized, error };
}

/** Why an exact glb of `frames` frames is refused, and what to use instead (`alternatives`, in the caller's words: the bake command's flags, the dialog's format names). */
export function morphTargetLimitMessage(frames: number, alternatives = '--format compact or --format vat'): string {
  return (
    `an exact glb has one morph target per frame: ${frames} frames would be ${frames} morph targets, over the limit of ` +
    `${MORPH_TARGET_LIMIT} (three.js on mobile GPUs and Filament stop near 256): use ${alternatives}, ` +
    `or export at most ${MORPH_TARGET_LIMIT} frames`
  );
}
