// Imported meshes through the real wasm core: the UV scale it reports and applies, the fixtures'
// capes and avatar accepted, a bad mesh refused with the previous cape kept.
import { beforeAll, describe, expect, it } from 'vitest';
import { Billow, BillowError } from '../src/core/billow';
import { readMeshFile } from '../src/import/read-mesh-file';
import { makeFixtures } from './fixtures/make-fixtures';
import { loadTestCore } from './load-core';

let fixtures: Map<string, Uint8Array>;
beforeAll(async () => {
  loadTestCore();
  fixtures = await makeFixtures();
});

/** A flat n × n grid hanging behind the mannequin whose 3D edges are `ratio` × its UV edges. */
function flatGrid(n: number, ratio: number): { positions: Float32Array; uvs: Float32Array; indices: Uint32Array } {
  const positions: number[] = [];
  const uvs: number[] = [];
  const indices: number[] = [];
  for (let j = 0; j <= n; j++) {
    for (let i = 0; i <= n; i++) {
      const u = i / n,
        v = j / n;
      uvs.push(u, v);
      positions.push((u - 0.5) * ratio, 0.7 + v * ratio, -0.25);
    }
  }
  for (let j = 0; j < n; j++) {
    for (let i = 0; i < n; i++) {
      const a = j * (n + 1) + i;
      indices.push(a, a + 1, a + n + 1, a + 1, a + n + 2, a + n + 1);
    }
  }
  return { positions: Float32Array.from(positions), uvs: Float32Array.from(uvs), indices: Uint32Array.from(indices) };
}

describe('importing through the core', () => {
  it('scales UVs to metres by the median 3D/UV edge ratio, or by the scale given', () => {
    const billow = new Billow();
    const grid = flatGrid(12, 0.8);
    const report = billow.setCape({ ...grid, normals: null });
    // Every edge of the grid is 0.8 × its UV length, so the median ratio is 0.8 (to f32 rounding).
    expect(report.uvScale).toBeCloseTo(0.8, 5);
    expect(report.medianUvScale).toBeCloseTo(0.8, 5);
    expect(billow.vertexCount).toBe(13 * 13);
    const [minU, minV, maxU, maxV] = billow.patternBounds();
    expect(maxU - minU).toBeCloseTo(0.8, 5);
    expect(maxV - minV).toBeCloseTo(0.8, 5);

    const given = billow.setCape({ ...grid, normals: null, uvScale: 0.5 });
    expect(given.uvScale).toBe(0.5);
    expect(given.medianUvScale).toBeCloseTo(0.8, 5);
    const bounds = billow.patternBounds();
    expect(bounds[2] - bounds[0]).toBeCloseTo(0.5, 5);
    billow.dispose();
  });

  it('accepts the seam cape from its glb and animates it', async () => {
    const { meshes } = await readMeshFile([{ name: 'cape-seams.glb', bytes: fixtures.get('cape-seams.glb')! }]);
    const mesh = meshes[0];
    const billow = new Billow();
    billow.setCape({ positions: mesh.positions, normals: mesh.normals, uvs: mesh.uvs!, indices: mesh.indices });
    expect(billow.vertexCount).toBe(mesh.positions.length / 3);
    const first = billow.positions().slice();
    for (let i = 0; i < 30; i++) billow.step();
    const later = billow.positions();
    let moved = 0;
    for (let i = 0; i < first.length; i++) moved = Math.max(moved, Math.abs(later[i] - first[i]));
    // The default wind's heights are 3.5–6 cm: after a second some vertex has moved by a millimetre.
    expect(moved).toBeGreaterThan(1e-3);
    billow.dispose();
  });

  it('refuses a cape with a NaN and keeps the previous cape', () => {
    const billow = new Billow();
    const before = billow.vertexCount;
    const grid = flatGrid(4, 0.5);
    grid.positions[7] = Number.NaN;
    expect(() => billow.setCape({ ...grid, normals: null })).toThrow(BillowError);
    expect(billow.vertexCount).toBe(before);
    billow.step();
    billow.dispose();
  });

  it('takes the fixture avatar and fits the default cape to it', async () => {
    const { meshes } = await readMeshFile([{ name: 'avatar-skinned.glb', bytes: fixtures.get('avatar-skinned.glb')! }]);
    const billow = new Billow();
    const info = billow.setAvatar(meshes[0].positions, meshes[0].indices);
    expect(info.triangles).toBe(meshes[0].indices.length / 3);
    billow.avatarFitDefaultCape();
    billow.step();
    expect(billow.positions().every(Number.isFinite)).toBe(true);
    billow.clearAvatar();
    billow.dispose();
  });
});
