// The core worker's body, apart from the worker so it runs in Node tests: one Billow, the ops of
// core-protocol.ts applied to it in order, each answered with the frame shown and what changed.
//
// A seek (a frame request, or the re-evaluation after new parameters) runs in slices of raw frames
// (billow-wasm's seekBegin / seekContinue), yielding between them so that newer requests reach the
// worker. Once it has run longer than `supersedeAfterMs`, a seek whose next request replaces it (a
// frame request behind a frame request, new parameters behind new parameters) is dropped and
// answered `superseded`; the next request then seeks from scratch, so the frames are the same bits
// as without the drop. A trap (WebAssembly.RuntimeError: a panic aborts in wasm) ends the session:
// the handle may be half-borrowed, so nothing calls it again; the page offers a reload.
import { setAvatarRig } from './avatar-rig';
import { Billow, toBillowError, trapCore } from './billow';
import type { Params } from './billow';
import { poseRigOf, skinningMatrices } from './pose-matrices';
import type { PoseRig } from './pose-matrices';
import type { CoreOp, CoreReply, CoreRequest, FrameData, OpResult, SceneOp, StateData, TemplateData } from './core-protocol';

/** Ops after which the mesh may be another one. */
const NEW_MESH: ReadonlySet<CoreOp['op']> = new Set([
  'open',
  'setCape',
  'useDefaultCape',
  'setAvatar',
  'setAvatarRig',
  'clearAvatar',
  'avatarFitDefaultCape',
]);

/**
 * Up to this many frames ahead the worker steps instead of seeking: a step computes one raw frame
 * and a seek 6r + 1 with smoothing in time (r its radius), so stepping is cheaper for any r ≥ 1
 * up to 6r + 1 frames; 4 covers playback at up to 4 frames per display refresh.
 */
const STEPS_BEFORE_SEEK = 4;

export interface CoreSessionOptions {
  /** Test builds: whether the `trap` op may run (production workers refuse it). */
  allowTrap: boolean;
  /**
   * A seek is superseded only after running this long, ms: one that would answer within the
   * 100 ms an input may take anyway is let finish, so scrubbing a light scene shows its frames.
   */
  supersedeAfterMs: number;
  /** How long a seek computes between yields, ms: newer requests and progress wait this long at most. */
  sliceMs: number;
  now: () => number;
  /** Lets the worker's event loop run (messages arrive). */
  yieldToEvents: () => Promise<void>;
}

export const CORE_SESSION_DEFAULTS: CoreSessionOptions = {
  allowTrap: false,
  supersedeAfterMs: 100,
  sliceMs: 16,
  now: () => performance.now(),
  yieldToEvents: () => new Promise((resolve) => setTimeout(resolve, 0)),
};

/** What the session sees of the requests behind the one it runs, and where progress goes. */
export interface RunContext {
  /** The requests received and not started yet, oldest first. */
  waiting: () => readonly CoreRequest[];
  progress: (done: number) => void;
}

/** Thrown out of a seek the request behind it replaces. */
class Superseded extends Error {}

export class CoreSession {
  private readonly options: CoreSessionOptions;
  private billow: Billow | undefined;
  private failed: string | undefined;
  /** The parameters last accepted: a superseded change may have left the core's, and a refusal after it restores them. */
  private accepted: Params | undefined;
  /** The rig the frame's pose is composed on (Billow.rig), read again after every change of the scene. */
  private poseRig: PoseRig | undefined;

  constructor(options: Partial<CoreSessionOptions> = {}) {
    this.options = { ...CORE_SESSION_DEFAULTS, ...options };
  }

  /** Answers one request. Never throws: a refusal is `ok: false`, a trap is `fatal`. */
  async handle(request: CoreRequest, context: RunContext = { waiting: () => [], progress: () => {} }): Promise<CoreReply> {
    const { id, op } = request;
    if (this.failed !== undefined) return { id, fatal: this.failed };
    const billow = this.billow;
    const before = billow
      ? { vertices: billow.vertexCount, triangles: billow.triangleCount, resolution: billow.params.resolution }
      : undefined;
    let result: OpResult;
    try {
      result = await this.apply(op, context);
    } catch (error) {
      if (error instanceof Superseded) return { id, superseded: true };
      if (error instanceof WebAssembly.RuntimeError) return this.trapped(id, error);
      const e = toBillowError(error);
      try {
        this.restoreAccepted();
      } catch (again) {
        if (again instanceof WebAssembly.RuntimeError) return this.trapped(id, again);
      }
      return { id, ok: false, error: { field: e.field, message: e.message } };
    }
    const core = this.core;
    const changedScene = op.op !== 'goto' && op.op !== 'frameHash' && op.op !== 'memory';
    if (changedScene) {
      this.accepted = core.params;
      this.poseRig = poseRigOf(core.rig());
    }
    const newMesh =
      NEW_MESH.has(op.op) ||
      (before !== undefined &&
        (core.vertexCount !== before.vertices || core.triangleCount !== before.triangles || core.params.resolution !== before.resolution));
    return {
      id,
      ok: true,
      frame: readFrame(core, this.poseRig),
      ...(changedScene ? { state: readState(core) } : {}),
      ...(changedScene && newMesh ? { template: readTemplate(core) } : {}),
      ...(result !== undefined ? { result } : {}),
    };
  }

  /** The core trapped: the session ends and never calls the (maybe half-borrowed) handle again. */
  private trapped(id: number, error: WebAssembly.RuntimeError): CoreReply {
    this.failed = `The core stopped (${error.message}).`;
    this.billow = undefined;
    return { id, fatal: this.failed };
  }

  private get core(): Billow {
    if (!this.billow) throw new Error('The core has no scene yet: open one first.');
    return this.billow;
  }

  private async apply(op: CoreOp, context: RunContext): Promise<OpResult> {
    switch (op.op) {
      case 'goto':
        await this.goto(op.frame, context);
        return undefined;
      case 'setParams': {
        const raw = this.core.setParamsBegin(op.params);
        await this.finishSeek(raw, context, (next) => next.op === 'setParams');
        return undefined;
      }
      case 'frameHash':
        return this.core.frameHash(op.frames);
      case 'memory':
        return { wasmBytes: this.core.memoryBytes, ...workerHeap() };
      case 'trap':
        if (!this.options.allowTrap) throw new Error('trap: only test builds may ask the core to trap.');
        trapCore();
        return undefined;
      default:
        return this.applyScene(op);
    }
  }

  private applyScene(op: Exclude<SceneOp, { op: 'setParams' }>): OpResult {
    switch (op.op) {
      case 'open': {
        // Built before the old one goes, so a refusal keeps the scene.
        const next = new Billow(op.params);
        this.billow?.dispose();
        this.billow = next;
        return undefined;
      }
      case 'setCape':
        return this.core.setCape(op.cape);
      case 'useDefaultCape':
        this.core.useDefaultCape();
        return undefined;
      case 'setAvatar':
        return this.core.setAvatar(op.positions, op.indices, op.joints);
      case 'setAvatarRig':
        return setAvatarRig(this.core, op.rig, op.positions, op.indices);
      case 'clearAvatar':
        this.core.clearAvatar();
        return undefined;
      case 'avatarFitDefaultCape':
        this.core.avatarFitDefaultCape();
        return undefined;
      case 'setPaint':
        this.core.setPaint(op.pins, op.response);
        return undefined;
    }
  }

  /** Steps when `frame` is a few frames ahead (as playback asks), else seeks in slices: the same frame either way. */
  private async goto(frame: number, context: RunContext): Promise<void> {
    const billow = this.core;
    const ahead = frame - billow.frame;
    if (ahead === 0) return;
    if (ahead > 0 && ahead <= STEPS_BEFORE_SEEK) {
      for (let i = 0; i < ahead; i++) billow.step();
      return;
    }
    const raw = billow.seekBegin(frame);
    await this.finishSeek(raw, context, (next) => next.op === 'goto');
  }

  /**
   * Drives the seek under way to its end, `sliceMs` at a time; throws Superseded when, after
   * supersedeAfterMs, the next request waiting `replaces` it.
   */
  private async finishSeek(raw: number, context: RunContext, replaces: (next: CoreOp) => boolean): Promise<void> {
    if (raw === 0) return;
    const billow = this.core;
    const start = this.options.now();
    let done = 0;
    // Slices grow or shrink to take about sliceMs: a raw frame costs from microseconds to seconds.
    let slice = 1;
    for (;;) {
      const t0 = this.options.now();
      if (billow.seekContinue(slice)) return;
      done += slice;
      const took = this.options.now() - t0;
      slice = Math.max(1, Math.min(raw, took > 0 ? Math.floor((slice * this.options.sliceMs) / took) : 2 * slice));
      context.progress(Math.min(done / raw, 1));
      await this.options.yieldToEvents();
      const next = context.waiting()[0];
      if (next && replaces(next.op) && this.options.now() - start >= this.options.supersedeAfterMs) throw new Superseded();
    }
  }

  /** After a refusal: the last accepted parameters (a superseded change may have left others in the core). */
  private restoreAccepted(): void {
    const billow = this.billow;
    if (!billow || !this.accepted || JSON.stringify(billow.params) === JSON.stringify(this.accepted)) return;
    billow.setParams(this.accepted);
  }
}

function readFrame(billow: Billow, rig: PoseRig | undefined): FrameData {
  return {
    frame: billow.frame,
    positions: billow.positions().slice(),
    normals: billow.normals().slice(),
    offsets: billow.offsets().slice(),
    peaks: billow.peaks(),
    peakKeys: billow.peakKeys(),
    cellEdges: billow.cellEdges(),
    valleys: billow.valleys(),
    posedCapsules: billow.posedCapsules(),
    skinning: readSkinning(billow, rig),
  };
}

/** The frame's skinning matrices while a clip plays (empty while standing). */
function readSkinning(billow: Billow, rig: PoseRig | undefined): Float32Array {
  const locals = billow.jointLocals();
  if (!rig || locals.length === 0) return new Float32Array(0);
  const out = new Float32Array(rig.order.length * 16);
  return skinningMatrices(locals, rig, out) ? out : new Float32Array(0);
}

function readState(billow: Billow): StateData {
  return {
    params: billow.params,
    deformability: billow.deformability(),
    bodyCapsules: billow.bodyCapsules(),
    clips: billow.clips(),
    pinned: billow.pinned(),
    response: billow.response(),
    missingCrestEdits: billow.missingCrestEdits(),
  };
}

function readTemplate(billow: Billow): TemplateData {
  return {
    vertexCount: billow.vertexCount,
    triangleCount: billow.triangleCount,
    restPositions: billow.restPositions(),
    restNormals: billow.restNormals(),
    uvs: billow.uvs(),
    indices: billow.indices(),
    boundary: billow.boundary(),
    patternBounds: billow.patternBounds(),
    welds: billow.welds(),
  };
}

/** Chromium's non-standard performance.memory, in a worker. */
function workerHeap(): { workerHeapBytes?: number } {
  const memory = (performance as unknown as { memory?: { usedJSHeapSize?: number } }).memory;
  return typeof memory?.usedJSHeapSize === 'number' ? { workerHeapBytes: memory.usedJSHeapSize } : {};
}

/** The buffers of a reply, to transfer rather than copy to the page. */
export function transferablesOf(reply: CoreReply): Transferable[] {
  if (!('ok' in reply) || !reply.ok) return [];
  const f = reply.frame;
  const list: ArrayBufferLike[] = [
    f.positions.buffer,
    f.normals.buffer,
    f.offsets.buffer,
    f.peaks.buffer,
    f.peakKeys.buffer,
    f.cellEdges.buffer,
    f.valleys.buffer,
    f.posedCapsules.buffer,
    f.skinning.buffer,
  ];
  if (reply.state) {
    const s = reply.state;
    list.push(s.deformability.buffer, s.bodyCapsules.buffer, s.pinned.buffer, s.response.buffer, s.missingCrestEdits.buffer);
  }
  if (reply.template) {
    const t = reply.template;
    list.push(
      t.restPositions.buffer,
      t.restNormals.buffer,
      t.uvs.buffer,
      t.indices.buffer,
      t.welds.buffer,
      ...t.boundary.map((b) => b.buffer),
    );
  }
  // Each array is a fresh copy with its own buffer; a buffer listed twice would make postMessage throw.
  return [...new Set(list)].filter((b): b is ArrayBuffer => b instanceof ArrayBuffer);
}
