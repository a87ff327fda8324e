/**
 * Shared types of the export library. The library never talks to the wasm module directly: it reads
 * frames from a {@link FrameSource}, which the core's `Billow` class satisfies, so the same code runs
 * in the app, in the export worker, in the bake CLI and in tests.
 */

/** What the exporter needs from the core (a subset of `Billow` in web/src/core/billow.ts). */
export interface FrameSource {
  readonly vertexCount: number;
  readonly triangleCount: number;
  /** Go to a frame (>= 0) and evaluate it. */
  seek(frame: number): void;
  /** Advance one frame and evaluate it. */
  step(): void;
  /** View of the deformed positions (3n floats); valid only until the next call into the source. */
  positions(): Float32Array;
  /** View of the deformed normals (3n floats); same rule. */
  normals(): Float32Array;
  /** View of the signed offsets along the template normal (n floats, metres); same rule. */
  offsets(): Float32Array;
  restPositions(): Float32Array;
  restNormals(): Float32Array;
  uvs(): Float32Array;
  indices(): Uint32Array;
  /** Avatar body proxy, stride 7: ax, ay, az, bx, by, bz, radius. */
  bodyCapsules(): Float32Array;
}

/**
 * A baked frame range: everything an encoder needs, copied out of the core. Frame j of the bake is
 * core frame `startFrame + j`; its time is `j / fps` seconds.
 */
export interface Bake {
  vertexCount: number;
  frameCount: number;
  startFrame: number;
  fps: number;
  /** Whether the animation is marked as looping; encoders then close the loop (see docs/export.md). */
  loop: boolean;
  restPositions: Float32Array;
  restNormals: Float32Array;
  uvs: Float32Array;
  indices: Uint32Array;
  bodyCapsules: Float32Array;
  /** frameCount × 3n deformed positions, frame-major. */
  positions: Float32Array;
  /** frameCount × 3n deformed normals, frame-major. */
  normals: Float32Array;
  /** frameCount × n offsets along the template normal, frame-major. */
  offsets: Float32Array;
  /** The recipe, stored in glTF extras so a file can be traced back to its parameters. */
  params?: unknown;
}

/** The export formats. */
export type ExportFormat = 'glb' | 'compact' | 'pc2';

/** Progress of a long operation: `done` of `total` units in the named phase. */
export interface ExportProgress {
  phase: 'bake' | 'factor' | 'encode';
  done: number;
  total: number;
}

/** Called with progress; may be called often, so keep it cheap. */
export type ProgressCallback = (progress: ExportProgress) => void;

/** Error of a reconstruction against the core's frames, in metres. */
export interface ExportError {
  /** Root mean square over all vertices and frames of the position error. */
  rms: number;
  /** Largest position error of any vertex at any frame. */
  max: number;
  /** The RMS bound the export was asked to meet (compact only). */
  bound?: number;
}

/** One file an export produces. */
export interface ExportFile {
  /** Suggested file name, e.g. `billow.glb`; the PC2 export also yields `billow.obj`. */
  name: string;
  mimeType: string;
  bytes: Uint8Array;
}

/** What an export wrote, for the CLI's report and the dialog. */
export interface ExportResult {
  format: ExportFormat;
  files: ExportFile[];
  vertexCount: number;
  frameCount: number;
  fps: number;
  loop: boolean;
  /** Morph targets in the glb (frames for exact; K basis shapes + 1 bias target for compact). */
  morphTargets?: number;
  /** Compact only: basis shapes K the factorisation kept. */
  components?: number;
  /** Whether morph targets are stored as 16-bit integers (KHR_mesh_quantization). */
  quantized?: boolean;
  error: ExportError;
  /** Total bytes of all files. */
  byteLength: number;
}

/** Thrown when an export is cancelled through its AbortSignal. */
export class ExportCancelledError extends Error {
  constructor() {
    super('export cancelled');
    this.name = 'ExportCancelledError';
  }
}

/** Thrown for input an export cannot use (zero frames, a bad range, ...); the message is for users. */
export class ExportInputError extends Error {
  constructor(message: string) {
    super(message);
    this.name = 'ExportInputError';
  }
}
