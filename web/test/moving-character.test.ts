// The character's clip through the worker's session with the real wasm core: the mannequin offers
// its walk, a frame of the walk carries the posed body (the capsules the standing mannequin is built
// from, moved rigidly), the cape rides it, a link's unknown clip is repaired with a notice naming
// the field, and a refused clip keeps the scene.
import { beforeAll, describe, expect, it } from 'vitest';
import { Billow, defaultParams, validateParams } from '../src/core/billow';
import type { Params } from '../src/core/billow';
import { CoreSession } from '../src/core/core-session';
import { decodeLink } from '../src/links/decode-link';
import { encodeLink } from '../src/links/link-v1';
import { repairParams } from '../src/links/repair-params';
import { loadTestCore } from './load-core';
import { accepted, ask } from './session-helpers';

beforeAll(() => loadTestCore());

const walking = (): Params => ({ ...defaultParams(), clip: 'Walk' });

/** The length of each capsule's axis and its radius (what a rigid motion keeps). */
function shapes(capsules: Float32Array): number[] {
  const out: number[] = [];
  for (let i = 0; i + 6 < capsules.length; i += 7) {
    out.push(
      Math.hypot(capsules[i + 3] - capsules[i], capsules[i + 4] - capsules[i + 1], capsules[i + 5] - capsules[i + 2]),
      capsules[i + 6],
    );
  }
  return out;
}

describe('the character’s clip', () => {
  it('lists the mannequin’s walk, and a frame of it carries the posed body; standing carries none', async () => {
    const session = new CoreSession();
    const open = await accepted(ask(session, { op: 'open', params: defaultParams() }));
    expect(open.state!.clips).toEqual([{ name: 'Walk', duration: 1, looping: true }]);
    expect(open.frame.posedCapsules.length).toBe(0);
    const rest = open.state!.bodyCapsules;
    const standing = open.frame.positions;
    expect(open.state!.params.clip).toBe('');

    const walk = await accepted(ask(session, { op: 'setParams', params: walking() }));
    expect(walk.state!.params.clip).toBe('Walk');
    const posed = walk.frame.posedCapsules;
    expect(posed.length).toBe(rest.length);
    // Each capsule keeps its length and radius; the body has moved.
    shapes(posed).forEach((x, i) => expect(x).toBeCloseTo(shapes(rest)[i], 5));
    expect(posed.some((x, i) => Math.abs(x - rest[i]) > 1e-3)).toBe(true);
    expect(walk.frame.positions.some((x, i) => Math.abs(x - standing[i]) > 1e-3)).toBe(true);

    // Another frame of the walk poses the body differently.
    const later = await accepted(ask(session, { op: 'goto', frame: 15 }));
    expect(later.frame.posedCapsules.some((x, i) => Math.abs(x - posed[i]) > 1e-3)).toBe(true);

    // Standing again: no posed body.
    const still = await accepted(ask(session, { op: 'setParams', params: defaultParams() }));
    expect(still.frame.posedCapsules.length).toBe(0);
  });

  it('refuses an unknown clip with the field to blame and keeps the walk', async () => {
    const session = new CoreSession();
    await accepted(ask(session, { op: 'open', params: walking() }));
    const refused = await ask(session, { op: 'setParams', params: { ...walking(), clip: 'Run' } });
    expect('ok' in refused && refused.ok).toBe(false);
    const error = (refused as { error: { field: string | null; message: string } }).error;
    expect(error.field).toBe('clip');
    expect(error.message).toContain('no clip named "Run"');
    const frame = await accepted(ask(session, { op: 'goto', frame: 3 }));
    expect(frame.frame.posedCapsules.length).toBeGreaterThan(0);
  });

  it('keeps the clip in a link, and repairs a link’s unknown clip with a notice naming the field', () => {
    const defaults = defaultParams();
    const hash = encodeLink(walking());
    expect(hash).toContain('&clip=Walk');
    expect(decodeLink(hash, { defaults, validate: validateParams }).params.clip).toBe('Walk');
    const bad = decodeLink(hash.replace('clip=Walk', 'clip=Run'), { defaults, validate: validateParams });
    const notices = [...bad.notices];
    const repaired = repairParams(bad.params, validateParams, defaults, notices);
    expect(repaired.clip).toBe('');
    expect(notices.some((n) => n.field === 'clip' && n.message.includes('no clip named "Run"'))).toBe(true);
    // The rest of the link holds.
    expect(repaired.emitters).toEqual(walking().emitters);
  });
});

describe('what an export skinned to the rig reads', () => {
  it('gives the rig, the cape’s skin, the pose and the places before skinning while the walk plays', () => {
    const billow = new Billow(walking());
    const n = billow.vertexCount;
    const rig = billow.rig()!;
    expect(rig.joints.length).toBe(19);
    expect(rig.joints[0]).toMatchObject({ name: 'hips', parent: -1 });
    expect(rig.inverseBinds.length).toBe(16 * 19);
    expect(rig.capsuleJoints.length).toBe(billow.bodyCapsules().length / 7);
    expect(billow.capeSkinJoints().length).toBe(4 * n);
    const weights = billow.capeSkinWeights();
    for (let v = 0; v < n; v += 97) expect(weights[4 * v] + weights[4 * v + 1] + weights[4 * v + 2] + weights[4 * v + 3]).toBeCloseTo(1, 6);
    billow.seek(7);
    expect(billow.jointLocals().length).toBe(10 * 19);
    expect(billow.unposedPositions().length).toBe(3 * n);
    billow.setParams(defaultParams());
    expect(billow.jointLocals().length).toBe(0);
    expect(billow.unposedPositions().length).toBe(0);
    // The rig is the mannequin's whether or not a clip plays.
    expect(billow.rig()?.joints.length).toBe(19);
    billow.dispose();
  });
});
