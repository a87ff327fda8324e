// The default cape fitted to an imported avatar through the real core: from a humanoid skeleton's
// bones where the file has one (the fixture's bones are deliberately not where the mesh's shape
// puts the shoulders), from the mesh's shape otherwise and with the reason, and never inside the
// avatar (checked against the fixture's own ellipsoids, which contain its facets).
import { afterAll, beforeAll, describe, expect, it, vi } from 'vitest';
import { type AvatarFit, Billow, BillowError, defaultParams, loadCore } from '../src/core/billow.js';
import { applyScene, fitNotice } from '../src/import/apply-scene.js';
import type { ImportedMesh } from '../src/import/imported-mesh.js';
import { readMeshFile } from '../src/import/read-mesh-file.js';
import { HUMANOID_JOINTS, HUMANOID_PARTS, makeFixtures } from './fixtures/make-fixtures.js';

// Each avatar's field is built once per setAvatar: seconds on a busy machine.
vi.setConfig({ testTimeout: 120_000, hookTimeout: 180_000 });

let fixtures: Map<string, Uint8Array>;

async function avatar(name: string): Promise<ImportedMesh> {
  return (await readMeshFile([{ name, bytes: fixtures.get(name)! }])).meshes[0];
}

/** A core with the default cape fitted to an avatar by applyScene, and the fit it reported. */
interface Fitted {
  billow: Billow;
  fit: AvatarFit;
}

function fitted(mesh: ImportedMesh): Fitted {
  const billow = new Billow(defaultParams());
  return { billow, fit: applyScene(billow, { avatar: mesh }).avatar!.fit };
}

/** The humanoid by its bones, the same mesh without its skeleton, and the mirrored skeleton. */
let bones: Fitted;
let shape: Fitted;
let mirrored: Fitted;
let humanoid: ImportedMesh;

beforeAll(async () => {
  await loadCore();
  fixtures = await makeFixtures();
  humanoid = await avatar('avatar-humanoid.glb');
  bones = fitted(humanoid);
  shape = fitted({ ...humanoid, skinned: false, joints: undefined });
  mirrored = fitted(await avatar('avatar-humanoid-mirrored.glb'));
});

afterAll(() => {
  for (const f of [bones, shape, mirrored]) f.billow.dispose();
});

/** The mannequin's upper-arm joints (core-rs/src/body/fit.rs), the avatar's left (+x) first. */
const MANNEQUIN_UPPER_ARMS: [number, number, number][] = [
  [0.225, 1.37, 0],
  [-0.225, 1.37, 0],
];

/** The fit's bones; throws (failing the test) for a fit from the mesh. */
function bonesOf(fit: AvatarFit): Extract<AvatarFit, { from: 'skeleton' }>['bones'] {
  if (fit.from !== 'skeleton') throw new Error(`fitted from the mesh: ${fit.reason}`);
  return fit.bones;
}

/** Why the skeleton was not used; throws (failing the test) for a fit from the skeleton. */
function reasonOf(fit: AvatarFit): string {
  if (fit.from !== 'mesh') throw new Error(`fitted from the skeleton's ${fit.bones.neck}`);
  return fit.reason;
}

function apply(fit: AvatarFit, p: readonly number[]): number[] {
  return p.map((c, k) => fit.scale * c + fit.translation[k]);
}

function joint(name: string): readonly number[] {
  return HUMANOID_JOINTS.find((j) => j.name === name)!.position;
}

/** How many points are inside any of the humanoid's ellipsoids, and the least (x/a)² + … − 1. */
function insideHumanoid(rest: Float32Array): { inside: number; closest: number } {
  let inside = 0;
  let closest = Infinity;
  for (let i = 0; i < rest.length; i += 3) {
    let least = Infinity;
    for (const { center, radii } of HUMANOID_PARTS) {
      let s = 0;
      for (let c = 0; c < 3; c++) s += ((rest[i + c] - center[c]) / radii[c]) ** 2;
      least = Math.min(least, s - 1);
    }
    if (least < 0) inside++;
    closest = Math.min(closest, least);
  }
  return { inside, closest };
}

describe('the default cape on an avatar with a humanoid skeleton', () => {
  it('is fitted from the bones: the shoulder points land on the upper-arm joints', () => {
    const { fit, billow } = bones;
    expect(fit.from).toBe('skeleton');
    expect(bonesOf(fit).neck).toBe('mixamorig:Neck');
    expect(bonesOf(fit).shoulders).toEqual(['mixamorig:LeftArm', 'mixamorig:RightArm']);
    // The upper arms are 0.40 m apart, the mannequin's 0.45 m (float32: 1e-6).
    expect(Math.abs(fit.scale - 0.4 / 0.45)).toBeLessThan(1e-6);
    for (const [k, name] of ['mixamorig:LeftArm', 'mixamorig:RightArm'].entries()) {
      const at = apply(fit, MANNEQUIN_UPPER_ARMS[k]);
      const bone = joint(name);
      // In x and y the mannequin's joint goes onto the bone (float32 rounding: 1e-5 m); in depth
      // the cape lies behind the neck, moved back as far as the body needs.
      expect(Math.abs(at[0] - bone[0])).toBeLessThan(1e-5);
      expect(Math.abs(at[1] - bone[1])).toBeLessThan(1e-5);
    }
    // The neckline (the mannequin's, 9 cm above its upper arms) is centred on the neck joint.
    expect(Math.abs(apply(fit, [0, 1.46, 0])[0] - joint('mixamorig:Neck')[0])).toBeLessThan(1e-6);
    expect(bonesOf(fit).movedBack).toBeGreaterThanOrEqual(0);
    expect(insideHumanoid(billow.restPositions()).inside).toBe(0);
  });

  it('is not where the same mesh without its skeleton puts it', () => {
    const [byBones, byShape] = [bones.fit, shape.fit];
    expect(byShape.from).toBe('mesh');
    expect(reasonOf(byShape)).toBe('the avatar has no skeleton');
    // The mesh's fit scales by its height (1.9 m over the mannequin's 1.73 m), the bones' by
    // their shoulders (0.89): more than 15 % apart, and the shoulder points more than 3 cm.
    expect(byShape.scale / byBones.scale).toBeGreaterThan(1.15);
    const guessed = apply(byShape, MANNEQUIN_UPPER_ARMS[0]);
    expect(Math.abs(guessed[0] - joint('mixamorig:LeftArm')[0])).toBeGreaterThan(0.03);
  });

  it('leaves no cape vertex inside the avatar at any resolution, fitted by the bones or by the mesh', () => {
    for (const { billow, fit } of [bones, shape]) {
      const params = billow.params;
      // A new resolution rebuilds the fitted default cape (the fit is kept).
      for (const resolution of [500, 30_000, params.resolution]) {
        billow.setParams({ ...params, resolution });
        const { inside, closest } = insideHumanoid(billow.restPositions());
        expect(inside, `${fit.from} at ${resolution}: closest ${closest}`).toBe(0);
      }
    }
  });
});

describe('the default cape on an avatar whose skeleton does not fit', () => {
  it('falls back to the mesh when the skeleton is mirrored, saying why', () => {
    const fit = mirrored.fit;
    expect(fit.from).toBe('mesh');
    expect(reasonOf(fit)).toBe(
      'the joint mixamorig:LeftArm is on the wrong side of the neck (a mirrored skeleton, or an avatar not facing +z)',
    );
    expect(fit.scale).toBe(shape.fit.scale);
    expect(fit.translation).toEqual(shape.fit.translation);
    expect(fitNotice(fit)).toBe(`The cape is fitted to the avatar's shape, not its skeleton: ${reasonOf(fit)}.`);
  });

  it('falls back to the mesh when the skeleton has no shoulders', async () => {
    const { fit, billow } = fitted(await avatar('avatar-skinned.glb'));
    billow.dispose();
    expect(fit.from).toBe('mesh');
    expect(reasonOf(fit)).toBe("none of the skeleton's 2 joints is a left upper arm or shoulder");
  });

  it('tells the user which bones it fitted to', () => {
    expect(fitNotice(bones.fit)).toBe(
      "The cape is fitted to the avatar's skeleton: its neck (mixamorig:Neck) and shoulders (mixamorig:LeftArm, mixamorig:RightArm).",
    );
  });

  it('refuses joints with a NaN position and keeps the previous body', () => {
    const mesh = humanoid;
    const billow = new Billow(defaultParams());
    const first = billow.setAvatar(mesh.positions, mesh.indices, mesh.joints);
    billow.avatarFitDefaultCape();
    const before = billow.restPositions();
    const joints = mesh.joints!.map((j, k) => (k === 4 ? { ...j, position: [Number.NaN, 1.47, 0] as const } : j));
    let error: unknown;
    try {
      billow.setAvatar(mesh.positions, mesh.indices, joints);
    } catch (e) {
      error = e;
    }
    expect(error).toBeInstanceOf(BillowError);
    expect((error as BillowError).field).toBe('avatar');
    expect((error as BillowError).message).toBe('avatar: the joint mixamorig:Neck has a NaN or infinite coordinate');
    // The avatar and its fit stay: fitting again gives the same cape.
    billow.avatarFitDefaultCape();
    expect(Array.from(billow.restPositions())).toEqual(Array.from(before));
    expect(first.fit.from).toBe('skeleton');
    billow.dispose();
  });
});
