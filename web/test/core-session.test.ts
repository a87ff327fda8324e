// The core worker's body (core-session.ts) in Node with the real wasm core: what it answers, that a
// frame is the same whether it is stepped to, sought, or sought in slices, that a seek superseded
// by the request behind it leaves the same frames as if it had never run, and that a refusal keeps
// the scene.
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { beforeAll, describe, expect, it } from 'vitest';
import { defaultParams } from '../src/core/billow';
import type { Params } from '../src/core/billow';
import type { CoreRequest } from '../src/core/core-protocol';
import { CoreSession, transferablesOf } from '../src/core/core-session';
import type { CoreSessionOptions } from '../src/core/core-session';
import { loadTestCore } from './load-core';
import { accepted, ask } from './session-helpers';

const GOLDEN_PATH = fileURLToPath(new URL('../../core-rs/tests/golden/default_120.hash', import.meta.url));

beforeAll(() => loadTestCore());

/** The default scene with smoothing in time on, so a seek computes 6r + 1 raw frames and a step one. */
function smoothed(): Params {
  return { ...defaultParams(), timeSmoothing: 0.2 };
}

/** A session whose seeks compute one raw frame per slice and may be superseded at once (no clock involved). */
function slicing(options: Partial<CoreSessionOptions> = {}): CoreSession {
  return new CoreSession({ sliceMs: 0, supersedeAfterMs: 0, ...options });
}

async function opened(params: Params, session = new CoreSession()): Promise<CoreSession> {
  await accepted(ask(session, { op: 'open', params }));
  return session;
}

describe('core session', () => {
  it('opens with frame 0, the template and the state; the default scene hashes to the golden value', async () => {
    const session = new CoreSession();
    const open = await accepted(ask(session, { op: 'open', params: defaultParams() }));
    expect(open.frame.frame).toBe(0);
    const vertices = open.template!.vertexCount;
    // Every array of a vertex has one entry (or three) per vertex.
    expect(open.frame.positions.length).toBe(3 * vertices);
    expect(open.state?.deformability.length).toBe(vertices);
    const golden = readFileSync(GOLDEN_PATH, 'utf8').trim();
    // The worker's core is the same core: the golden hash of 120 default frames (never re-blessed).
    expect((await accepted(ask(session, { op: 'frameHash', frames: 120 }))).result).toBe(golden);
  });

  it('steps to a frame just ahead, seeks in slices otherwise: the same frame, bit for bit', async () => {
    const stepped = await opened(smoothed());
    const byStep = (await accepted(ask(stepped, { op: 'goto', frame: 3 }))).frame;
    const sought = await opened(smoothed(), slicing());
    await accepted(ask(sought, { op: 'goto', frame: 40 }));
    const progress: number[] = [];
    const bySeek = (await accepted(ask(sought, { op: 'goto', frame: 3 }, [], progress))).frame;
    expect(bySeek.frame).toBe(3);
    expect(Array.from(bySeek.positions)).toEqual(Array.from(byStep.positions));
    expect(Array.from(bySeek.peaks)).toEqual(Array.from(byStep.peaks));
    // One raw frame per slice: progress rises through (0, 1) before the answer.
    expect(progress.length).toBeGreaterThan(1);
    expect(progress.every((p, i) => p > 0 && p < 1 && (i === 0 || p > progress[i - 1]))).toBe(true);
  });

  it('drops a seek when a frame request waits behind it; the next frame is as if it never ran', async () => {
    const session = await opened(smoothed(), slicing());
    const behind: CoreRequest = { id: 999, op: { op: 'goto', frame: 90 } };
    expect(await ask(session, { op: 'goto', frame: 60 }, [behind])).toMatchObject({ superseded: true });
    const shown = await accepted(session.handle(behind));
    const reference = await opened(smoothed());
    const direct = await accepted(ask(reference, { op: 'goto', frame: 90 }));
    expect(shown.frame.frame).toBe(90);
    expect(Array.from(shown.frame.positions)).toEqual(Array.from(direct.frame.positions));
    // Stepping on from there is exact too (the dropped seek left no partial sums behind).
    const next = await accepted(ask(session, { op: 'goto', frame: 91 }));
    const directNext = await accepted(ask(reference, { op: 'goto', frame: 91 }));
    expect(Array.from(next.frame.positions)).toEqual(Array.from(directNext.frame.positions));
  });

  it('lets a seek finish when it has run less than supersedeAfterMs', async () => {
    const session = await opened(smoothed(), slicing({ supersedeAfterMs: 60_000 }));
    const behind: CoreRequest = { id: 998, op: { op: 'goto', frame: 90 } };
    expect((await accepted(ask(session, { op: 'goto', frame: 60 }, [behind]))).frame.frame).toBe(60);
  });

  it('drops a parameter change when newer parameters wait behind it, and ends on theirs', async () => {
    const session = await opened(smoothed(), slicing());
    await accepted(ask(session, { op: 'goto', frame: 30 }));
    const newer: CoreRequest = { id: 997, op: { op: 'setParams', params: { ...smoothed(), seed: 8 } } };
    expect(await ask(session, { op: 'setParams', params: { ...smoothed(), seed: 7 } }, [newer])).toMatchObject({ superseded: true });
    const after = await accepted(session.handle(newer));
    const reference = await opened({ ...smoothed(), seed: 8 });
    const direct = await accepted(ask(reference, { op: 'goto', frame: 30 }));
    expect(after.state?.params.seed).toBe(8);
    expect(Array.from(after.frame.positions)).toEqual(Array.from(direct.frame.positions));
  });

  it('after a dropped parameter change and a refused one, the last accepted parameters hold', async () => {
    const session = await opened(smoothed(), slicing());
    const before = await accepted(ask(session, { op: 'goto', frame: 12 }));
    const refusedNext: CoreRequest = { id: 996, op: { op: 'setParams', params: { ...smoothed(), pinRadius: -1 } } };
    expect(await ask(session, { op: 'setParams', params: { ...smoothed(), seed: 5 } }, [refusedNext])).toMatchObject({
      superseded: true,
    });
    expect(await session.handle(refusedNext)).toMatchObject({ ok: false, error: { field: 'pinRadius' } });
    const now = await accepted(ask(session, { op: 'frameHash', frames: 1 }));
    expect(now.frame.frame).toBe(12);
    expect(Array.from(now.frame.positions)).toEqual(Array.from(before.frame.positions));
    const params = await accepted(ask(session, { op: 'setPaint', pins: new Uint8Array(0), response: new Float32Array(0) }));
    expect(params.state?.params.seed).toBe(smoothed().seed);
  });

  it('refuses a bad change with the field to blame and keeps the scene', async () => {
    const session = await opened(defaultParams());
    const before = await accepted(ask(session, { op: 'goto', frame: 5 }));
    const refused = await ask(session, { op: 'setParams', params: { ...defaultParams(), pinRadius: -1 } });
    expect(refused).toMatchObject({ ok: false, error: { field: 'pinRadius' } });
    const after = await accepted(ask(session, { op: 'frameHash', frames: 1 }));
    expect(after.frame.frame).toBe(5);
    expect(Array.from(after.frame.positions)).toEqual(Array.from(before.frame.positions));
  });

  it('refuses the trap outside test builds, and names what it needs before a scene is open', async () => {
    const session = new CoreSession();
    const trap = await ask(session, { op: 'trap' });
    expect('ok' in trap && !trap.ok && trap.error.message).toContain('only test builds');
    const early = await ask(session, { op: 'goto', frame: 1 });
    expect('ok' in early && !early.ok && early.error.message).toContain('open one first');
  });

  it('lists each buffer of a reply once for the transfer', async () => {
    const reply = await accepted(ask(new CoreSession(), { op: 'open', params: defaultParams() }));
    const buffers = transferablesOf(reply);
    // Frame (9), state (5), template (5 + the boundary's loops): each a fresh copy with its own buffer.
    expect(buffers.length).toBe(9 + 5 + 5 + reply.template!.boundary.length);
    expect(new Set(buffers).size).toBe(buffers.length);
  });

  it('names, with each change of parameters, the crest edits whose peak is not alive at their frame', async () => {
    const session = await opened(defaultParams());
    const edit = { emitter: 0, peak: 1_000_000_000, frame: 30, blend: 12, offset: [0.1, 0], height: 0, weight: 0 };
    const edited = { ...defaultParams(), crestEdits: [edit] } as unknown as Params;
    const missing = await accepted(ask(session, { op: 'setParams', params: edited }));
    expect(Array.from(missing.state!.missingCrestEdits)).toEqual([0]);
    const cleared = await accepted(ask(session, { op: 'setParams', params: defaultParams() }));
    expect(Array.from(cleared.state!.missingCrestEdits)).toEqual([]);
  });
});
