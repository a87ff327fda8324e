import { assignDefaults } from './assign-defaults.js';
import { bakeFramesInChunks } from './bake-frames.js';
import { checkExportLimits } from './export-limits.js';
import { loopsByDefault, recipeTiming } from './recipe-timing.js';
import { writeCompactGlb } from './write-compact-glb.js';
import { MORPH_TARGET_LIMIT, morphTargetLimitMessage, writeGlb } from './write-glb.js';
import { writeObj } from './write-obj.js';
import { writePc2 } from './write-pc2.js';
import { writeUsd } from './write-usd.js';
import { vatLayout, writeVat } from './write-vat.js';
import { sourceScale } from './source-space.js';
import { ExportInputError } from './types.js';
import type { Bake, CapeSource, ExportFile, ExportFormat, ExportResult, FrameSource, ProgressCallback } from './types.js';

/** Options of {@link exportAnimation} and {@link encodeBake}. */
export interface ExportAnimationOptions {
  format: ExportFormat;
  /** First core frame. */
  startFrame: number;
  /** Frames to export (>= 1). */
  frameCount: number;
  /** Playback rate; undefined = the recipe's `frameRate`, else 30. Sets timing only: key j is core frame start + j. */
  fps?: number;
  /** Close the loop (frame F = frame 0) and mark it; undefined = on when the recipe loops (`loopFrames`) and the range is whole loops. */
  loop?: boolean;
  /** Include the avatar (the mannequin) in a glb or USD. */
  avatar: boolean;
  /** Compact only: RMS error bound as a fraction of the largest offset. */
  relativeError: number;
  /** Compact only: RMS error bound in metres (overrides relativeError). */
  absoluteError?: number;
  /** glb: store morph targets as 16-bit integers where the error allows. */
  quantize: boolean;
  /** glb: add NORMAL morph targets; USD: time-sample the normals. */
  normals: boolean;
  /** File name without extension. */
  baseName: string;
  /** The recipe, recorded in glTF extras and the OBJ header. */
  params?: Record<string, unknown>;
  /** The user's file the cape came from: the export writes it back in the file's terms. */
  source?: CapeSource;
  onProgress?: ProgressCallback;
  signal?: AbortSignal;
  /** Frames baked between two yields to the event loop (so a cancel or a signal gets through). */
  chunkFrames?: number;
}

const EXPORT_ANIMATION_DEFAULTS: ExportAnimationOptions = {
  format: 'glb',
  startFrame: 0,
  frameCount: 240,
  avatar: false,
  relativeError: 0.005,
  quantize: true,
  normals: true,
  baseName: 'billow',
};

/** The formats, for UIs and argument checks. */
export const EXPORT_FORMATS: readonly ExportFormat[] = ['glb', 'compact', 'pc2', 'usd', 'vat'];

/**
 * Bakes a frame range of `source` and encodes it in one format: the one entry point the app's worker,
 * the bake CLI and the benchmark share. The request is checked against the export caps
 * (export-limits.ts) before anything is baked; the bake yields to the event loop between chunks.
 */
export async function exportAnimation(source: FrameSource, options: Partial<ExportAnimationOptions> = {}): Promise<ExportResult> {
  const o = assignDefaults(EXPORT_ANIMATION_DEFAULTS, options);
  checkFormat(o.format);
  const loop = o.loop ?? loopsByDefault(recipeTiming(o.params), o.frameCount);
  // Before the bake allocates anything: the same caps and message as the dialog and the bake command,
  // then what the format itself cannot hold.
  checkExportLimits({
    format: o.format,
    vertexCount: source.vertexCount,
    triangleCount: source.triangleCount,
    frameCount: o.frameCount,
    loop,
    quantize: o.quantize,
    normals: o.normals,
    avatar: o.avatar,
  });
  checkRequest(source, o);
  const bake = await bakeFramesInChunks(source, {
    startFrame: o.startFrame,
    frameCount: o.frameCount,
    fps: o.fps ?? recipeTiming(o.params).fps,
    loop,
    params: o.params,
    source: o.source,
    onProgress: o.onProgress,
    signal: o.signal,
    chunkFrames: o.chunkFrames,
  });
  return encodeBake(bake, o);
}

/** Encodes an existing bake (e.g. to try another error bound without baking again). */
export async function encodeBake(bake: Bake, options: Partial<ExportAnimationOptions> = {}): Promise<ExportResult> {
  const o = assignDefaults(EXPORT_ANIMATION_DEFAULTS, options);
  checkFormat(o.format);
  const common = {
    format: o.format,
    vertexCount: bake.vertexCount,
    frameCount: bake.frameCount,
    fps: bake.fps,
    loop: bake.loop,
  };
  // A bake of the user's cape is in its node's units; errors are reported, and asked for, in metres.
  const scale = sourceScale(bake);
  const done = (files: ExportFile[], rest: Omit<ExportResult, keyof typeof common | 'files' | 'byteLength'>): ExportResult => ({
    ...common,
    ...rest,
    error: {
      rms: rest.error.rms * scale,
      max: rest.error.max * scale,
      ...(rest.error.bound !== undefined ? { bound: rest.error.bound * scale } : {}),
    },
    files,
    byteLength: files.reduce((s, f) => s + f.bytes.length, 0),
  });
  const glb = (bytes: Uint8Array): ExportFile => ({ name: `${o.baseName}.glb`, mimeType: 'model/gltf-binary', bytes });
  const glbOptions = { avatar: o.avatar, quantize: o.quantize, normals: o.normals, onProgress: o.onProgress, signal: o.signal };
  switch (o.format) {
    case 'glb': {
      const out = await writeGlb(bake, glbOptions);
      return done([glb(out.bytes)], { morphTargets: out.morphTargets, quantized: out.quantized, error: out.error });
    }
    case 'compact': {
      const out = await writeCompactGlb(bake, {
        ...glbOptions,
        relativeError: o.relativeError,
        absoluteError: o.absoluteError === undefined ? undefined : o.absoluteError / scale,
      });
      return done([glb(out.bytes)], {
        morphTargets: out.morphTargets,
        components: out.components,
        quantized: out.quantized,
        error: out.error,
        ...(out.normalError ? { normalError: out.normalError } : {}),
      });
    }
    case 'pc2': {
      const pc2 = writePc2(bake);
      const obj = writeObj(bake, {
        comments: [
          `Billow rest mesh: ${bake.source?.sourceVertexCount ?? bake.vertexCount} vertices, in the vertex order of ${o.baseName}.pc2`,
          `Point cache: ${bake.frameCount} frames at ${bake.fps} fps${bake.loop ? ', looping (last sample = first)' : ''}`,
        ],
      });
      o.onProgress?.({ phase: 'encode', done: 1, total: 1 });
      return done(
        [
          { name: `${o.baseName}.pc2`, mimeType: 'application/octet-stream', bytes: pc2 },
          { name: `${o.baseName}.obj`, mimeType: 'model/obj', bytes: obj },
        ],
        // PC2 stores the core's float32 positions unchanged.
        { error: { rms: 0, max: 0 } },
      );
    }
    case 'usd': {
      const out = writeUsd(bake, { avatar: o.avatar, normals: o.normals, onProgress: o.onProgress, signal: o.signal });
      // Written as the shortest text of each float32, so read back bit for bit.
      return done([{ name: `${o.baseName}.usda`, mimeType: 'model/vnd.usda', bytes: out.bytes }], { error: { rms: 0, max: 0 } });
    }
    case 'vat': {
      const out = await writeVat(bake, { baseName: o.baseName, onProgress: o.onProgress, signal: o.signal });
      return done(out.files, { error: out.error });
    }
  }
}

/**
 * Refuses, before anything is baked, a request the format cannot hold: an unknown format, an exact
 * glb with more frames than morph targets engines play (one target per frame), or a VAT whose
 * vertices × frames exceed the largest texture.
 */
export function checkRequest(
  source: Pick<FrameSource, 'vertexCount'>,
  options: Pick<ExportAnimationOptions, 'format' | 'frameCount'>,
): void {
  checkFormat(options.format);
  if (options.format === 'glb' && options.frameCount > MORPH_TARGET_LIMIT)
    throw new ExportInputError(morphTargetLimitMessage(options.frameCount));
  if (options.format === 'vat') vatLayout(source.vertexCount, options.frameCount);
}

function checkFormat(format: string): asserts format is ExportFormat {
  if (!EXPORT_FORMATS.includes(format as ExportFormat)) {
    throw new ExportInputError(`unknown format "${format}" (expected one of: ${EXPORT_FORMATS.join(', ')})`);
  }
}
