// The messages between the page (core-client.ts) and the core worker (core-worker.ts). The worker
// answers every request, in the order they came, with the frame it now shows; after a change of
// the scene also with the scene's state, and after a change of the mesh with the template. A seek
// (a frame request, or a parameter change re-evaluating the frame) reports its progress while it
// runs, and is answered `superseded` when the request right behind it replaces it.
import type { AvatarInfo, AvatarJoint, CapeImportReport, CapeInput, ClipInfo, CoreError, Params } from './billow';
import type { ImportedRig } from '../import/read-rig';

/** A change of the scene. */
export type SceneOp =
  | { op: 'open'; params: Params }
  | { op: 'setParams'; params: Params }
  | { op: 'setCape'; cape: CapeInput }
  | { op: 'useDefaultCape' }
  | { op: 'setAvatar'; positions: Float32Array; indices: Uint32Array; joints: AvatarJoint[] }
  /** After setAvatar: the avatar's rig (read-rig.ts) with the same mesh; answers the clips it can play. */
  | { op: 'setAvatarRig'; rig: ImportedRig; positions: Float32Array; indices: Uint32Array }
  | { op: 'clearAvatar' }
  | { op: 'avatarFitDefaultCape' }
  | { op: 'setPaint'; pins: Uint8Array; response: Float32Array };

/** Everything the worker does: a change of the scene, a frame, a reading. */
export type CoreOp =
  | SceneOp
  /** Step when `frame` is just ahead of the frame shown, else seek. */
  | { op: 'goto'; frame: number }
  | { op: 'frameHash'; frames: number }
  | { op: 'memory' }
  /** Test builds only: the core traps (billow-wasm's trapForTests). */
  | { op: 'trap' };

export interface CoreRequest {
  id: number;
  op: CoreOp;
}

/** The frame the core shows, copied out of wasm memory (transferred to the page). */
export interface FrameData {
  frame: number;
  positions: Float32Array;
  normals: Float32Array;
  offsets: Float32Array;
  peaks: Float32Array;
  peakKeys: Float64Array;
  cellEdges: Float32Array;
  valleys: Float32Array;
  /** The body posed for this frame while a clip plays (Billow.posedCapsules); empty while standing. */
  posedCapsules: Float32Array;
  /**
   * The pose for this frame while a clip plays: each joint's skinning matrix (16 column-major f32,
   * in the rig's joint order: an imported avatar's skin indexes it); empty while standing.
   */
  skinning: Float32Array;
}

/** What a change of the scene may change without a new mesh. */
export interface StateData {
  params: Params;
  deformability: Float32Array;
  bodyCapsules: Float32Array;
  /** The clips the character can play (Billow.clips). */
  clips: ClipInfo[];
  pinned: Uint8Array;
  response: Float32Array;
  /** The crest edits that edit nothing under these parameters (Billow.missingCrestEdits). */
  missingCrestEdits: Uint32Array;
}

/** The cape's mesh: sent when it is new (open, an import, a resolution change). */
export interface TemplateData {
  vertexCount: number;
  triangleCount: number;
  restPositions: Float32Array;
  restNormals: Float32Array;
  uvs: Float32Array;
  indices: Uint32Array;
  boundary: Float32Array[];
  patternBounds: [number, number, number, number];
  welds: Uint32Array;
}

/** The memory the worker's core uses: its wasm memory, and the worker's JS heap where the browser tells. */
export interface CoreMemoryUse {
  wasmBytes: number;
  workerHeapBytes?: number;
}

/** What an op returns beside the frame. */
export type OpResult = CapeImportReport | AvatarInfo | ClipInfo[] | string | CoreMemoryUse | undefined;

export type CoreReply =
  | { id: number; ok: true; frame: FrameData; state?: StateData; template?: TemplateData; result?: OpResult }
  | { id: number; ok: false; error: CoreError }
  /** Not done: the request behind it replaces it (a newer frame, newer parameters); the scene is as before it. */
  | { id: number; superseded: true }
  /** Still running: the part of its seek done (0–1). Not an answer: the answer follows. */
  | { id: number; progress: number }
  /** The core trapped or could not load: the worker answers nothing more. */
  | { id: number; fatal: string };
