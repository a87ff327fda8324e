// How large an export may be: one cap on the frames baked (vertices × frames, what the bake holds
// in memory) and one on the bytes written (what the file holds), checked before anything is
// allocated by every path that starts an export — the dialog, exportAnimation (the worker and the
// bake command run it) and bakeFrames — with the same message, so they refuse the same requests.
import { estimateExportSize } from './estimate-export-size.js';
import type { EstimateExportSizeOptions } from './estimate-export-size.js';
import { ExportInputError } from './types.js';

/**
 * Most vertex-frames one export bakes: each holds 7 float32 values (position, normal, offset), so
 * the bake stays within 560 MB, which a browser tab can allocate beside the app (e.g. 100,000
 * vertices × 200 frames, or the default cape's 6,000 vertices × 3,333 frames).
 */
export const MAX_EXPORT_VERTEX_FRAMES = 20_000_000;

/** Most bytes one export writes (all its files): 1 GiB, a download a browser can hold as one Blob. */
export const MAX_EXPORT_BYTES = 2 ** 30;

/** What an export's size depends on (see {@link estimateExportSize}). */
export type ExportSizeRequest = EstimateExportSizeOptions;

/** Why a bake of `frames` frames of `n` vertices is refused (for people), or undefined. */
export function vertexFrameProblem(n: number, frames: number): string | undefined {
  const vertexFrames = n * frames;
  if (vertexFrames <= MAX_EXPORT_VERTEX_FRAMES) return undefined;
  return (
    `${frames} frames of ${n} vertices is ${vertexFrames} vertex-frames, more than the ${MAX_EXPORT_VERTEX_FRAMES} one export ` +
    `may bake; export at most ${Math.max(1, Math.floor(MAX_EXPORT_VERTEX_FRAMES / Math.max(1, n)))} frames, or lower the resolution`
  );
}

/** Why an export of this size is refused (for people), or undefined when it is within the caps. */
export function exportLimitProblem(request: ExportSizeRequest): string | undefined {
  const frames = vertexFrameProblem(request.vertexCount, request.frameCount);
  if (frames !== undefined) return frames;
  const { bytes } = estimateExportSize(request);
  if (bytes > MAX_EXPORT_BYTES) {
    return (
      `the ${request.format} export would be about ${mib(bytes)} MiB, more than the ${mib(MAX_EXPORT_BYTES)} MiB one export ` +
      `may write; export fewer frames, lower the resolution${request.format === 'glb' ? ', or use the compact format' : ''}`
    );
  }
  return undefined;
}

/** Throws an {@link ExportInputError} with {@link exportLimitProblem}'s message when there is one. */
export function checkExportLimits(request: ExportSizeRequest): void {
  const problem = exportLimitProblem(request);
  if (problem !== undefined) throw new ExportInputError(problem);
}

function mib(bytes: number): string {
  return (bytes / 2 ** 20).toFixed(0);
}

/** Lowest and highest playback rate of an export, frames per second. */
export const MIN_EXPORT_FPS = 1;
export const MAX_EXPORT_FPS = 1000;
/**
 * Most frames one export holds: glTF stores key times as float32, whose spacing near the last key
 * (frames / fps seconds) stays below an eighth of a frame up to 2^20 frames, so the keys remain
 * strictly increasing at any fps.
 */
export const MAX_EXPORT_FRAMES = 2 ** 20;
/** The last core frame an export may reach (start + frames − 1): frame numbers stay exact int32 values. */
export const MAX_EXPORT_FRAME_INDEX = 2 ** 31 - 2;

/** What is wrong with a frame range and rate (for people), or undefined. */
export function frameRangeProblem(range: { startFrame: number; frameCount: number; fps: number }): string | undefined {
  const { startFrame, frameCount, fps } = range;
  if (!Number.isInteger(frameCount) || frameCount < 1 || frameCount > MAX_EXPORT_FRAMES) {
    return `frames must be a whole number from 1 to ${MAX_EXPORT_FRAMES} (got ${frameCount})`;
  }
  if (!Number.isInteger(startFrame) || startFrame < 0) return `start frame must be a whole number of at least 0 (got ${startFrame})`;
  if (startFrame + frameCount - 1 > MAX_EXPORT_FRAME_INDEX) {
    return `start frame + frames must be at most ${MAX_EXPORT_FRAME_INDEX + 1} (got ${startFrame} + ${frameCount})`;
  }
  if (!Number.isFinite(fps) || fps < MIN_EXPORT_FPS || fps > MAX_EXPORT_FPS) {
    return `fps must be a number from ${MIN_EXPORT_FPS} to ${MAX_EXPORT_FPS} (got ${fps})`;
  }
  return undefined;
}
