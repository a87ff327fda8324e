// The mesh readers (glb, gltf, obj) on the generated fixtures: what each returns, and the message
// each bad file gets.
import { beforeAll, describe, expect, it } from 'vitest';
import { capeProblem, obviousKind } from '../src/import/check-cape-mesh';
import { ImportError, MAX_IMPORT_BYTES } from '../src/import/imported-mesh';
import { detectFormat, readMeshFile, type SourceFile } from '../src/import/read-mesh-file';
import { readObj } from '../src/import/read-obj';
import { CAPE_COLS, CAPE_ROWS, HUMANOID_JOINTS, avatarBody, makeFixtures, seamCape } from './fixtures/make-fixtures';

let fixtures: Map<string, Uint8Array>;
beforeAll(async () => {
  fixtures = await makeFixtures();
});

function file(name: string): SourceFile {
  const bytes = fixtures.get(name);
  if (bytes === undefined) throw new Error(`no fixture ${name}`);
  return { name, bytes };
}

const text = (s: string): Uint8Array => new TextEncoder().encode(s);

async function rejection(files: SourceFile[]): Promise<ImportError> {
  const error: unknown = await readMeshFile(files).then(
    () => undefined,
    (e: unknown) => e,
  );
  expect(error).toBeInstanceOf(ImportError);
  return error as ImportError;
}

describe('format detection', () => {
  it('tells glb, glTF JSON and OBJ text from their bytes, whatever the name', async () => {
    expect(detectFormat(file('cape-seams.glb').bytes)).toBe('glb');
    expect(detectFormat(file('cape-embedded.gltf').bytes)).toBe('gltf');
    expect(detectFormat(file('cape-quads.obj').bytes)).toBe('obj');
    expect(detectFormat(file('bad-garbage.glb').bytes)).toBeNull();
    // A glb under an .obj name is still read as a glb.
    const read = await readMeshFile([{ name: 'misnamed.obj', bytes: file('cape-seams.glb').bytes }]);
    expect(read.format).toBe('glb');
  });
});

describe('glb', () => {
  it('reads the seam cape: its vertices, triangles, UVs turned v-up, name and material', async () => {
    const { meshes } = await readMeshFile([file('cape-seams.glb')]);
    expect(meshes).toHaveLength(1);
    const [mesh] = meshes;
    const cape = seamCape();
    expect(mesh.name).toBe('Cape');
    expect(mesh.material).toBe('CapeCloth');
    expect(mesh.skinned).toBe(false);
    expect(Array.from(mesh.positions)).toEqual(Array.from(cape.positions));
    expect(Array.from(mesh.indices)).toEqual(Array.from(cape.indices));
    // The file stores v down (1 − v); the reader gives v up again, to float rounding.
    for (let i = 0; i < cape.uvs.length; i++) expect(mesh.uvs![i]).toBeCloseTo(cape.uvs[i], 6);
    expect(mesh.sourceVertexCount).toBe(cape.positions.length / 3);
    expect(Array.from(mesh.sourceVertex)).toEqual(Array.from({ length: cape.positions.length / 3 }, (_, i) => i));
    expect(capeProblem(mesh)).toBeNull();
    expect(obviousKind(mesh)).toBe('cape');
  });

  it('lists every mesh of a multi-mesh file with its node transform applied', async () => {
    const { meshes } = await readMeshFile([file('cape-and-avatar.glb')]);
    expect(meshes.map((m) => m.name)).toEqual(['Cape', 'Avatar', 'Lantern']);
    const cape = seamCape();
    const body = avatarBody();
    expect(meshes[0].positions.length).toBe(cape.positions.length);
    expect(meshes[1].positions.length).toBe(body.positions.length);
    // Every node is translated 0.5 m along +x (the lantern 0.9 m, 1 m up, 0.2 m forward).
    expect(meshes[0].positions[0]).toBeCloseTo(cape.positions[0] + 0.5, 6);
    expect(meshes[0].positions[1]).toBeCloseTo(cape.positions[1], 6);
    expect(meshes[1].positions[3]).toBeCloseTo(body.positions[3] + 0.5, 6);
    expect(meshes[0].worldMatrix.slice(12, 15)).toEqual([0.5, 0, 0]);
    expect(meshes[1].uvs).toBeNull();
    expect(obviousKind(meshes[1])).toBeNull();
    expect(meshes[2].worldMatrix.slice(12, 15).map((x) => Math.round(x * 10) / 10)).toEqual([0.9, 1, 0.2]);
  });

  it('marks a skinned avatar as skinned and reads it in its bind pose', async () => {
    const { meshes } = await readMeshFile([file('avatar-skinned.glb')]);
    expect(meshes).toHaveLength(1);
    expect(meshes[0].skinned).toBe(true);
    expect(Array.from(meshes[0].positions)).toEqual(Array.from(avatarBody().positions));
    expect(obviousKind(meshes[0])).toBeNull();
  });

  it('reads a skinned avatar’s joints with their names and bind-pose positions, in the scene’s space', async () => {
    const skinned = (await readMeshFile([file('avatar-skinned.glb')])).meshes[0];
    // The fixture's inverse bind matrices undo the joints' world translations (0, 1, 0) and
    // (0, 1.55, 0): their origins are those points (float32 of 1.55).
    expect(skinned.joints?.map((j) => j.name)).toEqual(['Hips', 'Neck']);
    expect(skinned.joints?.[0].position).toEqual([0, 1, 0]);
    expect(skinned.joints?.[1].position[1]).toBeCloseTo(1.55, 6);
    const humanoid = (await readMeshFile([file('avatar-humanoid.glb')])).meshes[0];
    expect(humanoid.joints?.map((j) => j.name)).toEqual(HUMANOID_JOINTS.map((j) => j.name));
    for (const [k, joint] of HUMANOID_JOINTS.entries()) {
      // float32 inverse bind matrices: 1e-6 m.
      for (let c = 0; c < 3; c++) expect(Math.abs(humanoid.joints![k].position[c] - joint.position[c])).toBeLessThan(1e-6);
    }
    // A mesh without a skin has no joints.
    const { meshes } = await readMeshFile([file('cape-and-avatar.glb')]);
    expect(meshes[1].joints).toBeUndefined();
  });
});

describe('compressed and strip geometry', () => {
  it('decodes a meshopt-compressed glb to the same cape', async () => {
    const { meshes } = await readMeshFile([file('cape-meshopt.glb')]);
    const cape = seamCape();
    // QUANTIZE keeps float32 positions: the decoded bytes are the encoded ones.
    expect(Array.from(meshes[0].positions)).toEqual(Array.from(cape.positions));
    expect(Array.from(meshes[0].indices)).toEqual(Array.from(cape.indices));
  });

  it('turns a triangle strip into triangles of one winding', async () => {
    const { meshes } = await readMeshFile([file('cape-strip.glb')]);
    const n = 2 * (CAPE_COLS + 1);
    // A strip of n vertices is n − 2 triangles; odd ones swap their first two corners.
    expect(meshes[0].indices.length).toBe(3 * (n - 2));
    expect(Array.from(meshes[0].indices.slice(0, 6))).toEqual([0, 1, 2, 2, 1, 3]);
    // Every triangle faces the same way: the signed UV areas share one sign.
    const uv = meshes[0].uvs!;
    const t = meshes[0].indices;
    const signs = new Set<number>();
    for (let k = 0; k < t.length; k += 3) {
      const [a, b, c] = [2 * t[k], 2 * t[k + 1], 2 * t[k + 2]];
      signs.add(Math.sign((uv[b] - uv[a]) * (uv[c + 1] - uv[a + 1]) - (uv[c] - uv[a]) * (uv[b + 1] - uv[a + 1])));
    }
    expect([...signs]).toHaveLength(1);
  });
});

describe('gltf', () => {
  it('reads a .gltf whose buffer is a data URI', async () => {
    const { meshes, format } = await readMeshFile([file('cape-embedded.gltf')]);
    expect(format).toBe('gltf');
    expect(Array.from(meshes[0].positions)).toEqual(Array.from(seamCape().positions));
  });

  it('reads a .gltf given together with its external .bin', async () => {
    const { meshes, fileName } = await readMeshFile([file('cape-external.bin'), file('cape-external.gltf')]);
    expect(fileName).toBe('cape-external.gltf');
    expect(Array.from(meshes[0].indices)).toEqual(Array.from(seamCape().indices));
  });

  it('names the missing .bin of a .gltf given alone', async () => {
    const error = await rejection([file('cape-external.gltf')]);
    expect(error.message).toContain('"cape-external.bin"');
    expect(error.message).toContain('together with its .bin');
  });

  it('says a lone .bin needs its .gltf', async () => {
    expect((await rejection([file('cape-external.bin')])).message).toContain('import it together with its .gltf');
  });
});

describe('obj', () => {
  it('reads the quad cape: quads fan-triangulated, relative indices, one vertex per (v, vt, vn)', async () => {
    const { meshes } = await readMeshFile([file('cape-quads.obj')]);
    expect(meshes).toHaveLength(1);
    const [mesh] = meshes;
    expect(mesh.name).toBe('QuadCape');
    expect(mesh.material).toBe('Wool');
    const gridVertices = (CAPE_COLS + 1) * (CAPE_ROWS + 1);
    // Every v has exactly one vt and one vn here, so corners and `v` lines are one to one.
    expect(mesh.positions.length / 3).toBe(gridVertices);
    expect(mesh.sourceVertexCount).toBe(gridVertices);
    expect(mesh.indices.length).toBe(CAPE_COLS * CAPE_ROWS * 2 * 3);
    // The first face (written with negative indices) is the quad 1, 10, 11, 2 → (1, 10, 11), (1, 11, 2).
    expect(Array.from(mesh.indices.slice(0, 6)).map((i) => mesh.sourceVertex[i] + 1)).toEqual([1, 10, 11, 1, 11, 2]);
    expect(Array.from(mesh.normals!.slice(0, 3))).toEqual([0, 0, -1]);
    expect(capeProblem(mesh)).toBeNull();
  });

  it('maps each corner back to its `v` line, duplicating a v used with two vt', () => {
    const obj =
      'v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0.5\n' + 'f 1/1 2/2 3/3 4/4\nf 2/5 5/2 3/3\n';
    const [mesh] = readObj(text(obj), 'seam.obj');
    // Corners: 1/1 2/2 3/3 4/4 then 2/5 (new: v2 with another vt), 5/2 (new), 3/3 (reused).
    expect(Array.from(mesh.sourceVertex)).toEqual([0, 1, 2, 3, 1, 4]);
    expect(mesh.sourceVertexCount).toBe(5);
    expect(Array.from(mesh.indices)).toEqual([0, 1, 2, 0, 2, 3, 4, 5, 2]);
    expect(Array.from(mesh.positions.slice(12, 15))).toEqual([1, 0, 0]);
    expect(Array.from(mesh.uvs!.slice(8, 10))).toEqual([0.5, 0.5]);
  });

  it('fan-triangulates an n-gon and splits `o` / `g` into meshes', () => {
    const obj = 'o Pentagon\nv 0 0 0\nv 1 0 0\nv 1.5 1 0\nv 0.5 1.5 0\nv -0.5 1 0\nf 1 2 3 4 5\ng Tri\nf -5 -4 -3\n';
    const meshes = readObj(text(obj), 'shapes.obj');
    expect(meshes.map((m) => m.name)).toEqual(['Pentagon', 'Tri']);
    expect(Array.from(meshes[0].indices)).toEqual([0, 1, 2, 0, 2, 3, 0, 3, 4]);
    expect(Array.from(meshes[1].sourceVertex)).toEqual([0, 1, 2]);
    expect(meshes[0].uvs).toBeNull();
    expect(meshes[0].normals).toBeNull();
  });

  it('reads a large file in one linear pass', () => {
    // 200k vertices in a strip of triangles: a quadratic parser would take minutes.
    const lines: string[] = [];
    const n = 200_000;
    for (let i = 0; i < n; i++) lines.push(`v ${i % 2} ${i >> 1} 0`);
    for (let i = 1; i + 2 <= n; i++) lines.push(`f ${i} ${i + 1} ${i + 2}`);
    const [mesh] = readObj(text(lines.join('\n')), 'strip.obj');
    expect(mesh.positions.length).toBe(3 * n);
    expect(mesh.indices.length).toBe(3 * (n - 2));
  });
});

describe('bad files', () => {
  it.each([
    ['bad-truncated.glb', 'is truncated'],
    ['bad-garbage.glb', 'is not a mesh file'],
    ['bad-nan.obj', 'NaN or infinite coordinate'],
    ['bad-too-many-vertices.glb', 'has 1000001 vertices; at most 1000000'],
    ['bad-no-mesh.obj', 'holds no faces'],
    ['bad-draco.gltf', 'Draco compression'],
  ])('%s: "%s"', async (name, message) => {
    const error = await rejection([file(name)]);
    expect(error.message).toContain(message);
    expect(error.message).toContain(name);
  });

  it('a cape without UVs or with zero-area UVs is named as such', async () => {
    const noUvs = (await readMeshFile([file('bad-no-uvs.glb')])).meshes[0];
    expect(capeProblem(noUvs)).toContain('has no UVs');
    const zero = (await readMeshFile([file('bad-zero-area-uvs.obj')])).meshes[0];
    expect(capeProblem(zero)).toContain('zero-area UVs');
  });

  it('an OBJ with too many vertices is refused while reading', () => {
    const lines = 'v 0 0 0\n'.repeat(1_000_001);
    expect(() => readObj(text(lines), 'huge.obj')).toThrow(/more than 1000000 vertices/);
  });

  it('a file over the size cap is refused before reading', async () => {
    // A view claiming one byte more than the cap, without allocating it: only its length is read.
    const big = { name: 'big.glb', bytes: { length: MAX_IMPORT_BYTES + 1 } as Uint8Array };
    expect((await rejection([big])).message).toContain('files over 256 MiB are not imported');
  });

  it('a face naming a vertex that does not exist is refused', () => {
    expect(() => readObj(text('v 0 0 0\nf 1 2 3\n'), 'dangling.obj')).toThrow(/names v 2, which is not defined/);
  });

  it('an empty file and a glb with a broken JSON chunk are refused', async () => {
    expect((await rejection([{ name: 'empty.obj', bytes: new Uint8Array(0) }])).message).toContain('is empty');
    const broken = file('cape-seams.glb').bytes.slice();
    broken[24] = 0x00; // inside the JSON text
    expect((await rejection([{ name: 'broken.glb', bytes: broken }])).message).toContain('does not parse');
  });
});
