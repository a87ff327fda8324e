// The typed TypeScript face of the Billow core (core-rs/wasm, see core-rs/wasm/API.md).
//
// One `Billow` owns one wasm `BillowHandle`: the template, the animation and the persistent output
// buffers. Per-frame data (positions, normals, offsets) is read through Float32Array views over
// wasm memory. A view is only valid until the next call into the core (memory growth detaches the
// underlying ArrayBuffer, and a template rebuild moves the buffers), so callers copy out of it at
// once and never keep it. The wrapper re-derives each view from the current pointer and
// `memory.buffer` on every call and reuses the previous view object when both are unchanged: that
// keeps the per-frame path free of allocation without ever handing out a stale view.
//
// Runs unchanged in the browser (the app) and in Node (tests, the bake CLI).
import init, {
  BillowHandle,
  defaultParamsJson,
  emitterPaths as coreEmitterPaths,
  initSync,
  paramLimitsJson,
  paramsAtFrame as coreParamsAtFrame,
  presetsJson,
  RigHandle,
  trapForTests,
  validateParams as coreValidateParams,
} from '../../pkg/billow_wasm.js';
import type { FieldChoice, FieldLimit, Params } from './params.generated';
// Type only (erased): the Node branch of loadCore() reads the .wasm from disk.
import type { readFile } from 'node:fs/promises';

/** A joint of the rig at rest (glTF's TRS). */
export interface RigJoint {
  name: string;
  /** -1 for a root. */
  parent: number;
  translation: [number, number, number];
  rotation: [number, number, number, number];
  scale: [number, number, number];
}

/** The rig the cape rides: its joints, their inverse bind matrices (16 each, column-major), the joint of each body capsule. */
export interface RigInfo {
  joints: RigJoint[];
  inverseBinds: number[];
  capsuleJoints: number[];
}

/** A clip the character can play: its name, its length in seconds, and whether it loops. */
export interface ClipInfo {
  name: string;
  duration: number;
  looping: boolean;
}

export type { ChoiceValue, Ease, EmitterParams, FieldChoice, FieldLimit, Key, Params, ProfileKind, Track } from './params.generated';
export type { CrestEdit } from './params.generated';

/**
 * How a user interface shows the parameters and what the core accepts, as paramLimitsJson() gives
 * it. `fields` is keyed by path: "pinRadius", "emitters[].spacing", "emitters[].height" (a
 * [min, max] pair: the limit applies to both ends); `choices` holds the fields that take one of a
 * few values ("profile", "collision").
 */
export interface ParamLimits {
  fields: Record<string, FieldLimit>;
  choices: Record<string, FieldChoice>;
  /** The most emitters a scene may have. */
  maxEmitters: number;
  /** The fields a track may key, as `fields` spells them ("fill", "emitters[].speed"). */
  keyable: string[];
  /** The most keys a track may hold. */
  maxKeys: number;
  /** The last frame a key may sit at. */
  maxKeyFrame: number;
  /** What a crest edit may do: how many a scene holds, its blend (frames), move (m) and changes (m). */
  crestEdits: { maxEdits: number; maxBlend: number; maxOffset: number; maxHeight: number; maxWeight: number };
}

/**
 * A rejection by the core. `message` is for people and names the field; `field` is for code: the
 * parameter path to blame (`seed`, `emitters[1].spacing`, `emitters[0].height[1]` for one end of a
 * pair, `emitters` for the emitter count and the peak budget), `frame` for a bad frame number, or
 * null when no single field is to blame. When `field` is a path, `message` starts with it and ": ".
 */
export interface CoreError {
  field: string | null;
  message: string;
}

/** An error thrown by the core or this wrapper: an Error that is also a {@link CoreError}. */
export class BillowError extends Error implements CoreError {
  override name = 'BillowError';
  readonly field: string | null;

  constructor(message: string, field: string | null = null) {
    super(message);
    this.field = field;
  }
}

/** Whatever a call into the core threw, as a BillowError (its `field` kept when it has one). */
export function toBillowError(error: unknown): BillowError {
  if (error instanceof BillowError) return error;
  const field = typeof error === 'object' && error !== null && 'field' in error && typeof error.field === 'string' ? error.field : null;
  if (error instanceof Error) return new BillowError(error.message, field);
  return new BillowError(typeof error === 'string' ? error : String(error), field);
}

/** What a CoreError says without the field its message starts with (for text that names it apart). */
export function reasonOf(error: CoreError): string {
  const head = error.field === null ? '' : `${error.field}: `;
  return head !== '' && error.message.startsWith(head) ? error.message.slice(head.length) : error.message;
}

interface CoreMemory {
  memory: WebAssembly.Memory;
}

let core: CoreMemory | undefined;

function requireCore(): CoreMemory {
  if (!core) throw new BillowError('The Billow core is not loaded: call loadCore() first.');
  return core;
}

/**
 * Runs a call into the core, turning what it refuses into a BillowError. A trap (a panic aborts in
 * wasm) stays a WebAssembly.RuntimeError: the instance is not to be called again, and whoever
 * holds it must tell that apart from a refusal.
 */
function guarded<T>(call: () => T): T {
  try {
    return call();
  } catch (error) {
    if (error instanceof WebAssembly.RuntimeError) throw error;
    throw toBillowError(error);
  }
}

/** Makes the core trap (a WebAssembly.RuntimeError): for tests of what follows a trap only. */
export function trapCore(): void {
  requireCore();
  guarded(() => trapForTests());
}

const isNode = typeof process !== 'undefined' && typeof process.versions === 'object' && !!process.versions.node;

/**
 * Loads and instantiates the core. In the browser it fetches the .wasm next to the generated glue
 * (or `wasmUrlOrBytes`); in Node, without an argument, it reads web/pkg/billow_wasm_bg.wasm from
 * disk. Calling it again after a successful load does nothing.
 */
export async function loadCore(wasmUrlOrBytes?: string | URL | BufferSource): Promise<void> {
  if (core) return;
  if (wasmUrlOrBytes === undefined && isNode) {
    // Keep the specifier opaque so browser bundlers never try to resolve a Node built-in.
    const fsModule = 'node:fs/promises';
    const fs = (await import(/* @vite-ignore */ fsModule)) as { readFile: typeof readFile };
    const bytes = await fs.readFile(new URL('../../pkg/billow_wasm_bg.wasm', import.meta.url));
    loadCoreSync(bytes);
    return;
  }
  const output = await guardedAsync(() => (wasmUrlOrBytes === undefined ? init() : init({ module_or_path: wasmUrlOrBytes })));
  core = { memory: output.memory };
}

async function guardedAsync<T>(call: () => Promise<T>): Promise<T> {
  try {
    return await call();
  } catch (error) {
    throw toBillowError(error);
  }
}

/** Instantiates the core synchronously from the .wasm file's bytes (Node, workers). */
export function loadCoreSync(bytes: BufferSource): void {
  if (core) return;
  const output = guarded(() => initSync({ module: bytes }));
  core = { memory: output.memory };
}

/** The core's default parameters (a fresh object each call). */
export function defaultParams(): Params {
  requireCore();
  return JSON.parse(guarded(() => defaultParamsJson())) as Params;
}

/** The core's parameter ranges, labels and units. */
export function paramLimits(): ParamLimits {
  requireCore();
  return JSON.parse(guarded(() => paramLimitsJson())) as ParamLimits;
}

/** A named wind from the core (e.g. "Gentle breeze"): complete Params, so it is a recipe like any other. */
export interface Preset {
  name: string;
  params: Params;
}

/** The core's named presets, in its order (the first is the default scene). */
export function presets(): Preset[] {
  requireCore();
  return JSON.parse(guarded(() => presetsJson())) as Preset[];
}

/** Why the core would reject these parameters on the default cape, or undefined when it accepts them. */
export function validateParams(p: Params): CoreError | undefined {
  requireCore();
  const problem = guarded(() => coreValidateParams(JSON.stringify(p)) as CoreError | undefined);
  return problem === undefined ? undefined : { field: problem.field, message: problem.message };
}

/**
 * `p` (valid parameters) as they stand at timeline frame `frame`: every keyed field at its curve's
 * value there, the tracks kept. The curves are the core's; nothing here evaluates them.
 */
export function paramsAtFrame(p: Params, frame: number): Params {
  requireCore();
  return JSON.parse(guarded(() => coreParamsAtFrame(JSON.stringify(p), frame))) as Params;
}

/**
 * Where each emitter's origin and direction go under `p` (valid parameters) from frame `first` to
 * `last`, every `step` frames (at most 2,000 samples): per sample, per emitter, the origin's u, v
 * and the unit direction's x, y (stride 4 × the emitter count).
 */
export function emitterPaths(p: Params, first: number, last: number, step: number): Float32Array {
  requireCore();
  return guarded(() => coreEmitterPaths(JSON.stringify(p), first, last, step));
}

/** What the core did with an imported cape: setCape's JSON import report (core-rs/wasm/API.md). */
export interface CapeImportReport {
  vertices: number;
  triangles: number;
  /** The scale used, metres per UV unit. */
  uvScale: number;
  /** The median ratio of 3D to UV edge lengths (the default scale). */
  medianUvScale: number;
  /** Vertices sharing their exact position with another (UV seams). */
  weldedVertices: number;
  weldGroups: number;
  seamSegments: number;
  /** Connected pieces of the UV layout. */
  islands: number;
  overlaps: { island: number; overlaps: number; handling: 'layer' | 'movedBeside'; normalsFlipped: boolean; movedBy: number }[];
  pinSource: 'painted' | 'avatar' | 'topBand';
  pinnedVertices: number;
  normals: 'file' | 'repaired' | 'computed';
  normalsFlipped: boolean;
  reversedIslands: number;
  zeroAreaUvTriangles: number;
  /** Sentences for the user: what was repaired or assumed. */
  notices: string[];
}

/** What the core made of an imported avatar: setAvatar's JSON (deterministic, no timings). */
export interface AvatarInfo {
  triangles: number;
  bounds: { min: [number, number, number]; max: [number, number, number] };
  /** The signed distance field's grid spacing, metres. */
  cellSize: number;
  /** Where avatarFitDefaultCape puts the default cape: X → scale · X + translation. */
  fit: AvatarFit;
}

/**
 * Where the default cape goes on an avatar: from its skeleton's neck and upper-arm joints, or from
 * its mesh's shape with the reason the skeleton was not used (docs/model.md §16).
 */
export type AvatarFit = {
  scale: number;
  translation: [number, number, number];
} & (
  | {
      from: 'skeleton';
      bones: {
        /** The neck joint's name (or the top of the spine's, standing in). */
        neck: string;
        /** The left and right shoulder joints' names (upper arms; clavicles standing in). */
        shoulders: [string, string];
        shoulderPoints: [[number, number, number], [number, number, number]];
        /** How far the cape was moved back from the neck to be outside the body, metres. */
        movedBack: number;
      };
    }
  | {
      from: 'mesh';
      /** Why the skeleton was not used, for people ("the avatar has no skeleton", …). */
      reason: string;
    }
);

/** An avatar's skeleton as setAvatar takes it: joint names and bind-pose positions (the mesh's space). */
export interface AvatarJoint {
  name: string;
  position: readonly [number, number, number];
}

/** A cape mesh as setCape takes it: positions in metres, UVs in the file's units. */
export interface CapeInput {
  positions: Float32Array;
  /** Null: the core computes them. */
  normals: Float32Array | null;
  uvs: Float32Array;
  indices: Uint32Array;
  /** Metres per UV unit; undefined: the median ratio of 3D to UV edge lengths. */
  uvScale?: number | undefined;
  /** Painted pins per vertex (1 = pinned); undefined: the core's default pins. */
  pins?: Uint8Array | undefined;
  /** Painted response per vertex (0–1); undefined: all 1. */
  response?: Float32Array | undefined;
}

/** The handle's calls for imported capes and avatars (core-rs/wasm/API.md). */
interface ImportCalls {
  setCape(
    positions: Float32Array,
    normals: Float32Array,
    uvs: Float32Array,
    indices: Uint32Array,
    uvScale: number,
    pins: Uint8Array,
    response: Float32Array,
  ): string;
  useDefaultCape(): void;
  setAvatar(positions: Float32Array, indices: Uint32Array, jointNames: string[], jointPositions: Float32Array): string;
  setAvatarSkeleton(rig: RigHandle, positions: Float32Array, indices: Uint32Array): string;
  clearAvatar(): void;
  avatarFitDefaultCape(): void;
  setPaint(pins: Uint8Array, response: Float32Array): void;
  pinned(): Uint8Array;
  response(): Float32Array;
  welds(): Uint32Array;
}

/** A reusable typed-array view over wasm memory, rebuilt only when the pointer or buffer changes. */
class MemoryView {
  private view: Float32Array = new Float32Array(0);

  get(memory: WebAssembly.Memory, byteOffset: number, length: number): Float32Array {
    const view = this.view;
    if (view.buffer !== memory.buffer || view.byteOffset !== byteOffset || view.length !== length) {
      this.view = new Float32Array(memory.buffer, byteOffset, length);
    }
    return this.view;
  }
}

/**
 * One animated cape: a template built from Params and its animation, owned by the core. Dispose it
 * when done (the wasm memory is not garbage-collected).
 */
export class Billow {
  private handle: BillowHandle | undefined;
  private readonly memory: WebAssembly.Memory;
  private readonly positionsView = new MemoryView();
  private readonly normalsView = new MemoryView();
  private readonly offsetsView = new MemoryView();

  /** Builds the template and evaluates frame 0. Throws BillowError on invalid parameters. */
  constructor(params: Params = defaultParams()) {
    this.memory = requireCore().memory;
    this.handle = guarded(() => new BillowHandle(JSON.stringify(params)));
  }

  private get h(): BillowHandle {
    if (!this.handle) throw new BillowError('This Billow has been disposed.');
    return this.handle;
  }

  /**
   * Applies new parameters to the running animation, keeping the frame number (the template is
   * rebuilt when `resolution` changes). Throws BillowError and keeps the previous state on bad input.
   */
  setParams(p: Params): void {
    const h = this.h;
    guarded(() => h.setParams(JSON.stringify(p)));
  }

  /** The current parameters as the core holds them (a fresh object each call). */
  get params(): Params {
    const h = this.h;
    return JSON.parse(guarded(() => h.paramsJson())) as Params;
  }

  /**
   * Like setParams, but the current frame is re-evaluated by a seek in slices it begins
   * (seekContinue); returns that seek's raw frames, 0 when it is done already (a new resolution
   * rebuilds the default cape at once). Throws BillowError and keeps the previous state on bad input.
   */
  setParamsBegin(p: Params): number {
    const h = this.h;
    return guarded(() => h.setParamsBegin(JSON.stringify(p)));
  }

  /**
   * Begins a seek to `frame` that seekContinue computes in slices, so the caller can see other
   * work between them; returns its raw frames (6r + 1 with smoothing in time, else 1). The frame
   * shown stays until the seek is done; one left unfinished is dropped by the next seek or step.
   */
  seekBegin(frame: number): number {
    const h = this.h;
    return guarded(() => h.seekBegin(frame));
  }

  /** Computes up to `rawFrames` more raw frames of the seek under way; true when its frame is evaluated. */
  seekContinue(rawFrames: number): boolean {
    const h = this.h;
    return guarded(() => h.seekContinue(rawFrames));
  }

  /** Advances one frame and evaluates it. */
  step(): void {
    const h = this.h;
    guarded(() => h.step());
  }

  /** Goes to `frame` (a whole number >= 0) and evaluates it. */
  seek(frame: number): void {
    const h = this.h;
    guarded(() => h.seek(frame));
  }

  get frame(): number {
    return this.h.frame();
  }

  get vertexCount(): number {
    return this.h.vertexCount();
  }

  /** The size of the core's wasm memory, bytes (it grows, never shrinks). */
  get memoryBytes(): number {
    return this.memory.buffer.byteLength;
  }

  get triangleCount(): number {
    return this.h.triangleCount();
  }

  /** Deformed positions of the current frame, xyz per vertex. A VIEW: copy now, never keep it. */
  positions(): Float32Array {
    const h = this.h;
    return this.positionsView.get(this.memory, h.positionsPtr(), 3 * h.vertexCount());
  }

  /** Normals of the deformed mesh, xyz per vertex. A VIEW: copy now, never keep it. */
  normals(): Float32Array {
    const h = this.h;
    return this.normalsView.get(this.memory, h.normalsPtr(), 3 * h.vertexCount());
  }

  /** Signed offset along the template normal per vertex (k_v · m_v, metres). A VIEW: copy now. */
  offsets(): Float32Array {
    const h = this.h;
    return this.offsetsView.get(this.memory, h.offsetsPtr(), h.vertexCount());
  }

  /** Template positions (copy), xyz per vertex, metres, y up; the cape hangs behind the avatar (−z). */
  restPositions(): Float32Array {
    return this.h.restPositions();
  }

  /** Template normals (copy), pointing away from the body. */
  restNormals(): Float32Array {
    return this.h.restNormals();
  }

  /** Material (pattern) coordinates (copy), uv per vertex, metres. */
  uvs(): Float32Array {
    return this.h.uvs();
  }

  /** Triangle indices (copy), counter-clockwise seen from the normal side. */
  indices(): Uint32Array {
    return this.h.indices();
  }

  /** Deformability k_v in [0, 1] per vertex (copy); 0 = pinned. */
  deformability(): Float32Array {
    return this.h.deformability();
  }

  /** The pattern's boundary loops in material space, each [u, v, u, v, ...]. */
  boundary(): Float32Array[] {
    const flat = this.h.boundary();
    const loops: Float32Array[] = [];
    const loopCount = flat.length > 0 ? flat[0] : 0;
    let at = 1;
    for (let i = 0; i < loopCount && at < flat.length; i++) {
      const n = flat[at];
      at += 1;
      loops.push(flat.slice(at, at + 2 * n));
      at += 2 * n;
    }
    return loops;
  }

  /** [minU, minV, maxU, maxV] of the pattern. */
  patternBounds(): [number, number, number, number] {
    const b = this.h.patternBounds();
    return [b[0], b[1], b[2], b[3]];
  }

  /** Peaks of the current frame, stride PEAK_STRIDE (core-readout.ts): u, v, height, weight, emitterIndex, ridgeU, ridgeV (copy). */
  peaks(): Float32Array {
    return this.h.peaks();
  }

  /**
   * Each current peak's key in its stream and its life (0–1), stride 2, in the order of peaks():
   * what a crest edit names a peak by, and what its height change is scaled by (copy).
   */
  peakKeys(): Float64Array {
    return this.h.peakKeys();
  }

  /** Power-diagram edges of the current frame, stride 4: u0, v0, u1, v1 (copy). */
  cellEdges(): Float32Array {
    return this.h.cellEdges();
  }

  /** Valleys of the current frame, stride 4: u, v, height, weight (copy). */
  valleys(): Float32Array {
    return this.h.valleys();
  }

  /** The indices of the crest edits whose peak is not alive at their frame under these parameters (they edit nothing). */
  missingCrestEdits(): Uint32Array {
    return this.h.missingCrestEdits();
  }

  /** The avatar's body proxy, stride 7: ax, ay, az, bx, by, bz, radius (a sphere has a == b). */
  bodyCapsules(): Float32Array {
    return this.h.bodyCapsules();
  }

  /**
   * The body proxy posed for the frame shown while a clip plays: the capsules of bodyCapsules(), in
   * their order, moved by the character's pose (stride 7); empty while the character stands.
   */
  posedCapsules(): Float32Array {
    return this.h.posedCapsules();
  }

  /** The rig the cape rides (its skeleton at rest, the capsules' joints); undefined when the body has no skeleton. */
  rig(): RigInfo | undefined {
    return (JSON.parse(this.h.rigJson()) as RigInfo | null) ?? undefined;
  }

  /** The cape's skin on the rig, four joints a vertex (empty without a rig). */
  capeSkinJoints(): Uint16Array {
    return this.h.capeSkinJoints();
  }

  /** The cape's skin on the rig, four weights a vertex summing to 1 (empty without a rig). */
  capeSkinWeights(): Float32Array {
    return this.h.capeSkinWeights();
  }

  /** While a clip plays: every joint's local transform at the frame shown, 10 a joint (t xyz, r xyzw, s xyz); else empty. */
  jointLocals(): Float64Array {
    return this.h.jointLocals();
  }

  /**
   * While a clip plays: each vertex's place before skinning (3n, a copy), which the cape's skin
   * moves to positions() (less the push-out from the posed body); else empty.
   */
  unposedPositions(): Float32Array {
    return this.h.unposedPositions();
  }

  /** The clips the character can play (what `params.clip` may name); none when the body has no skeleton. */
  clips(): ClipInfo[] {
    return JSON.parse(this.h.clips()) as ClipInfo[];
  }

  /** FNV-1a 64 (16 hex digits) of the positions of frames 0..frames-1; the current frame is kept. */
  frameHash(frames: number): string {
    const h = this.h;
    return guarded(() => h.frameHash(frames));
  }

  /** The import calls, or a BillowError when this build of the core lacks them. */
  private importCalls(name: keyof ImportCalls): ImportCalls {
    const h = this.h as unknown as Partial<ImportCalls>;
    if (typeof h[name] !== 'function') throw new BillowError(`This build of the core cannot ${name}: rebuild it (npm run build:wasm).`);
    return h as ImportCalls;
  }

  /**
   * Replaces the cape by an imported mesh (the animation keeps its parameters and frame). Throws
   * BillowError naming the problem and keeps the previous cape on bad input.
   */
  setCape(cape: CapeInput): CapeImportReport {
    const h = this.importCalls('setCape');
    const json = guarded(() =>
      h.setCape(
        cape.positions,
        cape.normals ?? new Float32Array(0),
        cape.uvs,
        cape.indices,
        cape.uvScale ?? Number.NaN,
        cape.pins ?? new Uint8Array(0),
        cape.response ?? new Float32Array(0),
      ),
    );
    return JSON.parse(json) as CapeImportReport;
  }

  /** Back to the core's own cape, built from the parameters. */
  useDefaultCape(): void {
    const h = this.importCalls('useDefaultCape');
    guarded(() => h.useDefaultCape());
  }

  /**
   * Replaces the mannequin by an avatar mesh (metres, y up, facing +z); the cape stays outside it.
   * `joints`, a skinned avatar's skeleton, is what the default cape is fitted to where it is a
   * plausible humanoid's (AvatarInfo.fit says which fit was made, and why).
   */
  setAvatar(positions: Float32Array, indices: Uint32Array, joints: readonly AvatarJoint[] = []): AvatarInfo {
    const h = this.importCalls('setAvatar');
    const names = joints.map((j) => j.name);
    const points = Float32Array.from(joints.flatMap((j) => j.position));
    return JSON.parse(guarded(() => h.setAvatar(positions, indices, names, points))) as AvatarInfo;
  }

  /**
   * The avatar's rig (`rig`, read from the avatar's file: its skeleton, clips and the avatar mesh's
   * skin; `positions` and `indices` the mesh setAvatar was given): the cape is bound to the avatar
   * and rides its skeleton, the body is fitted per joint, and the rig's clips can be played
   * (`params.clip`). Returns the clips. Throws BillowError (field `avatar`) when there is no avatar
   * or the rig does not fit its mesh; the previous state stays.
   */
  setAvatarSkeleton(rig: Rig, positions: Float32Array, indices: Uint32Array): ClipInfo[] {
    const h = this.importCalls('setAvatarSkeleton');
    return JSON.parse(guarded(() => h.setAvatarSkeleton(rig.coreHandle, positions, indices))) as ClipInfo[];
  }

  /** Back to the mannequin. */
  clearAvatar(): void {
    const h = this.importCalls('clearAvatar');
    guarded(() => h.clearAvatar());
  }

  /** The default cape, fitted to the avatar's shoulders (where AvatarInfo.fit says). */
  avatarFitDefaultCape(): void {
    const h = this.importCalls('avatarFitDefaultCape');
    guarded(() => h.avatarFitDefaultCape());
  }

  /** Painted pins (1 = pinned) and response (0–1) per vertex of the current cape. */
  setPaint(pins: Uint8Array, response: Float32Array): void {
    const h = this.importCalls('setPaint');
    guarded(() => h.setPaint(pins, response));
  }

  /** Which vertices are pinned (copy, 1 = pinned). */
  pinned(): Uint8Array {
    return this.importCalls('pinned').pinned();
  }

  /** The response per vertex (copy, 0–1). */
  response(): Float32Array {
    return this.importCalls('response').response();
  }

  /** Each vertex's weld representative (copy): co-located vertices share one. */
  welds(): Uint32Array {
    return this.importCalls('welds').welds();
  }

  /** Frees the core's memory for this cape. Safe to call twice. */
  dispose(): void {
    this.handle?.free();
    this.handle = undefined;
  }
}

/** A joint property a rig's channel animates, as RigHandle.addClip numbers it. */
const RIG_PATHS = { translation: 0, rotation: 1, scale: 2 } as const;
/** A channel's interpolation, as RigHandle.addClip numbers it. */
const RIG_INTERPOLATIONS = { LINEAR: 0, STEP: 1, CUBICSPLINE: 2 } as const;

/** A skeleton as Rig takes it: one entry per joint, in the skin's joint order (the order JOINTS_0 indexes). */
export interface RigSkeletonInput {
  /** Each joint's name ("" for none). */
  names: readonly string[];
  /** Each joint's parent joint, −1 for a root; parents may come after their children. */
  parents: Int32Array;
  /** Rest translations, xyz per joint. */
  translations: Float32Array;
  /** Rest rotations, xyzw per joint (unit quaternions). */
  rotations: Float32Array;
  /** Rest scales, xyz per joint. */
  scales: Float32Array;
  /** Inverse bind matrices, 16 column-major per joint; empty for identities. */
  inverseBinds: Float32Array;
}

/** One channel as Rig takes it: a joint's translation, rotation or scale over time (glTF's channel and sampler). */
export interface RigChannelInput {
  joint: number;
  path: keyof typeof RIG_PATHS;
  interpolation: keyof typeof RIG_INTERPOLATIONS;
  /** Key times, seconds: finite, ≥ 0, increasing. */
  times: Float32Array;
  /** 3 or 4 (rotation, xyzw) values per key; CUBICSPLINE three times as many (in-tangent, value, out-tangent). */
  values: Float32Array;
}

/** A clip as Rig takes it. */
export interface RigClipInput {
  name: string;
  channels: readonly RigChannelInput[];
  /** Whether the clip reads its time modulo its duration (three.js's LoopRepeat); default true. */
  looping?: boolean;
}

/** A skin as Rig takes it: JOINTS_0 and WEIGHTS_0, four per vertex. */
export interface RigSkinInput {
  joints: Uint32Array;
  weights: Float32Array;
}

/** A skin posed at a time: positions and normals (the normals empty when none were given). */
export interface SkinnedVertices {
  positions: Float32Array;
  normals: Float32Array;
}

/**
 * An avatar's skeleton, its clips and skin, owned by the core (a RigHandle; docs/model.md §20):
 * poses at any clip time, as skinning matrices, globals or skinned vertices. Every method throws
 * BillowError; dispose it when done (the wasm memory is not garbage-collected).
 */
export class Rig {
  private handle: RigHandle | undefined;

  /** Checks and builds the rig; throws BillowError (field `skeleton`, `skin`, `clips[i]`) naming what is wrong. */
  constructor(skeleton: RigSkeletonInput, clips: readonly RigClipInput[] = [], skin?: RigSkinInput) {
    requireCore();
    const handle = guarded(
      () =>
        new RigHandle(
          [...skeleton.names],
          skeleton.parents,
          skeleton.translations,
          skeleton.rotations,
          skeleton.scales,
          skeleton.inverseBinds,
          skin?.joints ?? new Uint32Array(0),
          skin?.weights ?? new Float32Array(0),
        ),
    );
    try {
      for (const clip of clips) Rig.addClip(handle, clip);
    } catch (error) {
      handle.free();
      throw error;
    }
    this.handle = handle;
  }

  private static addClip(handle: RigHandle, clip: RigClipInput): void {
    const channels = clip.channels;
    let keyCount = 0;
    let valueCount = 0;
    for (const c of channels) {
      keyCount += c.times.length;
      valueCount += c.values.length;
    }
    const times = new Float32Array(keyCount);
    const values = new Float32Array(valueCount);
    let atTime = 0;
    let atValue = 0;
    for (const c of channels) {
      times.set(c.times, atTime);
      values.set(c.values, atValue);
      atTime += c.times.length;
      atValue += c.values.length;
    }
    guarded(() =>
      handle.addClip(
        clip.name,
        clip.looping ?? true,
        Uint32Array.from(channels, (c) => c.joint),
        // An unknown name becomes 255, which the core refuses naming the channel.
        Uint8Array.from(channels, (c) => RIG_PATHS[c.path] ?? 255),
        Uint8Array.from(channels, (c) => RIG_INTERPOLATIONS[c.interpolation] ?? 255),
        Uint32Array.from(channels, (c) => c.times.length),
        Uint32Array.from(channels, (c) => c.values.length),
        times,
        values,
      ),
    );
  }

  private get h(): RigHandle {
    if (!this.handle) throw new BillowError('This Rig has been disposed.');
    return this.handle;
  }

  /** The wasm handle, for Billow.setAvatarSkeleton (which copies what it needs: the Rig may be disposed after). */
  get coreHandle(): RigHandle {
    return this.h;
  }

  get jointCount(): number {
    return this.h.jointCount();
  }

  /** Joint `j`'s name ("" when unnamed). */
  jointName(j: number): string {
    return this.h.jointName(j);
  }

  /** Joint `j`'s parent, −1 for a root. */
  jointParent(j: number): number {
    return this.h.jointParent(j);
  }

  get clipCount(): number {
    return this.h.clipCount();
  }

  clipName(i: number): string {
    const h = this.h;
    return guarded(() => h.clipName(i));
  }

  /** Clip `i`'s last key time over its channels, seconds. */
  clipDuration(i: number): number {
    const h = this.h;
    return guarded(() => h.clipDuration(i));
  }

  clipLooping(i: number): boolean {
    const h = this.h;
    return guarded(() => h.clipLooping(i));
  }

  /** The skin's vertex count (0 without a skin). */
  get skinVertexCount(): number {
    return this.h.skinVertexCount();
  }

  /** Each joint's skinning matrix (global × inverse bind), 16 column-major f32 per joint, for clip `clip` at `time` s (−1: rest). */
  skinningMatrices(clip: number, time: number): Float32Array {
    const h = this.h;
    return guarded(() => h.skinningMatrices(clip, time));
  }

  /** Each joint's global matrix, 16 column-major per joint (the core's f64 pose), for clip `clip` at `time` s (−1: rest). */
  globals(clip: number, time: number): Float64Array {
    const h = this.h;
    return guarded(() => h.globals(clip, time));
  }

  /**
   * The skin's vertices (xyz per vertex in the mesh's bind coordinates; normals optional) posed by
   * clip `clip` at `time` s (−1: rest), by the core's linear blend skinning.
   */
  skin(clip: number, time: number, positions: Float32Array, normals?: Float32Array): SkinnedVertices {
    const h = this.h;
    const out = guarded(() => h.skin(clip, time, positions, normals ?? new Float32Array(0)));
    const n = positions.length;
    return { positions: out.subarray(0, n), normals: out.subarray(n) };
  }

  /** Frees the core's memory for this rig. Safe to call twice. */
  dispose(): void {
    this.handle?.free();
    this.handle = undefined;
  }
}
