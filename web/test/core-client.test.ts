// The page's side of the core worker (core-client.ts) with a stand-in worker: frames are coalesced
// (the one running and the newest wanted, never a queue), a superseded request ends `superseded`
// and the latest frame wanted follows, a refusal keeps what the page shows, progress is reported,
// and a trap or a worker error ends the client with one message.
import { describe, expect, it } from 'vitest';
import type { Params } from '../src/core/billow';
import { CoreClient } from '../src/core/core-client';
import type { Outcome, WorkerLike } from '../src/core/core-client';
import type { CoreReply, CoreRequest, FrameData } from '../src/core/core-protocol';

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
  return {
    frame,
    positions: new Float32Array([frame]),
    normals: none,
    offsets: none,
    peaks: none,
    peakKeys: new Float64Array(0),
    cellEdges: none,
    valleys: none,
    posedCapsules: none,
    skinning: none,
  };
}

/** An acceptance of `request`: the frame it goes to (a goto's, a restore's, else 0). */
function okReply(request: CoreRequest): CoreReply {
  const op = request.op;
  const frame = op.op === 'goto' ? op.frame : 0;
  return { id: request.id, ok: true, frame: frameOf(frame) };
}

function setup() {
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
  it('keeps the frame running and the newest wanted in flight, skipping those between', async () => {
    const { client, workers } = setup();
    const worker = workers[0];
    for (const frame of [1, 2, 3, 4]) client.wantFrame(frame);
    // The second request in flight lets the worker supersede the first (core-session.ts).
    expect(worker.ops()).toEqual(['goto 1', 'goto 2']);
    worker.answer();
    await Promise.resolve();
    expect(client.frame).toBe(1);
    expect(worker.ops()).toEqual(['goto 1', 'goto 2', 'goto 4']);
    worker.answer();
    worker.answer();
    expect(client.frame).toBe(4);
    // The frame shown and asked for again: nothing to compute.
    client.wantFrame(4);
    expect(worker.ops()).toEqual(['goto 1', 'goto 2', 'goto 4']);
  });

  it('ends a superseded request `superseded`, keeps the frame shown, and asks for the latest wanted next', async () => {
    const { client, workers } = setup();
    const worker = workers[0];
    client.wantFrame(10);
    const first = recorded(client.request({ op: 'goto', frame: 120 }));
    client.wantFrame(200);
    worker.answer();
    expect(client.frame).toBe(10);
    worker.answer((r) => ({ id: r.id, superseded: true }));
    await Promise.resolve();
    expect(first.outcome).toEqual({ kind: 'superseded' });
    expect(client.frame).toBe(10);
    expect(worker.ops()).toEqual(['goto 10', 'goto 120', 'goto 200']);
    worker.answer();
    expect(client.frame).toBe(200);
  });

  it('reports what the worker runs, for how long and how far its seek is', () => {
    const { client, workers, advance } = setup();
    expect(client.busy()).toBeUndefined();
    void client.request({ op: 'goto', frame: 7 });
    advance(250);
    expect(client.busy()).toEqual({ op: { op: 'goto', frame: 7 }, ms: 250 });
    const id = workers[0].sent[0].id;
    workers[0].emit('message', { data: { id, progress: 0.4 } });
    expect(client.busy()).toEqual({ op: { op: 'goto', frame: 7 }, ms: 250, progress: 0.4 });
    // Progress is not an answer: the request is still in flight.
    expect(client.framesInFlight).toBe(1);
    workers[0].answer();
    expect(client.busy()).toBeUndefined();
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
});
