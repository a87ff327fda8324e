// The page's side of the core worker (core-worker.ts): it sends requests, keeps a copy of what the
// worker last sent (the frame, the scene's state, the template) and reads it out through the same
// getters a Billow has, so the views never wait on the core.
//
// The worker answers in order. Frames are coalesced: at most one frame request is in flight, and
// when it is answered the client asks for the latest frame wanted, so intermediate frames of
// playback or a scrub are skipped, never queued up. A frame request or a parameter change that has
// run longer than `supersedeAfterMs` while a newer one waits is superseded: the worker is
// terminated and a fresh one rebuilds the scene from the log of accepted changes (the core is
// deterministic, so it is the same scene), then takes the requests still unanswered.
import type { CoreError, Params } from './billow';
import type { CoreOp, CoreReply, CoreRequest, FrameData, OpResult, SceneOp, StateData, TemplateData } from './core-protocol';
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
  /**
   * How long a frame request or a parameter change runs before a newer one supersedes it, ms. A
   * restart costs the fresh worker's load and the replay of the scene's changes, so below this it
   * is cheaper to let the request finish.
   */
  supersedeAfterMs: number;
  now: () => number;
}

export const CORE_CLIENT_DEFAULTS: Omit<CoreClientOptions, 'onFailure'> = {
  createWorker: () => new Worker(new URL('./core-worker.ts', import.meta.url), { type: 'module' }),
  supersedeAfterMs: 400,
  now: () => performance.now(),
};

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
}

export class CoreClient implements TemplateReadout, FrameReadout {
  private readonly options: CoreClientOptions;
  private worker: WorkerLike;
  private nextId = 1;
  /** Sent and not answered yet, oldest first: the worker runs the first. */
  private inFlight: Sent[] = [];
  /** When the first of inFlight started running. */
  private runningSince = 0;
  /** The accepted changes of the scene, compacted: replayed by a fresh worker. */
  private log: SceneOp[] = [];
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
      if (op.op === 'goto' || op.op === 'restore') return op.frame;
    }
    return this.frameData?.frame ?? 0;
  }

  /** The frame the page will show once every frame asked for is answered. */
  get targetFrame(): number {
    return this.wanted ?? this.expectedFrame;
  }

  /** A frame request is sent and not answered. */
  get frameInFlight(): boolean {
    return this.inFlight.some((s) => s.op.op === 'goto' || s.op.op === 'restore');
  }

  /** A parameter change is sent and not answered. */
  get paramsInFlight(): boolean {
    return this.inFlight.some((s) => s.op.op === 'setParams');
  }

  /** What the worker is running now and for how long, or undefined when it is idle. */
  busy(): CoreBusy | undefined {
    const head = this.inFlight[0];
    return head ? { op: head.op, ms: this.options.now() - this.runningSince } : undefined;
  }

  /**
   * Supersedes the request the worker runs when it is a frame request, or a parameter change and
   * `newerParams` (the app holds a newer edit), and has run longer than supersedeAfterMs. True
   * when it did: the superseded requests end `superseded`, the rest go to the fresh worker.
   */
  supersedeStale(newerParams: boolean): boolean {
    const head = this.inFlight[0];
    if (!head || this.failure !== undefined) return false;
    if (this.options.now() - this.runningSince < this.options.supersedeAfterMs) return false;
    const newerFrame = this.wanted !== undefined;
    const stale = (op: CoreOp): boolean =>
      ((op.op === 'goto' || op.op === 'restore') && newerFrame) || (op.op === 'setParams' && newerParams);
    if (!stale(head.op)) return false;
    const dropped = this.inFlight.filter((s) => stale(s.op));
    const kept = this.inFlight.filter((s) => !stale(s.op));
    this.worker.terminate();
    this.worker = this.startWorker();
    this.inFlight = [];
    for (const s of dropped) s.resolve({ kind: 'superseded' });
    // The fresh worker rebuilds the accepted scene at the frame shown, then takes what was waiting.
    const frame = this.wanted ?? this.frameData?.frame ?? 0;
    this.wanted = undefined;
    const restore: Sent = { id: this.nextId++, op: { op: 'restore', ops: this.log.slice(), frame }, resolve: () => this.pump() };
    this.runningSince = this.options.now();
    for (const s of [restore, ...kept]) {
      this.inFlight.push(s);
      this.worker.postMessage({ id: s.id, op: s.op });
    }
    return true;
  }

  private startWorker(): WorkerLike {
    const worker = this.options.createWorker();
    worker.addEventListener('message', (event: MessageEvent<CoreReply>) => {
      if (worker === this.worker) this.receive(event.data);
    });
    const fail = (event: Event) => {
      if (worker !== this.worker) return;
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
    if (!sent || sent.id !== reply.id) return;
    this.inFlight.shift();
    const now = this.options.now();
    this.lastRunMs = now - this.runningSince;
    this.runningSince = now;
    if ('fatal' in reply) {
      this.inFlight.unshift(sent);
      this.fail(reply.fatal);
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
    this.record(sent.op);
    sent.resolve({ kind: 'done', result: reply.result });
    this.pump();
  }

  /** Adds an accepted change to the log a fresh worker replays, keeping only what decides the scene. */
  private record(op: CoreOp): void {
    if (op.op === 'goto' || op.op === 'frameHash' || op.op === 'memory' || op.op === 'restore' || op.op === 'trap') return;
    if (op.op === 'open') {
      this.log = [op];
      return;
    }
    const last = this.log[this.log.length - 1];
    if (op.op === 'setParams' && last?.op === 'open') this.log[this.log.length - 1] = { op: 'open', params: op.params };
    else if ((op.op === 'setParams' || op.op === 'setPaint') && last?.op === op.op) this.log[this.log.length - 1] = op;
    else this.log.push(op);
  }

  private pump(): void {
    if (this.failure !== undefined || this.wanted === undefined || this.frameInFlight) return;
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
  cellEdges(): Float32Array {
    return this.frameOut.cellEdges;
  }
  valleys(): Float32Array {
    return this.frameOut.valleys;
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
