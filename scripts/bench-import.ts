// The import path's cost, from the file's bytes to a cape and an avatar in the core: the readers
// (what runs in the page's read worker) on a 100k-vertex cape (glb and OBJ) and a 50k-triangle
// avatar (glb), then the core's setCape and setAvatar through the wasm build (template, pins and
// the body field). Prints the median of several runs per row. Usage: npm run bench:import
import { Accessor, Document, WebIO } from '@gltf-transform/core';
import { Billow, loadCore } from '../web/src/core/billow';
import { readMeshFile } from '../web/src/import/read-mesh-file';

/** A cape grid of (n + 1)² vertices, 0.6 × 0.75 m, hanging behind the avatar, UVs 0–1. */
function capeGrid(n: number): { positions: Float32Array; uvs: Float32Array; indices: Uint32Array } {
  const positions = new Float32Array(3 * (n + 1) ** 2);
  const uvs = new Float32Array(2 * (n + 1) ** 2);
  for (let j = 0; j <= n; j++) {
    for (let i = 0; i <= n; i++) {
      const k = j * (n + 1) + i;
      positions.set([-0.3 + (0.6 * i) / n, 1.45 - (0.75 * j) / n, -0.2 - 0.05 * Math.sin((Math.PI * i) / n)], 3 * k);
      uvs.set([i / n, 1 - j / n], 2 * k);
    }
  }
  const indices = new Uint32Array(6 * n * n);
  let t = 0;
  for (let j = 0; j < n; j++) {
    for (let i = 0; i < n; i++) {
      const a = j * (n + 1) + i;
      indices.set([a, a + n + 1, a + 1, a + 1, a + n + 1, a + n + 2], t);
      t += 6;
    }
  }
  return { positions, uvs, indices };
}

/** A closed ellipsoid torso of about 2·stacks·slices triangles. */
function avatar(stacks: number, slices: number): { positions: Float32Array; indices: Uint32Array } {
  const p: number[] = [0, 1.6, 0];
  const idx: number[] = [];
  for (let i = 1; i < stacks; i++) {
    const phi = (Math.PI * i) / stacks;
    for (let j = 0; j < slices; j++) {
      const th = (2 * Math.PI * j) / slices;
      p.push(0.24 * Math.sin(phi) * Math.sin(th), 1.1 + 0.5 * Math.cos(phi), 0.15 * Math.sin(phi) * Math.cos(th));
    }
  }
  const bottom = p.length / 3;
  p.push(0, 0.6, 0);
  const ring = (i: number, j: number): number => 1 + (i - 1) * slices + (j % slices);
  for (let j = 0; j < slices; j++) idx.push(0, ring(1, j), ring(1, j + 1), bottom, ring(stacks - 1, j + 1), ring(stacks - 1, j));
  for (let i = 1; i + 1 < stacks; i++)
    for (let j = 0; j < slices; j++)
      idx.push(ring(i, j), ring(i + 1, j), ring(i + 1, j + 1), ring(i, j), ring(i + 1, j + 1), ring(i, j + 1));
  return { positions: Float32Array.from(p), indices: Uint32Array.from(idx) };
}

async function glb(name: string, mesh: { positions: Float32Array; indices: Uint32Array; uvs?: Float32Array }): Promise<Uint8Array> {
  const doc = new Document();
  const buffer = doc.createBuffer();
  const primitive = doc
    .createPrimitive()
    .setAttribute('POSITION', doc.createAccessor().setType(Accessor.Type.VEC3).setArray(mesh.positions.slice()).setBuffer(buffer))
    .setIndices(doc.createAccessor().setType(Accessor.Type.SCALAR).setArray(mesh.indices.slice()).setBuffer(buffer));
  if (mesh.uvs)
    primitive.setAttribute(
      'TEXCOORD_0',
      doc
        .createAccessor()
        .setType(Accessor.Type.VEC2)
        .setArray(mesh.uvs.map((x, i) => (i % 2 ? 1 - x : x)))
        .setBuffer(buffer),
    );
  doc.createScene().addChild(doc.createNode(name).setMesh(doc.createMesh().addPrimitive(primitive)));
  return new WebIO().writeBinary(doc);
}

function obj(mesh: { positions: Float32Array; uvs: Float32Array; indices: Uint32Array }): Uint8Array {
  const lines: string[] = [];
  for (let i = 0; i < mesh.positions.length; i += 3) lines.push(`v ${mesh.positions[i]} ${mesh.positions[i + 1]} ${mesh.positions[i + 2]}`);
  for (let i = 0; i < mesh.uvs.length; i += 2) lines.push(`vt ${mesh.uvs[i]} ${mesh.uvs[i + 1]}`);
  for (let t = 0; t < mesh.indices.length; t += 3) {
    const [a, b, c] = [mesh.indices[t] + 1, mesh.indices[t + 1] + 1, mesh.indices[t + 2] + 1];
    lines.push(`f ${a}/${a} ${b}/${b} ${c}/${c}`);
  }
  return new TextEncoder().encode(lines.join('\n'));
}

async function median(runs: number, run: () => unknown): Promise<number> {
  const times: number[] = [];
  for (let i = 0; i < runs; i++) {
    const t0 = performance.now();
    await run();
    times.push(performance.now() - t0);
  }
  times.sort((a, b) => a - b);
  return times[Math.floor(times.length / 2)];
}

const cape = capeGrid(316); // 317² = 100,489 vertices
const body = avatar(160, 157); // 2 · 157 · 159 = 49,926 triangles
const capeGlb = await glb('Cape', cape);
const capeObj = obj(cape);
const avatarGlb = await glb('Avatar', body);
const rows: [string, number][] = [];
rows.push(['read cape .glb (100,489 vertices)', await median(5, () => readMeshFile([{ name: 'cape.glb', bytes: capeGlb }]))]);
rows.push(['read cape .obj (100,489 vertices)', await median(5, () => readMeshFile([{ name: 'cape.obj', bytes: capeObj }]))]);
rows.push([
  `read avatar .glb (${body.indices.length / 3} triangles)`,
  await median(5, () => readMeshFile([{ name: 'avatar.glb', bytes: avatarGlb }])),
]);

await loadCore();
const billow = new Billow();
const capeMesh = (await readMeshFile([{ name: 'cape.glb', bytes: capeGlb }])).meshes[0];
const avatarMesh = (await readMeshFile([{ name: 'avatar.glb', bytes: avatarGlb }])).meshes[0];
try {
  rows.push(['core setAvatar (body field)', await median(3, () => billow.setAvatar(avatarMesh.positions, avatarMesh.indices))]);
  rows.push([
    'core setCape (template, welds, pins)',
    await median(3, () =>
      billow.setCape({ positions: capeMesh.positions, normals: capeMesh.normals, uvs: capeMesh.uvs!, indices: capeMesh.indices }),
    ),
  ]);
} catch (error) {
  console.log(`(the core's import calls did not run: ${(error as Error).message})`);
}
billow.dispose();
console.log('| step | median ms |\n|---|---|');
for (const [name, ms] of rows) console.log(`| ${name} | ${ms.toFixed(0)} |`);
