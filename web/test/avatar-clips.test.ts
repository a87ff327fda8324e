// An imported avatar's clips through the worker's session with the real wasm core: the fixture's
// Body (fixtures/make-rig.ts) as the avatar, its rig given after setAvatar, its clips listed and
// played. Over the whole Walk: no cape vertex inside the posed capsules, the pinned vertices on
// their bones, the frame's skinning matrices equal to the rig's own, a loop closing bit for bit; a
// refused rig keeps the clips there were; the bake command's --clip.
import { mkdtempSync, rmSync } from 'node:fs';
import { readFile, writeFile } from 'node:fs/promises';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { setAvatarRig, rigOfImported } from '../src/core/avatar-rig';
import { Billow, defaultParams, paramLimits, validateParams } from '../src/core/billow';
import type { Params } from '../src/core/billow';
import type { FrameData } from '../src/core/core-protocol';
import { CoreSession } from '../src/core/core-session';
import type { ImportedMesh } from '../src/import/imported-mesh';
import { readGltf } from '../src/import/read-gltf';
import { decodeLink } from '../src/links/decode-link';
import { runExportRequest } from '../src/export/run-export-request';
import type { ExportWorkerResponse } from '../src/export/run-export-request';
import { bake, validateGlb } from './export-helpers';
import { makeRigGlb, WALK_DURATION } from './fixtures/make-rig';
import { loadTestCore } from './load-core';
import { accepted, ask } from './session-helpers';

const FPS = 30;
const WALK_FRAMES = WALK_DURATION * FPS;

let body: ImportedMesh;
let glb: Uint8Array;
const dir = mkdtempSync(join(tmpdir(), 'billow-avatar-clips-'));

beforeAll(async () => {
  loadTestCore();
  glb = await makeRigGlb();
  body = (await readGltf(glb, 'rig.glb')).find((m) => m.name === 'Body')!;
});
afterAll(() => rmSync(dir, { recursive: true, force: true }));

const standing = (): Params => ({ ...defaultParams(), frameRate: FPS, resolution: 2500 });

/** A session with the fixture's Body as the avatar (the default cape fitted to it, as the app does) and its rig. */
async function sessionOnBody(params: Params = standing()): Promise<CoreSession> {
  const session = new CoreSession();
  await accepted(ask(session, { op: 'open', params }));
  await accepted(ask(session, { op: 'setAvatar', positions: body.positions, indices: body.indices, joints: body.joints ?? [] }));
  await accepted(ask(session, { op: 'setAvatarRig', rig: body.rig!, positions: body.positions, indices: body.indices }));
  await accepted(ask(session, { op: 'avatarFitDefaultCape' }));
  return session;
}

/** The same scene in a Billow of its own, for what the session does not send (the cape's skin, the unposed places). */
function billowOnBody(params: Params): Billow {
  const billow = new Billow({ ...params, clip: '' });
  billow.setAvatar(body.positions, body.indices, body.joints ?? []);
  setAvatarRig(billow, body.rig!, body.positions, body.indices);
  billow.avatarFitDefaultCape();
  billow.setParams(params);
  return billow;
}

/** Signed distance from p to the union of capsules (stride 7: a, b, radius). */
function capsuleDistance(capsules: Float32Array, x: number, y: number, z: number): number {
  let best = Infinity;
  for (let i = 0; i + 6 < capsules.length; i += 7) {
    const [ax, ay, az, bx, by, bz, r] = capsules.subarray(i, i + 7);
    const [dx, dy, dz] = [bx - ax, by - ay, bz - az];
    const len2 = dx * dx + dy * dy + dz * dz;
    const t = len2 > 0 ? Math.min(1, Math.max(0, ((x - ax) * dx + (y - ay) * dy + (z - az) * dz) / len2)) : 0;
    best = Math.min(best, Math.hypot(x - ax - t * dx, y - ay - t * dy, z - az - t * dz) - r);
  }
  return best;
}

/** Σ w_i (S_i · p): a point skinned by four (joint, weight) pairs, as three.js does it. */
function skinPoint(
  m: Float32Array,
  joints: ArrayLike<number>,
  weights: ArrayLike<number>,
  v: number,
  p: ArrayLike<number>,
  out: number[],
): void {
  out[0] = out[1] = out[2] = 0;
  for (let k = 0; k < 4; k++) {
    const w = weights[4 * v + k];
    if (w === 0) continue;
    const s = 16 * joints[4 * v + k];
    for (let r = 0; r < 3; r++) out[r] += w * (m[s + r] * p[0] + m[s + 4 + r] * p[1] + m[s + 8 + r] * p[2] + m[s + 12 + r]);
  }
}

describe('an imported avatar’s clips through the core session', () => {
  it('lists the rig’s clips once the rig is given; standing frames carry no pose', async () => {
    const session = new CoreSession();
    await accepted(ask(session, { op: 'open', params: standing() }));
    const avatar = await accepted(
      ask(session, { op: 'setAvatar', positions: body.positions, indices: body.indices, joints: body.joints ?? [] }),
    );
    expect(avatar.state!.clips).toEqual([]);
    const rigged = await accepted(ask(session, { op: 'setAvatarRig', rig: body.rig!, positions: body.positions, indices: body.indices }));
    const clips = [
      { name: 'Walk', duration: 1, looping: true },
      { name: 'Idle', duration: 2, looping: true },
    ];
    expect(rigged.result).toEqual(clips);
    expect(rigged.state!.clips).toEqual(clips);
    expect(rigged.frame.skinning.length).toBe(0);
    expect(rigged.frame.posedCapsules.length).toBe(0);
    // A new avatar drops the rig (the character stands).
    const again = await accepted(ask(session, { op: 'setAvatar', positions: body.positions, indices: body.indices, joints: [] }));
    expect(again.state!.clips).toEqual([]);
  });

  it('plays Walk: over the whole clip no cape vertex inside the posed capsules, the pins on their bones, the pose the rig’s own', async () => {
    const params = { ...standing(), clip: 'Walk' };
    const session = await sessionOnBody();
    const walk = await accepted(ask(session, { op: 'setParams', params }));
    expect(walk.state!.params.clip).toBe('Walk');
    const billow = billowOnBody(params);
    const rig = rigOfImported(body.rig!);
    const joints = billow.capeSkinJoints();
    const weights = billow.capeSkinWeights();
    const k = billow.deformability();
    const rest = billow.restPositions();
    const n = billow.vertexCount;
    const pinned = Array.from({ length: n }, (_, v) => v).filter((v) => k[v] === 0);
    expect(pinned.length).toBeGreaterThan(50);
    const worst = { inside: 0, closest: Infinity, pin: 0, matrix: 0, moved: 0 };
    const p: number[] = [0, 0, 0];
    let first: FrameData | undefined;
    for (let f = 0; f < WALK_FRAMES; f++) {
      const frame = (await accepted(ask(session, { op: 'goto', frame: f }))).frame;
      first ??= frame;
      billow.seek(f);
      // The session's frame is the core's, bit for bit.
      expect(frame.positions).toEqual(billow.positions());
      expect(frame.posedCapsules.length % 7).toBe(0);
      expect(frame.posedCapsules.length).toBeGreaterThan(0);
      const capsules = frame.posedCapsules;
      for (let v = 0; v < n; v++) {
        const d = capsuleDistance(capsules, frame.positions[3 * v], frame.positions[3 * v + 1], frame.positions[3 * v + 2]);
        if (d < 0) worst.inside++;
        worst.closest = Math.min(worst.closest, d);
      }
      // The frame's skinning matrices are the rig's at the clip time f / fps.
      const own = rig.skinningMatrices(0, f / FPS);
      expect(frame.skinning.length).toBe(own.length);
      frame.skinning.forEach((x, i) => (worst.matrix = Math.max(worst.matrix, Math.abs(x - own[i]))));
      // A pinned vertex: its place before skinning is its rest position, and it sits where its skin puts it.
      const unposed = billow.unposedPositions();
      for (const v of pinned) {
        for (let c = 0; c < 3; c++) expect(unposed[3 * v + c]).toBe(rest[3 * v + c]);
        skinPoint(frame.skinning, joints, weights, v, rest.subarray(3 * v, 3 * v + 3), p);
        const y = frame.positions.subarray(3 * v, 3 * v + 3);
        worst.pin = Math.max(worst.pin, Math.hypot(y[0] - p[0], y[1] - p[1], y[2] - p[2]));
        worst.moved = Math.max(worst.moved, Math.hypot(y[0] - rest[3 * v], y[1] - rest[3 * v + 1], y[2] - rest[3 * v + 2]));
      }
    }
    console.log(
      `avatar Walk, ${WALK_FRAMES} frames, ${n} vertices (${pinned.length} pinned): ${worst.inside} inside the posed capsules ` +
        `(closest ${(worst.closest * 1000).toFixed(2)} mm); pins off their skin by ${(worst.pin * 1000).toFixed(4)} mm, ` +
        `moving up to ${(worst.moved * 100).toFixed(1)} cm; skinning matrices within ${worst.matrix.toExponential(1)} of the rig's`,
    );
    expect(worst.inside).toBe(0);
    expect(worst.pin).toBeLessThan(1e-3);
    expect(worst.moved).toBeGreaterThan(5e-3);
    expect(worst.matrix).toBeLessThan(1e-5);
    // Standing again: no pose.
    const stand = await accepted(ask(session, { op: 'setParams', params: standing() }));
    expect([stand.frame.skinning.length, stand.frame.posedCapsules.length]).toEqual([0, 0]);
    rig.dispose();
    billow.dispose();
  });

  it('closes a loop of the clip’s length bit for bit: frame T is frame 0, the pose included', async () => {
    const session = await sessionOnBody();
    await accepted(ask(session, { op: 'setParams', params: { ...standing(), clip: 'Walk', loopFrames: WALK_FRAMES } }));
    const zero = (await accepted(ask(session, { op: 'goto', frame: 0 }))).frame;
    const end = (await accepted(ask(session, { op: 'goto', frame: WALK_FRAMES }))).frame;
    expect(end.positions).toEqual(zero.positions);
    expect(end.skinning).toEqual(zero.skinning);
    expect(end.posedCapsules).toEqual(zero.posedCapsules);
    const half = (await accepted(ask(session, { op: 'goto', frame: WALK_FRAMES / 2 }))).frame;
    expect(half.positions).not.toEqual(zero.positions);
  });

  it('plays Idle too, which the mannequin lacks', async () => {
    const session = await sessionOnBody();
    const idle = await accepted(ask(session, { op: 'setParams', params: { ...standing(), clip: 'Idle' } }));
    expect(idle.state!.params.clip).toBe('Idle');
    expect(idle.frame.skinning.length).toBe(16 * body.rig!.names.length);
  });

  it('refuses a rig that does not fit the mesh, naming it; the clips there were stay', async () => {
    const session = await sessionOnBody();
    const rig = body.rig!;
    const short = { ...rig, skinJoints: rig.skinJoints.subarray(4), skinWeights: rig.skinWeights.subarray(4) };
    const refused = await ask(session, { op: 'setAvatarRig', rig: short, positions: body.positions, indices: body.indices });
    expect(refused).toMatchObject({ ok: false, error: { field: 'avatar' } });
    expect(JSON.stringify(refused)).toMatch(/positions: length 900, expected 897/);
    const after = await accepted(ask(session, { op: 'setParams', params: { ...standing(), clip: 'Walk' } }));
    expect(after.state!.clips.map((c) => c.name)).toEqual(['Walk', 'Idle']);
    expect(after.frame.skinning.length).toBe(16 * rig.names.length);
  });
});

describe('a link naming an avatar and its clip', () => {
  const AVATAR = 'a'.repeat(64);
  const options = () => ({ defaults: defaultParams(), limits: paramLimits(), validate: validateParams });

  it('keeps the clip aside, without a notice, when the link names an imported avatar', () => {
    const link = decodeLink(`v=1&clip=Idle&avatar=${AVATAR}&avatarMesh=0`, options());
    expect([link.params.clip, link.avatarClip, link.notices]).toEqual(['', 'Idle', []]);
  });

  it('validates the clip against the mannequin when the link names no avatar', () => {
    const link = decodeLink('v=1&clip=Idle', options());
    expect([link.params.clip, link.avatarClip]).toEqual(['', undefined]);
    expect(link.notices.map((n) => n.field)).toEqual(['clip']);
    expect(decodeLink('v=1&clip=Walk', options()).params.clip).toBe('Walk');
  });
});

describe('the export worker’s request with an imported avatar playing its clip', () => {
  it('bakes the frames the session shows (Idle, which the mannequin lacks), bit for bit', async () => {
    const params = { ...standing(), clip: 'Idle' };
    const posted: ExportWorkerResponse[] = [];
    await runExportRequest(
      { type: 'export', params, options: { format: 'pc2', frameCount: 4, fps: FPS }, scene: { avatar: body } },
      { post: (m) => posted.push(m), signal: new AbortController().signal },
    );
    const done = posted.find((m) => m.type === 'done');
    expect(done, JSON.stringify(posted.filter((m) => m.type === 'error'))).toBeDefined();
    const pc2 = done!.type === 'done' ? done!.result.files.find((f) => f.name.endsWith('.pc2'))!.bytes : new Uint8Array(0);
    const header = new DataView(pc2.buffer, pc2.byteOffset);
    const points = header.getUint32(16, true);
    const session = await sessionOnBody();
    await accepted(ask(session, { op: 'setParams', params }));
    for (let f = 0; f < 4; f++) {
      const shown = (await accepted(ask(session, { op: 'goto', frame: f }))).frame.positions;
      expect(points).toBe(shown.length / 3);
      const baked = new Float32Array(pc2.slice(32 + 12 * points * f, 32 + 12 * points * (f + 1)).buffer);
      expect(baked).toEqual(shown);
    }
  });
});

describe('bake --avatar with --clip', () => {
  it('bakes the avatar playing Walk to a glb glTF-Validator accepts; an unknown clip is refused naming the avatar’s', async () => {
    const avatar = join(dir, 'walker.glb');
    await writeFile(avatar, glb);
    const link = 'http://localhost:5173/#v=1&resolution=2500';
    const out = await bake(
      link,
      '--avatar',
      avatar,
      '--avatar-mesh',
      'Body',
      '--clip',
      'Walk',
      '--format',
      'glb',
      '--frames',
      '8',
      '-o',
      join(dir, 'walk.glb'),
    );
    expect(out.code, out.stderr).toBe(0);
    const baked = new Uint8Array(await readFile(join(dir, 'walk.glb')));
    const report = await validateGlb(baked);
    // The glb's JSON chunk: the avatar's own skeleton, the clip as its animation, the cape skinned to it.
    const json = JSON.parse(
      new TextDecoder().decode(baked.subarray(20, 20 + new DataView(baked.buffer, baked.byteOffset).getUint32(12, true))),
    ) as {
      skins: { joints: number[] }[];
      animations: unknown[];
      nodes: { name?: string }[];
    };
    expect(json.skins.map((skin) => skin.joints.length)).toEqual([body.rig!.names.length]);
    expect(json.animations.length).toBeGreaterThan(0);
    expect(json.nodes.map((node) => node.name)).toEqual(expect.arrayContaining(['Hips', 'Armature']));
    expect(report.issues.messages.filter((m: { severity: number }) => m.severity === 0)).toEqual([]);
    console.log(`bake --clip Walk: ${out.stdout.trim().split('\n').pop()}`);

    const unknown = await bake(
      link,
      '--avatar',
      avatar,
      '--avatar-mesh',
      'Body',
      '--clip',
      'Run',
      '--format',
      'glb',
      '--frames',
      '2',
      '-o',
      join(dir, 'run.glb'),
    );
    expect(unknown.code).not.toBe(0);
    expect(unknown.stderr).toMatch(/--clip Run.*Walk, Idle/);
  }, 240_000);
});
