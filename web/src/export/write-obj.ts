import { assignDefaults } from './assign-defaults.js';
import type { Bake } from './types.js';

/** Options of {@link writeObj}. */
interface WriteObjOptions {
  /** Object name (`o` line). */
  name: string;
  /** Comment lines at the top of the file. */
  comments: string[];
}

const WRITE_OBJ_DEFAULTS: WriteObjOptions = { name: 'Cape', comments: [] };

/**
 * The rest mesh as Wavefront OBJ: one `v`, `vt` (material coordinates) and `vn` per vertex, in the
 * core's vertex order, so a point cache of the same bake lines up with it vertex for vertex.
 */
export function writeObj(bake: Bake, options: Partial<WriteObjOptions> = {}): Uint8Array {
  const o = assignDefaults(WRITE_OBJ_DEFAULTS, options);
  const n = bake.vertexCount;
  // Shortest text that reads back to the same float32: 9 significant digits suffice.
  const num = (x: number) => String(Number(x.toPrecision(9)));
  const lines: string[] = o.comments.map((c) => `# ${c}`);
  lines.push(`o ${o.name}`);
  const p = bake.restPositions;
  const nr = bake.restNormals;
  const uv = bake.uvs;
  for (let v = 0; v < n; v++) lines.push(`v ${num(p[v * 3])} ${num(p[v * 3 + 1])} ${num(p[v * 3 + 2])}`);
  for (let v = 0; v < n; v++) lines.push(`vt ${num(uv[v * 2])} ${num(uv[v * 2 + 1])}`);
  for (let v = 0; v < n; v++) lines.push(`vn ${num(nr[v * 3])} ${num(nr[v * 3 + 1])} ${num(nr[v * 3 + 2])}`);
  lines.push('s 1');
  const ix = bake.indices;
  for (let t = 0; t < ix.length; t += 3) {
    const [a, b, c] = [ix[t] + 1, ix[t + 1] + 1, ix[t + 2] + 1];
    lines.push(`f ${a}/${a}/${a} ${b}/${b}/${b} ${c}/${c}/${c}`);
  }
  lines.push('');
  return new TextEncoder().encode(lines.join('\n'));
}
