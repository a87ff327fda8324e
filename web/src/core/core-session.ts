// The core worker's body, apart from the worker so it runs in Node tests: one Billow, the ops of
// core-protocol.ts applied to it in order, each answered with the frame shown and what changed.
// A trap (WebAssembly.RuntimeError: a panic aborts in wasm) ends the session: the handle may be
// half-borrowed, so nothing calls it again; the page starts a fresh worker (Reload).
import { Billow, toBillowError, trapCore } from './billow';
import type { CoreOp, CoreReply, CoreRequest, FrameData, OpResult, SceneOp, StateData, TemplateData } from './core-protocol';

/** Ops after which the mesh may be another one. */
const NEW_MESH: ReadonlySet<CoreOp['op']> = new Set([
  'open',
  'restore',
  'setCape',
  'useDefaultCape',
  'setAvatar',
  'clearAvatar',
  'avatarFitDefaultCape',
]);

export class CoreSession {
  private billow: Billow | undefined;
  private failed: string | undefined;

  /** Test builds: whether the `trap` op may run (production workers refuse it). */
  constructor(private readonly allowTrap: boolean) {}

  /** Answers one request. Never throws: a refusal is `ok: false`, a trap is `fatal`. */
  handle(request: CoreRequest): CoreReply {
    const { id, op } = request;
    if (this.failed !== undefined) return { id, fatal: this.failed };
    const before = this.billow
      ? { vertices: this.billow.vertexCount, triangles: this.billow.triangleCount, resolution: this.billow.params.resolution }
      : undefined;
    let result: OpResult;
    try {
      result = this.apply(op);
    } catch (error) {
      if (error instanceof WebAssembly.RuntimeError) {
        this.failed = `The core stopped (${error.message}).`;
        this.billow = undefined;
        return { id, fatal: this.failed };
      }
      const e = toBillowError(error);
      return { id, ok: false, error: { field: e.field, message: e.message } };
    }
    const billow = this.billow!;
    const changedScene = op.op !== 'goto' && op.op !== 'frameHash' && op.op !== 'memory';
    const newMesh =
      NEW_MESH.has(op.op) ||
      (before !== undefined &&
        (billow.vertexCount !== before.vertices ||
          billow.triangleCount !== before.triangles ||
          billow.params.resolution !== before.resolution));
    return {
      id,
      ok: true,
      frame: readFrame(billow),
      ...(changedScene ? { state: readState(billow) } : {}),
      ...(changedScene && newMesh ? { template: readTemplate(billow) } : {}),
      ...(result !== undefined ? { result } : {}),
    };
  }

  private get core(): Billow {
    if (!this.billow) throw new Error('The core has no scene yet: open one first.');
    return this.billow;
  }

  private apply(op: CoreOp): OpResult {
    switch (op.op) {
      case 'restore': {
        this.billow?.dispose();
        this.billow = undefined;
        for (const scene of op.ops) this.applyScene(scene);
        this.goto(op.frame);
        return undefined;
      }
      case 'goto':
        this.goto(op.frame);
        return undefined;
      case 'frameHash':
        return this.core.frameHash(op.frames);
      case 'memory':
        return { wasmBytes: this.core.memoryBytes, ...workerHeap() };
      case 'trap':
        if (!this.allowTrap) throw new Error('trap: only test builds may ask the core to trap.');
        trapCore();
        return undefined;
      default:
        return this.applyScene(op);
    }
  }

  private applyScene(op: SceneOp): OpResult {
    switch (op.op) {
      case 'open': {
        // Built before the old one goes, so a refusal keeps the scene.
        const next = new Billow(op.params);
        this.billow?.dispose();
        this.billow = next;
        return undefined;
      }
      case 'setParams':
        this.core.setParams(op.params);
        return undefined;
      case 'setCape':
        return this.core.setCape(op.cape);
      case 'useDefaultCape':
        this.core.useDefaultCape();
        return undefined;
      case 'setAvatar':
        return this.core.setAvatar(op.positions, op.indices, op.joints);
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

  /** Steps when `frame` is a few frames ahead (as playback asks), else seeks: both give the same frame. */
  private goto(frame: number): void {
    const billow = this.core;
    const ahead = frame - billow.frame;
    if (ahead === 0) return;
    if (ahead > 0 && ahead <= STEPS_BEFORE_SEEK) for (let i = 0; i < ahead; i++) billow.step();
    else billow.seek(frame);
  }
}

/**
 * Up to this many frames ahead the worker steps instead of seeking: a step computes one raw frame
 * and a seek 6r + 1 with smoothing in time (r its radius), so stepping is cheaper for any r ≥ 1
 * up to 6r + 1 frames; 4 covers playback at up to 4 frames per display refresh.
 */
const STEPS_BEFORE_SEEK = 4;

function readFrame(billow: Billow): FrameData {
  return {
    frame: billow.frame,
    positions: billow.positions().slice(),
    normals: billow.normals().slice(),
    offsets: billow.offsets().slice(),
    peaks: billow.peaks(),
    cellEdges: billow.cellEdges(),
    valleys: billow.valleys(),
  };
}

function readState(billow: Billow): StateData {
  return {
    params: billow.params,
    deformability: billow.deformability(),
    bodyCapsules: billow.bodyCapsules(),
    pinned: billow.pinned(),
    response: billow.response(),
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
    f.cellEdges.buffer,
    f.valleys.buffer,
  ];
  if (reply.state) {
    const s = reply.state;
    list.push(s.deformability.buffer, s.bodyCapsules.buffer, s.pinned.buffer, s.response.buffer);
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
