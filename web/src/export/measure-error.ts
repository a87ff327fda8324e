import type { Bake, ExportError } from './types.js';

/**
 * Position error of a reconstruction against the baked core frames: `reconstruct(j, out)` writes the
 * 3n positions a player would show at key j into `out`. RMS over all vertices × frames and the max.
 */
export function measureError(bake: Bake, reconstruct: (frame: number, out: Float64Array) => void): ExportError {
  const n3 = bake.vertexCount * 3;
  const out = new Float64Array(n3);
  let sum = 0;
  let max = 0;
  for (let j = 0; j < bake.frameCount; j++) {
    reconstruct(j, out);
    const core = bake.positions.subarray(j * n3, (j + 1) * n3);
    for (let i = 0; i < n3; i += 3) {
      const dx = out[i] - core[i];
      const dy = out[i + 1] - core[i + 1];
      const dz = out[i + 2] - core[i + 2];
      const e2 = dx * dx + dy * dy + dz * dz;
      sum += e2;
      if (e2 > max) max = e2;
    }
  }
  return { rms: Math.sqrt(sum / (bake.vertexCount * bake.frameCount)), max: Math.sqrt(max) };
}
