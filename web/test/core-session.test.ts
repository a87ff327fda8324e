// The core worker's body (core-session.ts) in Node with the real wasm core: what it answers, that a
// frame is the same whether it is stepped to or sought, that a scene rebuilt from the log of its
// accepted changes (what a fresh worker does when a request is superseded) gives the same frames,
// and that a refusal keeps the scene.
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { beforeAll, describe, expect, it } from 'vitest';
import { defaultParams } from '../src/core/billow';
import type { Params } from '../src/core/billow';
import type { CoreOp, CoreReply, SceneOp } from '../src/core/core-protocol';
import { CoreSession, transferablesOf } from '../src/core/core-session';
import { loadTestCore } from './load-core';

const GOLDEN_PATH = fileURLToPath(new URL('../../core-rs/tests/golden/default_120.hash', import.meta.url));

beforeAll(() => loadTestCore());

let nextId = 1;
function ask(session: CoreSession, op: CoreOp): CoreReply {
  return session.handle({ id: nextId++, op });
}

function accepted(reply: CoreReply): Extract<CoreReply, { ok: true }> {
  if (!('ok' in reply) || !reply.ok) throw new Error(`not accepted: ${JSON.stringify(reply)}`);
  return reply;
}

/** The default scene with smoothing in time on, so a seek computes 6r + 1 raw frames and a step one. */
function smoothed(): Params {
  return { ...defaultParams(), timeSmoothing: 0.2 };
}

describe('core session', () => {
  it('opens with frame 0, the template and the state; the default scene hashes to the golden value', () => {
    const session = new CoreSession(false);
    const opened = accepted(ask(session, { op: 'open', params: defaultParams() }));
    expect(opened.frame.frame).toBe(0);
    expect(opened.template?.vertexCount).toBeGreaterThan(0);
    // Every array of a vertex has one entry (or three) per vertex.
    const vertices = opened.template!.vertexCount;
    expect(opened.frame.positions.length).toBe(3 * vertices);
    expect(opened.state?.deformability.length).toBe(vertices);
    const golden = readFileSync(GOLDEN_PATH, 'utf8').trim();
    // The worker's core is the same core: the golden hash of 120 default frames (never re-blessed).
    expect(accepted(ask(session, { op: 'frameHash', frames: 120 })).result).toBe(golden);
  });

  it('steps to a frame just ahead and seeks otherwise: the same frame, bit for bit', () => {
    const stepped = new CoreSession(false);
    accepted(ask(stepped, { op: 'open', params: smoothed() }));
    const byStep = accepted(ask(stepped, { op: 'goto', frame: 3 })).frame;
    const sought = new CoreSession(false);
    accepted(ask(sought, { op: 'open', params: smoothed() }));
    accepted(ask(sought, { op: 'goto', frame: 40 }));
    const bySeek = accepted(ask(sought, { op: 'goto', frame: 3 })).frame;
    expect(bySeek.frame).toBe(3);
    expect(Array.from(bySeek.positions)).toEqual(Array.from(byStep.positions));
    expect(Array.from(bySeek.peaks)).toEqual(Array.from(byStep.peaks));
  });

  it('rebuilds the same scene from the log of accepted changes (a restore)', () => {
    const log: SceneOp[] = [
      { op: 'open', params: smoothed() },
      { op: 'setParams', params: { ...smoothed(), seed: 7, pinRadius: 0.25 } },
    ];
    const original = new CoreSession(false);
    for (const op of log) accepted(ask(original, op));
    const shown = accepted(ask(original, { op: 'goto', frame: 17 })).frame;
    const fresh = new CoreSession(false);
    const restored = accepted(ask(fresh, { op: 'restore', ops: log, frame: 17 }));
    expect(restored.frame.frame).toBe(17);
    expect(Array.from(restored.frame.positions)).toEqual(Array.from(shown.positions));
    expect(restored.state?.params.seed).toBe(7);
    expect(accepted(ask(fresh, { op: 'frameHash', frames: 30 })).result).toBe(
      accepted(ask(original, { op: 'frameHash', frames: 30 })).result,
    );
  });

  it('refuses a bad change with the field to blame and keeps the scene', () => {
    const session = new CoreSession(false);
    accepted(ask(session, { op: 'open', params: defaultParams() }));
    const before = accepted(ask(session, { op: 'goto', frame: 5 })).frame;
    const refused = ask(session, { op: 'setParams', params: { ...defaultParams(), pinRadius: -1 } });
    expect(refused).toMatchObject({ ok: false, error: { field: 'pinRadius' } });
    const after = accepted(ask(session, { op: 'frameHash', frames: 1 }));
    expect(after.frame.frame).toBe(5);
    expect(Array.from(after.frame.positions)).toEqual(Array.from(before.positions));
  });

  it('refuses the trap outside test builds, and names what it needs before a scene is open', () => {
    const session = new CoreSession(false);
    const trap = ask(session, { op: 'trap' });
    expect('ok' in trap && !trap.ok && trap.error.message).toContain('only test builds');
    const early = ask(session, { op: 'goto', frame: 1 });
    expect('ok' in early && !early.ok && early.error.message).toContain('open one first');
  });

  it('lists each buffer of a reply once for the transfer', () => {
    const session = new CoreSession(false);
    const reply = accepted(ask(session, { op: 'open', params: defaultParams() }));
    const buffers = transferablesOf(reply);
    // Frame (6), state (4), template (5 + the boundary's loops): each a fresh copy with its own buffer.
    expect(buffers.length).toBe(6 + 4 + 5 + reply.template!.boundary.length);
    expect(new Set(buffers).size).toBe(buffers.length);
  });
});
