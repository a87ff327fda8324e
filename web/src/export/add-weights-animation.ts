import { assignDefaults } from './assign-defaults.js';
import type { Accessor, Animation, Document, Node, TypedArray } from '@gltf-transform/core';

/** Options of {@link addWeightsAnimation}. */
interface AddWeightsAnimationOptions {
  /** Keyframes per second. */
  fps: number;
  /** Recorded in the animation's extras (`extras.loop`), for players that decide how to repeat. */
  loop: boolean;
  name: string;
}

const ADD_WEIGHTS_ANIMATION_DEFAULTS: AddWeightsAnimationOptions = { fps: 30, loop: false, name: 'Billow' };

/**
 * Adds one LINEAR `weights` animation on `node`: key i at time i / fps holds the `targetCount` weights
 * `weights[i * targetCount ...]`. LINEAR means a player blends neighbouring keys between frames.
 * `weights` may be a Uint8Array (UNSIGNED_BYTE normalized, exact for 0/1 weights), a Uint16Array
 * (UNSIGNED_SHORT normalized: steps of 1/65535) or floats; glTF allows all three for weights.
 * Returns the animation and its key times, for further channels on the same keys (a rig's pose).
 */
export function addWeightsAnimation(
  document: Document,
  node: Node,
  weights: Float32Array | Uint16Array | Uint8Array,
  targetCount: number,
  options: Partial<AddWeightsAnimationOptions> = {},
): { animation: Animation; input: Accessor } {
  const o = assignDefaults(ADD_WEIGHTS_ANIMATION_DEFAULTS, options);
  const buffer = document.getRoot().listBuffers()[0];
  const keys = weights.length / targetCount;
  const times = new Float32Array(keys);
  for (let i = 0; i < keys; i++) times[i] = i / o.fps;
  const input = document.createAccessor().setBuffer(buffer).setType('SCALAR').setArray(times);
  const output = document
    .createAccessor()
    .setBuffer(buffer)
    .setType('SCALAR')
    .setArray(weights as TypedArray)
    .setNormalized(!(weights instanceof Float32Array));
  const sampler = document.createAnimationSampler().setInput(input).setOutput(output).setInterpolation('LINEAR');
  const channel = document.createAnimationChannel().setTargetNode(node).setTargetPath('weights').setSampler(sampler);
  const animation = document.createAnimation(o.name).addSampler(sampler).addChannel(channel).setExtras({ loop: o.loop, fps: o.fps });
  return { animation, input };
}
