// What a mesh must have to be a cape, checked before it goes to the core: UVs (they are the
// cape's material space, the pattern the emitters blow over) that span an area.
import type { ImportedMesh } from './imported-mesh';

/** Why this mesh cannot be a cape, or null when it can. */
export function capeProblem(mesh: ImportedMesh): string | null {
  const uvs = mesh.uvs;
  if (uvs === null) return `${mesh.name} has no UVs (TEXCOORD_0 or vt): a cape's UVs are its pattern.`;
  let minU = Infinity,
    minV = Infinity,
    maxU = -Infinity,
    maxV = -Infinity;
  for (let i = 0; i < uvs.length; i += 2) {
    minU = Math.min(minU, uvs[i]);
    maxU = Math.max(maxU, uvs[i]);
    minV = Math.min(minV, uvs[i + 1]);
    maxV = Math.max(maxV, uvs[i + 1]);
  }
  let area = 0;
  const t = mesh.indices;
  for (let k = 0; k < t.length; k += 3) {
    const a = 2 * t[k],
      b = 2 * t[k + 1],
      c = 2 * t[k + 2];
    area += Math.abs((uvs[b] - uvs[a]) * (uvs[c + 1] - uvs[a + 1]) - (uvs[c] - uvs[a]) * (uvs[b + 1] - uvs[a + 1])) / 2;
  }
  // Relative to the UVs' bounding box, so the units of the file do not matter; a millionth is far
  // below any real layout and far above rounding on collinear or coincident UVs.
  const box = (maxU - minU) * (maxV - minV);
  if (!(area > 1e-6 * box) || !(box > 0)) return `${mesh.name} has zero-area UVs: its UV layout must spread the cape over an area.`;
  return null;
}

/** What a file's single mesh is taken as without asking: a cape when it has UVs and no skin. */
export function obviousKind(mesh: ImportedMesh): 'cape' | null {
  return mesh.uvs !== null && !mesh.skinned && capeProblem(mesh) === null ? 'cape' : null;
}
