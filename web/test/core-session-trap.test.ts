// A trap in the core (a panic aborts in wasm) ends the worker's session: it answers `fatal` to
// that request and every later one, and never calls the trapped instance again. Its own file:
// the trap leaves this file's wasm instance unusable.
import { beforeAll, describe, expect, it } from 'vitest';
import { defaultParams } from '../src/core/billow';
import { CoreSession } from '../src/core/core-session';
import { loadTestCore } from './load-core';

beforeAll(() => loadTestCore());

describe('a trap in the core', () => {
  it('is fatal to the session: a message, and no call into the core after it', async () => {
    const session = new CoreSession({ allowTrap: true });
    expect(await session.handle({ id: 1, op: { op: 'open', params: defaultParams() } })).toMatchObject({ ok: true });
    const trapped = await session.handle({ id: 2, op: { op: 'trap' } });
    expect(Object.keys(trapped).sort()).toEqual(['fatal', 'id']);
    const { fatal } = trapped as { fatal: string };
    expect(fatal).toContain('The core stopped');
    expect(await session.handle({ id: 3, op: { op: 'goto', frame: 1 } })).toEqual({ id: 3, fatal });
  });
});
