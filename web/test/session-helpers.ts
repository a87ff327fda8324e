// Requests to a CoreSession as the worker makes them, for the tests that drive the session directly.
import type { CoreOp, CoreReply, CoreRequest } from '../src/core/core-protocol';
import type { CoreSession } from '../src/core/core-session';

let nextId = 1;

/** Hands `op` to the session with `waiting` as the requests behind it; its progress reports go into `progress`. */
export function ask(session: CoreSession, op: CoreOp, waiting: CoreRequest[] = [], progress: number[] = []): Promise<CoreReply> {
  return session.handle({ id: nextId++, op }, { waiting: () => waiting, progress: (done) => progress.push(done) });
}

/** The reply, which must be an acceptance. */
export async function accepted(reply: Promise<CoreReply>): Promise<Extract<CoreReply, { ok: true }>> {
  const answer = await reply;
  if (!('ok' in answer) || !answer.ok) throw new Error(`not accepted: ${JSON.stringify(answer)}`);
  return answer;
}
