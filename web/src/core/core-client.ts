// The page's side of the core worker (core-worker.ts): it sends requests, keeps a copy of what the
// worker last sent (the frame, the scene's state, the template) and reads it out through the same
// getters a Billow has, so the views never wait on the core.
//
// The worker answers in order. Frames are coalesced: at most two frame requests are in flight (the
// one the worker runs and the newest, which supersedes it once it has run long enough:
// core-session.ts), and when one is answered the client asks for the latest frame wanted, so
// intermediate frames of playback or a scrub are skipped, never queued up. The app sends
// parameter changes the same way (app.ts: one waiting behind the one running at most).
import type { ClipInfo, CoreError, Params } from './billow';
import type { CoreOp, CoreReply, CoreRequest, FrameData, OpResult, StateData, TemplateData } from './core-protocol';
import type { FrameReadout, TemplateReadout } from './core-readout';

/** How a request ended. */
export type Outcome<T = OpResult> =
  | { kind: 'done'; result: T }
  /** The core refused it (its message); the scene is as it was. */
  | { kind: 'refused'; error: CoreError }
  /** A newer request took its place before it finished; the scene is as it was. */
  | { kind: 'superseded' }
  /** The core failed (a trap, a worker that would not start); onFailure has said so. */
  | { kind: 'failed' };

/** What the client needs of a Worker (a fake one in the unit tests). */
export interface WorkerLike {
  postMessage(message: CoreRequest): void;
  terminate(): void;
  addEventListener(type: 'message', listener: (event: MessageEvent<CoreReply>) => void): void;
  addEventListener(type: 'error' | 'messageerror', listener: (event: Event) => void): void;
}

export interface CoreClientOptions {
  createWorker: () => WorkerLike;
  /** The core failed: the page shows `message` and offers a reload; the client answers nothing more. */
  onFailure: (message: string) => void;
  now: () => number;
}

export const CORE_CLIENT_DEFAULTS: Omit<CoreClientOptions, 'onFailure'> = {
  createWorker: () => new Worker(new URL('./core-worker.ts', import.meta.url), { type: 'module' }),
  now: () => performance.now(),
};

/** Frame requests in flight at most: the one running and the newest, which may supersede it. */
const FRAME_REQUESTS_IN_FLIGHT = 2;

interface Sent {
  id: number;
  op: CoreOp;
  resolve: (outcome: Outcome) => void;
}

/** What the worker is busy with, for the page's progress readout. */
export interface CoreBusy {
  op: CoreOp;
  /** How long it has been running, ms. */
  ms: number;
  /** The part of its seek done (0–1), when it runs one in slices. */
  progress?: number;
}

export class CoreClient implements TemplateReadout, FrameReadout {
  private readonly options: CoreClientOptions;
  private readonly worker: WorkerLike;
  private nextId = 1;
  /** Sent and not answered yet, oldest first: the worker runs the first. */
  private inFlight: Sent[] = [];
  /** When the first of inFlight started running. */
  private runningSince = 0;
  /** The first of inFlight's progress, if it reported any. */
  private progress: number | undefined;
  /**
   * Called when the worker reports progress on the request it runs: the page's readout follows
   * the worker's messages too, not only its own display frames (which a busy machine may hold
   * back while the worker computes).
   */
  onProgress: (() => void) | undefined;
  private wanted: number | undefined;
  private failure: string | undefined;
  private frameData: FrameData | undefined;
  private stateData: StateData | undefined;
  private templateData: TemplateData | undefined;
  /** Counts the templates received: the app rebuilds its views when it changes. */
  templateRevision = 0;
  /** Counts the scene states received (params, deformability, body, paint). */
  stateRevision = 0;
  /** Counts the frames received (every answer brings one). */
  frameRevision = 0;
  /** How long the worker ran the last request it answered, ms. */
  lastRunMs = 0;

  constructor(options: Partial<Omit<CoreClientOptions, 'onFailure'>> & Pick<CoreClientOptions, 'onFailure'>) {
    this.options = { ...CORE_CLIENT_DEFAULTS, ...options };
    this.worker = this.startWorker();
  }

  /** The core failed (its message), or undefined. */
  get failed(): string | undefined {
    return this.failure;
  }

  /** Sends one request; the outcome comes when the worker answers it. */
  request<T extends OpResult = OpResult>(op: CoreOp): Promise<Outcome<T>> {
    if (this.failure !== undefined) return Promise.resolve({ kind: 'failed' });
    return new Promise((resolve) => {
      const sent: Sent = { id: this.nextId++, op, resolve: resolve as (outcome: Outcome) => void };
      if (this.inFlight.length === 0) this.runningSince = this.options.now();
      this.inFlight.push(sent);
      this.worker.postMessage({ id: sent.id, op });
    });
  }

  /** Builds the scene for `params` (the first request). */
  open(params: Params): Promise<Outcome> {
    return this.request({ op: 'open', params });
  }

  /** Asks for `frame`; only the latest wanted is computed (see the file's comment). */
  wantFrame(frame: number): void {
    this.wanted = frame;
    this.pump();
  }

  /** The frame the worker shows once it has answered everything sent. */
  get expectedFrame(): number {
    for (let i = this.inFlight.length - 1; i >= 0; i--) {
      const op = this.inFlight[i].op;
      if (op.op === 'goto') return op.frame;
    }
    return this.frameData?.frame ?? 0;
  }

  /** The frame the page will show once every frame asked for is answered. */
  get targetFrame(): number {
    return this.wanted ?? this.expectedFrame;
  }

  /** Frame requests sent and not answered. */
  get framesInFlight(): number {
    return this.inFlight.filter((s) => s.op.op === 'goto').length;
  }

  /** Parameter changes sent and not answered. */
  get paramsInFlight(): number {
    return this.inFlight.filter((s) => s.op.op === 'setParams').length;
  }

  /** What the worker is running now and for how long, or undefined when it is idle. */
  busy(): CoreBusy | undefined {
    const head = this.inFlight[0];
    if (!head) return undefined;
    const busy: CoreBusy = { op: head.op, ms: this.options.now() - this.runningSince };
    if (this.progress !== undefined) busy.progress = this.progress;
    return busy;
  }

  private startWorker(): WorkerLike {
    const worker = this.options.createWorker();
    worker.addEventListener('message', (event: MessageEvent<CoreReply>) => this.receive(event.data));
    const fail = (event: Event) => {
      // An ErrorEvent has the message (a module that failed to load, an uncaught error); a messageerror has none.
      const message = 'message' in event && typeof event.message === 'string' ? event.message : '';
      const detail = message !== '' ? `: ${message}` : '';
      this.fail(`The core worker stopped${detail}.`);
    };
    worker.addEventListener('error', fail);
    worker.addEventListener('messageerror', fail);
    return worker;
  }

  private receive(reply: CoreReply): void {
    const sent = this.inFlight[0];
    if (!sent || sent.id !== reply.id || this.failure !== undefined) return;
    if ('progress' in reply) {
      this.progress = reply.progress;
      this.onProgress?.();
      return;
    }
    this.inFlight.shift();
    this.progress = undefined;
    const now = this.options.now();
    this.lastRunMs = now - this.runningSince;
    this.runningSince = now;
    if ('fatal' in reply) {
      this.inFlight.unshift(sent);
      this.fail(reply.fatal);
      return;
    }
    if ('superseded' in reply) {
      sent.resolve({ kind: 'superseded' });
      this.pump();
      return;
    }
    if (!reply.ok) {
      sent.resolve({ kind: 'refused', error: reply.error });
      this.pump();
      return;
    }
    this.frameData = reply.frame;
    this.frameRevision++;
    if (reply.state) {
      this.stateData = reply.state;
      this.stateRevision++;
    }
    if (reply.template) {
      this.templateData = reply.template;
      this.templateRevision++;
    }
    sent.resolve({ kind: 'done', result: reply.result });
    this.pump();
  }

  private pump(): void {
    if (this.failure !== undefined || this.wanted === undefined || this.framesInFlight >= FRAME_REQUESTS_IN_FLIGHT) return;
    const frame = this.wanted;
    this.wanted = undefined;
    if (frame !== this.expectedFrame) void this.request({ op: 'goto', frame });
  }

  private fail(message: string): void {
    if (this.failure !== undefined) return;
    this.failure = message;
    this.worker.terminate();
    const pending = this.inFlight;
    this.inFlight = [];
    for (const s of pending) s.resolve({ kind: 'failed' });
    this.options.onFailure(message);
  }

  private get frameOut(): FrameData {
    if (!this.frameData) throw new Error('The core has sent no frame yet.');
    return this.frameData;
  }

  private get state(): StateData {
    if (!this.stateData) throw new Error('The core has sent no scene yet.');
    return this.stateData;
  }

  private get template(): TemplateData {
    if (!this.templateData) throw new Error('The core has sent no template yet.');
    return this.templateData;
  }

  // The readouts: the arrays the worker sent, shared (callers copy what they change, as with a Billow's copies).
  get frame(): number {
    return this.frameOut.frame;
  }
  get params(): Params {
    return structuredClone(this.state.params);
  }
  get vertexCount(): number {
    return this.template.vertexCount;
  }
  get triangleCount(): number {
    return this.template.triangleCount;
  }
  positions(): Float32Array {
    return this.frameOut.positions;
  }
  normals(): Float32Array {
    return this.frameOut.normals;
  }
  offsets(): Float32Array {
    return this.frameOut.offsets;
  }
  peaks(): Float32Array {
    return this.frameOut.peaks;
  }
  peakKeys(): Float64Array {
    return this.frameOut.peakKeys;
  }
  cellEdges(): Float32Array {
    return this.frameOut.cellEdges;
  }
  valleys(): Float32Array {
    return this.frameOut.valleys;
  }
  posedCapsules(): Float32Array {
    return this.frameOut.posedCapsules;
  }
  /** The frame's pose as skinning matrices while a clip plays (FrameData.skinning); empty while standing. */
  skinning(): Float32Array {
    return this.frameOut.skinning;
  }
  restPositions(): Float32Array {
    return this.template.restPositions;
  }
  restNormals(): Float32Array {
    return this.template.restNormals;
  }
  uvs(): Float32Array {
    return this.template.uvs;
  }
  indices(): Uint32Array {
    return this.template.indices;
  }
  boundary(): Float32Array[] {
    return this.template.boundary;
  }
  patternBounds(): [number, number, number, number] {
    return [...this.template.patternBounds];
  }
  welds(): Uint32Array {
    return this.template.welds;
  }
  deformability(): Float32Array {
    return this.state.deformability;
  }
  bodyCapsules(): Float32Array {
    return this.state.bodyCapsules;
  }
  clips(): ClipInfo[] {
    return this.state.clips;
  }
  missingCrestEdits(): Uint32Array {
    return this.state.missingCrestEdits;
  }
  pinned(): Uint8Array {
    return this.state.pinned;
  }
  response(): Float32Array {
    return this.state.response;
  }

  dispose(): void {
    this.failure ??= 'The core was closed.';
    this.worker.terminate();
  }
}
