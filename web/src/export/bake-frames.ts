import { assignDefaults } from './assign-defaults.js';
import { ExportCancelledError, ExportInputError } from './types.js';
import { toSourceSpace } from './source-space.js';
import type { Bake, CapeSource, FrameSource, ProgressCallback } from './types.js';

/** Options of {@link bakeFrames}. */
interface BakeFramesOptions {
  /** First core frame to bake (>= 0). */
  startFrame: number;
  /** Number of frames to bake (>= 1). */
  frameCount: number;
  /** Playback rate of the exported animation, frames per second. */
  fps: number;
  /** Mark the export as looping (encoders close the loop: frame F equals frame 0). */
  loop: boolean;
  /**
   * Seek to startFrame first (default). False continues from the source's current frame with a
   * step, so a long bake can be split into chunks without seeking (which may replay from frame 0).
   */
  seek: boolean;
  /** The recipe, copied into glTF extras. */
  params?: unknown;
  /** The user's file the cape came from: the bake is moved into its node's space. */
  source?: CapeSource;
  onProgress?: ProgressCallback;
  /** Aborting it stops the bake with an {@link ExportCancelledError}. */
  signal?: AbortSignal;
}

const BAKE_FRAMES_DEFAULTS: Required<Omit<BakeFramesOptions, 'params' | 'source' | 'onProgress' | 'signal'>> = {
  startFrame: 0,
  frameCount: 240,
  fps: 30,
  loop: false,
  seek: true,
};

/** Largest bake we accept: frames × vertices (about 1.2 GB of float buffers at the limit). */
const MAX_SAMPLES = 100_000_000;

/**
 * Evaluates a frame range of the core and copies positions, normals and offsets out of wasm memory
 * (the views are only valid until the next call, so each frame is copied right away).
 */
export function bakeFrames(source: FrameSource, options: Partial<BakeFramesOptions> = {}): Bake {
  const o = assignDefaults(BAKE_FRAMES_DEFAULTS, options);
  checkBakeOptions(o, source.vertexCount);
  const n = source.vertexCount;
  const F = o.frameCount;
  const positions = new Float32Array(F * 3 * n);
  const normals = new Float32Array(F * 3 * n);
  const offsets = new Float32Array(F * n);
  // Report about 100 times per bake whatever its length.
  const every = Math.max(1, Math.floor(F / 100));
  if (o.seek) source.seek(o.startFrame);
  for (let j = 0; j < F; j++) {
    if (o.signal?.aborted) throw new ExportCancelledError();
    if (j > 0 || !o.seek) source.step();
    positions.set(source.positions(), j * 3 * n);
    normals.set(source.normals(), j * 3 * n);
    offsets.set(source.offsets(), j * n);
    if (o.onProgress && (j % every === 0 || j === F - 1)) o.onProgress({ phase: 'bake', done: j + 1, total: F });
  }
  return toSourceSpace({
    vertexCount: n,
    frameCount: F,
    startFrame: o.startFrame,
    fps: o.fps,
    loop: o.loop,
    restPositions: source.restPositions(),
    restNormals: source.restNormals(),
    uvs: source.uvs(),
    indices: source.indices(),
    bodyCapsules: source.bodyCapsules(),
    positions,
    normals,
    offsets,
    params: o.params,
    source: o.source,
  });
}

function checkBakeOptions(o: Omit<BakeFramesOptions, 'onProgress' | 'signal' | 'seek' | 'source'>, n: number): void {
  if (!Number.isInteger(o.frameCount) || o.frameCount < 1) {
    throw new ExportInputError(`frames must be a whole number of at least 1 (got ${o.frameCount})`);
  }
  if (!Number.isInteger(o.startFrame) || o.startFrame < 0) {
    throw new ExportInputError(`start frame must be a whole number of at least 0 (got ${o.startFrame})`);
  }
  if (!Number.isFinite(o.fps) || o.fps <= 0 || o.fps > 1000) {
    throw new ExportInputError(`fps must be a number above 0 and at most 1000 (got ${o.fps})`);
  }
  if (o.frameCount * n > MAX_SAMPLES) {
    throw new ExportInputError(
      `${o.frameCount} frames of ${n} vertices is too large to export at once (limit ${MAX_SAMPLES} vertex-frames)`,
    );
  }
}
