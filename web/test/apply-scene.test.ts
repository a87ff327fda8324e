// applyScene and capeSource against the real core and the readers: the order of setup (the avatar
// first, so the cape's pins come from it), the default cape fitted when only an avatar is given,
// a refused cape keeping the previous one, and an imported cape's CapeSource in its file's terms.
import { beforeAll, describe, expect, it } from 'vitest';
import { Billow, defaultParams, loadCore } from '../src/core/billow.js';
import { buffersOf } from '../src/export/run-export-in-worker.js';
import { applyScene, capeSource } from '../src/import/apply-scene.js';
import type { ImportedMesh } from '../src/import/imported-mesh.js';
import { readMeshFile } from '../src/import/read-mesh-file.js';
import { makeFixtures } from './fixtures/make-fixtures.js';

let fixtures: Map<string, Uint8Array>;

beforeAll(async () => {
  await loadCore();
  fixtures = await makeFixtures();
});

async function meshes(name: string): Promise<ImportedMesh[]> {
  return (await readMeshFile([{ name, bytes: fixtures.get(name)! }])).meshes;
}

describe('applyScene', () => {
  it('with an avatar and a cape modelled together: the avatar is in place when the cape is set', async () => {
    const [cape, avatar] = await meshes('cape-and-avatar.glb');
    const billow = new Billow(defaultParams());
    const applied = applyScene(billow, { cape: { mesh: cape }, avatar });
    expect(applied.avatar?.triangles).toBe(avatar.indices.length / 3);
    expect(billow.vertexCount).toBe(cape.positions.length / 3);
    // The default pins looked for the avatar: this fixture's cape hangs more than 3 cm off its
    // shoulders, so the core falls back to the top band and says so, which it says only with an
    // avatar (alone, the same cape gets no such notice).
    expect(applied.cape?.notices.join('\n')).toMatch(/within 3 cm of the avatar/);
    const alone = new Billow(defaultParams());
    expect(applyScene(alone, { cape: { mesh: cape } }).cape?.notices.join('\n')).not.toMatch(/avatar/);
    alone.dispose();
    billow.dispose();
  });

  it('with an avatar alone: the default cape, fitted', async () => {
    const avatar = (await meshes('avatar-skinned.glb'))[0];
    const plain = new Billow(defaultParams());
    const fitted = new Billow(defaultParams());
    const applied = applyScene(fitted, { avatar });
    expect(applied.cape).toBeNull();
    const { scale, translation } = applied.avatar!.fit;
    const before = plain.restPositions();
    const after = fitted.restPositions();
    expect(after.length).toBe(before.length);
    // X → scale · X + translation, in float32 (1e-5 m covers its rounding at these magnitudes).
    for (const i of [0, 1, 2, after.length - 3, after.length - 2, after.length - 1]) {
      expect(Math.abs(after[i] - (scale * before[i] + translation[i % 3]))).toBeLessThan(1e-5);
    }
    plain.dispose();
    fitted.dispose();
  });

  it('paints: the painted pins are the core’s pins', async () => {
    const cape = (await meshes('cape-seams.glb'))[0];
    const n = cape.positions.length / 3;
    const pins = Uint8Array.from({ length: n }, (_, i) => (i < 8 ? 1 : 0));
    const billow = new Billow(defaultParams());
    const applied = applyScene(billow, { cape: { mesh: cape, uvScale: 0.5, paint: { pins, response: new Float32Array(n).fill(0.25) } } });
    expect(applied.cape?.pinSource).toBe('painted');
    expect(applied.cape?.uvScale).toBeCloseTo(0.5, 6);
    expect(Array.from(billow.pinned())).toEqual(Array.from(pins));
    billow.dispose();
  });

  it('a mesh with no UVs: refused with the reader’s message, nothing set', async () => {
    const bad = (await meshes('bad-no-uvs.glb'))[0];
    const billow = new Billow(defaultParams());
    const vertices = billow.vertexCount;
    expect(() => applyScene(billow, { cape: { mesh: bad } })).toThrow(/has no UVs/);
    expect(billow.vertexCount).toBe(vertices);
    billow.dispose();
  });
});

describe('capeSource', () => {
  it("a glTF cape: its node, glTF's v-down texture coordinates and its material with factors", async () => {
    const cape = (await meshes('cape-and-avatar.glb'))[0];
    const source = capeSource(cape);
    expect(source.name).toBe('Cape');
    // The fixture's node is moved 0.5 m along +x.
    expect(source.worldMatrix[12]).toBeCloseTo(0.5, 6);
    for (let i = 0; i < cape.uvs!.length; i += 2) {
      expect(source.textureUvs[i]).toBe(cape.uvs![i]);
      expect(source.textureUvs[i + 1]).toBeCloseTo(1 - cape.uvs![i + 1], 6);
    }
    expect(source.material?.name).toBe('CapeCloth');
    expect(source.material?.baseColorFactor).toHaveLength(4);
    expect(source.filePositions).toBeNull(); // a glTF's vertices are all used
    expect(source.sourceVertexCount).toBe(cape.positions.length / 3);
  });

  it('an OBJ cape: its usemtl name as a material, and the file vertices no face uses', async () => {
    const text = 'o Patch\nusemtl Felt\nv 0 0 0\nv 1 0 0\nv 9 9 9\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nf 1/1 2/2 4/3\n';
    const [mesh] = (await readMeshFile([{ name: 'patch.obj', bytes: new TextEncoder().encode(text) }])).meshes;
    const source = capeSource(mesh);
    expect(source.material).toMatchObject({ name: 'Felt', baseColorFactor: [1, 1, 1, 1], doubleSided: true, textures: {} });
    expect(source.sourceVertexCount).toBe(4);
    expect(Array.from(source.sourceVertex)).toEqual([0, 1, 3]);
    // The unused third `v` is kept as the file has it.
    expect(Array.from(source.filePositions!.subarray(6, 9))).toEqual([9, 9, 9]);
  });
});

describe('buffersOf (the export request’s transfer list)', () => {
  it('lists each buffer once, also one shared by two arrays', () => {
    const shared = new Float32Array(6);
    const buffers = buffersOf({ a: shared, b: { c: shared.subarray(3), d: new Uint8Array(2) }, e: [new Uint32Array(1)], f: 3 });
    expect(buffers).toHaveLength(3); // shared, d's and e[0]'s
    expect(buffers).toContain(shared.buffer);
  });
});
