// The page's side of the core worker (core-client.ts) with a stand-in worker: frames are coalesced
// (the latest wanted, never a queue), a stale frame request or edit is superseded by restarting the
// worker from the compacted log of accepted changes, a refusal keeps what the page shows, and a
// trap or a worker error ends the client with one message.
import { describe, expect, it } from 'vitest';
import type { Params } from '../src/core/billow';
import { CoreClient } from '../src/core/core-client';
import type { Outcome, WorkerLike } from '../src/core/core-client';
import type { CoreOp, CoreReply, CoreRequest, FrameData } from '../src/core/core-protocol';

class FakeWorker implements WorkerLike {
  readonly sent: CoreRequest[] = [];
  terminated = false;
  private readonly listeners = new Map<string, ((event: never) => void)[]>();

  postMessage(message: CoreRequest): void {
    this.sent.push(message);
  }
  terminate(): void {
    this.terminated = true;
  }
  addEventListener(type: string, listener: (event: never) => void): void {
    this.listeners.set(type, [...(this.listeners.get(type) ?? []), listener]);
  }
  emit(type: string, event: unknown): void {
    for (const listener of this.listeners.get(type) ?? []) listener(event as never);
  }
  /** Answers the oldest request not answered yet. */
  answer(reply: (request: CoreRequest) => CoreReply = (r) => okReply(r)): void {
    const request = this.sent[this.answered++];
    this.emit('message', { data: reply(request) });
  }
  answered = 0;
  ops(): string[] {
    return this.sent.map((r) => (r.op.op === 'goto' ? `goto ${r.op.frame}` : r.op.op));
  }
}

const PARAMS = { seed: 1 } as unknown as Params;

function frameOf(frame: number): FrameData {
  const none = new Float32Array(0);
  return { frame, positions: new Float32Array([frame]), normals: none, offsets: none, peaks: none, cellEdges: none, valleys: none };
}

/** An acceptance of `request`: the frame it goes to (a goto's, a restore's, else 0). */
function okReply(request: CoreRequest): CoreReply {
  const op = request.op;
  const frame = op.op === 'goto' || op.op === 'restore' ? op.frame : 0;
  return { id: request.id, ok: true, frame: frameOf(frame) };
}

function setup(supersedeAfterMs = 400) {
  const workers: FakeWorker[] = [];
  const failures: string[] = [];
  let now = 0;
  const client = new CoreClient({
    createWorker: () => {
      const worker = new FakeWorker();
      workers.push(worker);
      return worker;
    },
    onFailure: (message) => failures.push(message),
    supersedeAfterMs,
    now: () => now,
  });
  return { client, workers, failures, advance: (ms: number) => (now += ms) };
}

function recorded<T>(promise: Promise<Outcome<T>>): { outcome?: Outcome<T> } {
  const box: { outcome?: Outcome<T> } = {};
  void promise.then((outcome) => (box.outcome = outcome));
  return box;
}

describe('core client', () => {
  it('asks for the latest frame wanted when the frame in flight is answered, skipping those between', async () => {
    const { client, workers } = setup();
    const worker = workers[0];
    client.wantFrame(1);
    client.wantFrame(2);
    client.wantFrame(3);
    expect(worker.ops()).toEqual(['goto 1']);
    worker.answer();
    await Promise.resolve();
    expect(worker.ops()).toEqual(['goto 1', 'goto 3']);
    expect(client.frame).toBe(1);
    worker.answer();
    expect(client.frame).toBe(3);
    // The frame shown again: nothing to compute.
    client.wantFrame(3);
    expect(worker.ops()).toEqual(['goto 1', 'goto 3']);
  });

  it('supersedes a frame request that has run too long while a newer frame is wanted: a fresh worker restores the scene there', async () => {
    const { client, workers, advance } = setup(400);
    const first = workers[0];
    const opened = recorded(client.open(PARAMS));
    first.answer();
    await Promise.resolve();
    expect(opened.outcome?.kind).toBe('done');
    const seek = recorded(client.request({ op: 'goto', frame: 120 }));
    client.wantFrame(200);
    // 399 ms: cheaper to let it finish than to restart (the threshold).
    advance(399);
    expect(client.supersedeStale(false)).toBe(false);
    expect(first.terminated).toBe(false);
    advance(1);
    expect(client.supersedeStale(false)).toBe(true);
    await Promise.resolve();
    expect(first.terminated).toBe(true);
    expect(seek.outcome).toEqual({ kind: 'superseded' });
    const fresh = workers[1];
    expect(fresh.sent.map((r) => r.op)).toEqual([{ op: 'restore', ops: [{ op: 'open', params: PARAMS }], frame: 200 }]);
    // A late answer of the terminated worker changes nothing.
    first.emit('message', { data: okReply(first.sent[1]) });
    fresh.answer();
    expect(client.frame).toBe(200);
  });

  it('supersedes a parameter change only for a newer one, and keeps the requests behind it', async () => {
    const { client, workers, advance } = setup(400);
    const first = workers[0];
    void client.open(PARAMS);
    first.answer();
    const edit = recorded(client.request({ op: 'setParams', params: { seed: 2 } as unknown as Params }));
    const hash = recorded(client.request<string>({ op: 'frameHash', frames: 3 }));
    advance(1000);
    expect(client.supersedeStale(false)).toBe(false); // no newer edit waits: the edit is not stale
    expect(client.supersedeStale(true)).toBe(true);
    await Promise.resolve();
    expect(edit.outcome).toEqual({ kind: 'superseded' });
    const fresh = workers[1];
    // The superseded edit never reaches the fresh worker; the frameHash behind it does.
    expect(fresh.sent.map((r) => r.op.op)).toEqual(['restore', 'frameHash']);
    fresh.answer();
    fresh.answer((r) => ({ id: r.id, ok: true, frame: frameOf(0), result: 'abc' }));
    await Promise.resolve();
    expect(hash.outcome).toEqual({ kind: 'done', result: 'abc' });
  });

  it('replays only what decides the scene: consecutive edits and paints collapse, an edit right after open joins it', async () => {
    const { client, workers, advance } = setup(400);
    const worker = workers[0];
    const p = (seed: number) => ({ seed }) as unknown as Params;
    const cape = { positions: new Float32Array(3), normals: null, uvs: new Float32Array(2), indices: new Uint32Array(3) };
    const ops: CoreOp[] = [
      { op: 'open', params: p(1) },
      { op: 'setParams', params: p(2) },
      { op: 'setCape', cape },
      { op: 'setParams', params: p(3) },
      { op: 'setParams', params: p(4) },
      { op: 'setPaint', pins: new Uint8Array([1]), response: new Float32Array([1]) },
      { op: 'setPaint', pins: new Uint8Array([0]), response: new Float32Array([0.5]) },
    ];
    for (const op of ops) {
      void client.request(op);
      worker.answer();
    }
    // A refused edit is not part of the scene.
    void client.request({ op: 'setParams', params: p(99) });
    worker.answer((r) => ({ id: r.id, ok: false, error: { field: 'seed', message: 'seed: no' } }));
    void client.request({ op: 'goto', frame: 9 });
    client.wantFrame(10);
    advance(500);
    expect(client.supersedeStale(false)).toBe(true);
    await Promise.resolve();
    const restore = workers[1].sent[0].op;
    expect(restore).toEqual({ op: 'restore', ops: [{ op: 'open', params: p(2) }, ops[2], ops[4], ops[6]], frame: 10 });
  });

  it('keeps what the page shows when the core refuses, and says why', async () => {
    const { client, workers } = setup();
    const worker = workers[0];
    void client.request({ op: 'goto', frame: 4 });
    worker.answer();
    const refused = recorded(client.request({ op: 'setParams', params: PARAMS }));
    worker.answer((r) => ({ id: r.id, ok: false, error: { field: 'pinRadius', message: 'pinRadius: below 0' } }));
    await Promise.resolve();
    expect(refused.outcome).toEqual({ kind: 'refused', error: { field: 'pinRadius', message: 'pinRadius: below 0' } });
    expect(client.frame).toBe(4);
    expect(Array.from(client.positions())).toEqual([4]);
  });

  it('ends with one message when the core traps: what was waiting fails, later requests fail at once', async () => {
    const { client, workers, failures } = setup();
    const worker = workers[0];
    const trapped = recorded(client.request({ op: 'trap' }));
    const behind = recorded(client.request({ op: 'goto', frame: 1 }));
    worker.answer((r) => ({ id: r.id, fatal: 'The core stopped (unreachable).' }));
    await Promise.resolve();
    expect(failures).toEqual(['The core stopped (unreachable).']);
    expect(trapped.outcome).toEqual({ kind: 'failed' });
    expect(behind.outcome).toEqual({ kind: 'failed' });
    expect(worker.terminated).toBe(true);
    expect(await client.request({ op: 'frameHash', frames: 1 })).toEqual({ kind: 'failed' });
    expect(client.failed).toBe('The core stopped (unreachable).');
  });

  it('ends with one message when the worker itself fails (an error event)', () => {
    const { client, workers, failures } = setup();
    workers[0].emit('error', new Event('error'));
    workers[0].emit('error', new Event('error'));
    expect(failures).toEqual(['The core worker stopped.']);
    expect(client.failed).toBe('The core worker stopped.');
  });

  it('reports what the worker runs and for how long', () => {
    const { client, advance } = setup();
    expect(client.busy()).toBeUndefined();
    void client.request({ op: 'goto', frame: 7 });
    advance(250);
    expect(client.busy()).toEqual({ op: { op: 'goto', frame: 7 }, ms: 250 });
  });
});
