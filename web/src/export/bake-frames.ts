import { assignDefaults } from './assign-defaults.js';
import { frameRangeProblem, vertexFrameProblem } from './export-limits.js';
import { ExportCancelledError, ExportInputError } from './types.js';
import { checkPose, LOCAL_STRIDE, readRigAtRest } from './bake-rig.js';
import { toSourceSpace } from './source-space.js';
import type { Bake, BakeRig, CapeSource, FrameSource, ProgressCallback } from './types.js';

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

/**
 * Evaluates a frame range of the core and copies positions, normals and offsets out of wasm memory
 * (the views are only valid until the next call, so each frame is copied right away) into arrays
 * allocated once, at their final size, after the range has been checked against the export caps.
 */
export function bakeFrames(source: FrameSource, options: Partial<BakeFramesOptions> = {}): Bake {
  const run = bakeSteps(source, options);
  for (let step = run.next(); ; step = run.next()) if (step.done) return step.value;
}

/** Options of {@link bakeFramesInChunks}: those of {@link bakeFrames} and how often it yields. */
interface BakeFramesInChunksOptions extends BakeFramesOptions {
  /** Frames between two yields to the event loop (where a cancel or a signal handler gets through). */
  chunkFrames: number;
  /** Waits once between chunks; the default lets timers, messages and I/O run (setTimeout 0). */
  pause: () => Promise<void>;
}

/**
 * {@link bakeFrames} yielding to the event loop every `chunkFrames` frames, so that a worker's
 * cancel message or a command's SIGINT is handled while it bakes; the same single allocation.
 */
export async function bakeFramesInChunks(source: FrameSource, options: Partial<BakeFramesInChunksOptions> = {}): Promise<Bake> {
  const chunkFrames = options.chunkFrames ?? 16;
  const pause = options.pause ?? (() => new Promise<void>((resolve) => setTimeout(resolve, 0)));
  const run = bakeSteps(source, options, chunkFrames);
  for (let step = run.next(); ; step = run.next()) {
    if (step.done) return step.value;
    await pause();
  }
}

/** The bake, yielding (nothing) after every `chunkFrames` frames; returns the bake. */
function* bakeSteps(source: FrameSource, options: Partial<BakeFramesOptions>, chunkFrames = Infinity): Generator<void, Bake> {
  const o = assignDefaults(BAKE_FRAMES_DEFAULTS, options);
  checkBakeOptions(o, source.vertexCount);
  const n = source.vertexCount;
  const F = o.frameCount;
  const positions = new Float32Array(F * 3 * n);
  const normals = new Float32Array(F * 3 * n);
  const offsets = new Float32Array(F * n);
  // Report about 100 times per bake whatever its length.
  const every = Math.max(1, Math.floor(F / 100));
  let bodyCapsules = source.bodyCapsules();
  let capsuleCount = Math.floor(bodyCapsules.length / 7);
  let rig: BakeRig | undefined;
  if (o.seek) source.seek(o.startFrame);
  for (let j = 0; j < F; j++) {
    if (j > 0 && j % chunkFrames === 0) yield;
    if (o.signal?.aborted) throw new ExportCancelledError();
    if (j > 0 || !o.seek) source.step();
    positions.set(source.positions(), j * 3 * n);
    normals.set(source.normals(), j * 3 * n);
    offsets.set(source.offsets(), j * n);
    // The character's pose: the rig is read at the first frame (a scene plays a clip throughout or never).
    if (j === 0) {
      // An imported avatar's rig poses capsules fitted to its joints, which bodyCapsules() (the
      // mannequin's) does not list: the posed ones rule, and the bake has no standing body (an
      // imported avatar is never written: it is in the user's own scene).
      const posed = Math.floor((source.posedCapsules?.().length ?? 0) / 7);
      if (posed > 0 && posed !== capsuleCount) {
        capsuleCount = posed;
        bodyCapsules = new Float32Array(0);
      }
      rig = withPoses(readRigAtRest(source, n, capsuleCount), F, capsuleCount);
    }
    if (rig) recordPose(rig, source, j, capsuleCount);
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
    bodyCapsules,
    ...(rig ? { rig } : {}),
    positions,
    normals,
    offsets,
    params: o.params,
    source: o.source,
  });
}

/** The rig with room for every frame's pose, or undefined while the character stands. */
function withPoses(rig: ReturnType<typeof readRigAtRest>, frameCount: number, capsuleCount: number): BakeRig | undefined {
  if (!rig) return undefined;
  return {
    ...rig,
    jointLocals: new Float64Array(frameCount * LOCAL_STRIDE * rig.joints.length),
    posedCapsules: new Float32Array(frameCount * 7 * capsuleCount),
  };
}

/** Copies frame j's pose out of the source, checked against the rig. */
function recordPose(rig: BakeRig, source: FrameSource, j: number, capsuleCount: number): void {
  const locals = source.jointLocals?.() ?? new Float64Array(0);
  const posed = source.posedCapsules?.() ?? new Float32Array(0);
  checkPose(rig, locals, posed, capsuleCount, j);
  rig.jointLocals.set(locals, j * locals.length);
  rig.posedCapsules.set(posed, j * posed.length);
}

function checkBakeOptions(o: Omit<BakeFramesOptions, 'onProgress' | 'signal' | 'seek' | 'source'>, n: number): void {
  const range = frameRangeProblem(o);
  if (range !== undefined) throw new ExportInputError(range);
  // The bake's own arrays; the file's bytes are checked by exportAnimation, which knows the format.
  const size = vertexFrameProblem(n, o.frameCount);
  if (size !== undefined) throw new ExportInputError(size);
}
