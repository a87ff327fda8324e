/**
 * Shared types of the export library. The library never talks to the wasm module directly: it reads
 * frames from a {@link FrameSource}, which the core's `Billow` class satisfies, so the same code runs
 * in the app, in the export worker, in the bake CLI and in tests.
 */

import type { RigInfo, RigJoint } from '../core/billow.js';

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
  /** The rig the cape rides, when the body has a skeleton (Billow's `rig()`). */
  rig?(): RigDescription | undefined;
  /** The cape's skin on the rig: four joints a vertex (empty without a rig). */
  capeSkinJoints?(): Uint16Array;
  /** The cape's skin on the rig: four weights a vertex summing to 1 (empty without a rig). */
  capeSkinWeights?(): Float32Array;
  /** While a clip plays: every joint's local transform at the frame shown, 10 a joint (t xyz, r xyzw, s xyz); else empty. */
  jointLocals?(): Float64Array;
  /** While a clip plays: the body capsules moved by the pose (stride 7); else empty. */
  posedCapsules?(): Float32Array;
}

/** A joint of a rig at rest (glTF's TRS), as the core describes it. */
export type RigJointDescription = RigJoint;
/** A rig as the core describes it: joints at rest, their inverse bind matrices, the joint of each body capsule. */
export type RigDescription = RigInfo;

/**
 * The character's motion under a baked cape that rides a clip: the rig, the cape's skin on it, and
 * per baked frame the joints' locals and the posed body. The bake's positions are the core's (in
 * the avatar's space, moved by the pose); the glb exports skin the cape to this rig.
 */
export interface BakeRig {
  joints: RigJointDescription[];
  /** 16 per joint, column-major: the inverse of each joint's global matrix at rest. */
  inverseBinds: Float64Array;
  /** The joint each body capsule is bound to, rigidly. */
  capsuleJoints: Uint16Array;
  /** Four joints a vertex. */
  skinJoints: Uint16Array;
  /** Four weights a vertex, summing to 1. */
  skinWeights: Float32Array;
  /** frameCount × 10 per joint: translation xyz, rotation xyzw, scale xyz, frame-major. */
  jointLocals: Float64Array;
  /** frameCount × the body capsules (stride 7) moved by the pose, frame-major. */
  posedCapsules: Float32Array;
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
  /** The rig and its pose at every frame, when the scene plays a clip; absent while the character stands. */
  rig?: BakeRig;
  /** frameCount × 3n deformed positions, frame-major. */
  positions: Float32Array;
  /** frameCount × 3n deformed normals, frame-major. */
  normals: Float32Array;
  /** frameCount × n offsets along the template normal, frame-major. */
  offsets: Float32Array;
  /** The recipe, stored in glTF extras so a file can be traced back to its parameters. */
  params?: unknown;
  /**
   * The displacement of each vertex per metre of offset (3n): the rest normals unless the bake was
   * moved into a node's space ({@link toSourceSpace}), where a transform may scale them. The compact
   * glb's basis shapes run along it.
   */
  offsetDirections?: Float32Array;
  /**
   * The user's file the cape came from; absent for Billow's own cape. A bake with a source is in
   * the node's space, with the file's texture coordinates (bakeFrames moves it there).
   */
  source?: CapeSource;
}

/**
 * What an export needs of the user's own cape to write it back in the file's terms, so the exported
 * cape replaces the original in the user's scene: the node's name, transform and material, the file's
 * texture coordinates and its vertex order.
 */
export interface CapeSource {
  /** The node's (or mesh's) name in the file. */
  name: string;
  /** Column-major 4×4 world matrix of the node: the core works in world space, exports in the node's. */
  worldMatrix: number[];
  /** TEXCOORD_0 as a glTF file stores it (v down), 2 per core vertex. */
  textureUvs: Float32Array;
  /** Per core vertex, its index in the file's vertex list (an OBJ's `v` lines). */
  sourceVertex: Uint32Array;
  /** Vertices in the file's list; equal to the core's count (and sourceVertex the identity) for glTF. */
  sourceVertexCount: number;
  /**
   * The file's own positions in the node's space (3 per file vertex), for file vertices no triangle
   * uses (an OBJ may list some); null when every file vertex is used.
   */
  filePositions: Float32Array | null;
  /** The cape's material as the file has it, or null for Billow's cape material. */
  material: MaterialSnapshot | null;
  /**
   * The file's triangles (over the core's vertices, which are in the file's order), written in
   * place of the core's: the core turns a UV-mirrored island's triangles, or all of them with
   * normals that pointed into the avatar, round to its own convention. Absent: the core's.
   */
  indices?: Uint32Array;
  /** Whether the core turned the file's normals round (they pointed into the avatar): exports turn them back. */
  normalsFlipped?: boolean;
}

/** A glTF metallic-roughness material, copied out of the user's file with its textures. */
export interface MaterialSnapshot {
  name: string;
  baseColorFactor: [number, number, number, number];
  metallicFactor: number;
  roughnessFactor: number;
  emissiveFactor: [number, number, number];
  alphaMode: 'OPAQUE' | 'MASK' | 'BLEND';
  alphaCutoff: number;
  doubleSided: boolean;
  /** Textures by slot: baseColor, metallicRoughness, normal, occlusion, emissive. */
  textures: Partial<Record<MaterialTextureSlot, TextureSnapshot>>;
}

export type MaterialTextureSlot = 'baseColor' | 'metallicRoughness' | 'normal' | 'occlusion' | 'emissive';

/** One texture of a {@link MaterialSnapshot}: its image bytes and how the material samples it. */
export interface TextureSnapshot {
  image: Uint8Array;
  mimeType: string;
  name: string;
  texCoord: number;
  magFilter: number | null;
  minFilter: number | null;
  wrapS: number;
  wrapT: number;
}

/** The export formats. */
export type ExportFormat = 'glb' | 'compact' | 'pc2' | 'usd' | 'vat';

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

/** Angle between the normals a player shows and the core's, in degrees. */
export interface AngleError {
  /** Root mean square over all vertices and frames. */
  rms: number;
  /** Largest angle of any vertex at any frame. */
  max: number;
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
  /** Compact only: the normals' angle error (without normal targets, that of the rest normals). */
  normalError?: AngleError;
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
