import { assignDefaults } from './assign-defaults.js';
import { sourceRepresentatives } from './source-space.js';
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
 * core's vertex order, so a point cache of the same bake lines up with it vertex for vertex. The
 * user's cape keeps its file's terms: one `v` per vertex of the file's list (in its order, so the
 * cache of {@link writePc2} applies to the user's own OBJ too), its texture coordinates as `vt`, its
 * name and material name.
 */
export function writeObj(bake: Bake, options: Partial<WriteObjOptions> = {}): Uint8Array {
  const o = assignDefaults(WRITE_OBJ_DEFAULTS, options);
  const n = bake.vertexCount;
  // Shortest text that reads back to the same float32: 9 significant digits suffice.
  const num = (x: number) => String(Number(x.toPrecision(9)));
  const lines: string[] = o.comments.map((c) => `# ${c}`);
  const source = bake.source;
  lines.push(`o ${source?.name || o.name}`);
  const p = bake.restPositions;
  const nr = bake.restNormals;
  const uv = bake.uvs;
  const representative = sourceRepresentatives(bake);
  for (let i = 0; i < representative.length; i++) {
    const v = representative[i];
    const at = v >= 0 ? p.subarray(v * 3, v * 3 + 3) : (source?.filePositions?.subarray(i * 3, i * 3 + 3) ?? [0, 0, 0]);
    lines.push(`v ${num(at[0])} ${num(at[1])} ${num(at[2])}`);
  }
  // A glTF's v runs down the texture, an OBJ's up (the bake holds the user's cape's as a glTF would).
  const vt = source ? (v: number) => 1 - uv[v * 2 + 1] : (v: number) => uv[v * 2 + 1];
  for (let v = 0; v < n; v++) lines.push(`vt ${num(uv[v * 2])} ${num(vt(v))}`);
  for (let v = 0; v < n; v++) lines.push(`vn ${num(nr[v * 3])} ${num(nr[v * 3 + 1])} ${num(nr[v * 3 + 2])}`);
  if (source?.material) lines.push(`usemtl ${source.material.name || 'Cape'}`);
  lines.push('s 1');
  const ix = bake.indices;
  const position = source ? (v: number) => source.sourceVertex[v] + 1 : (v: number) => v + 1;
  for (let t = 0; t < ix.length; t += 3) {
    const [a, b, c] = [ix[t] + 1, ix[t + 1] + 1, ix[t + 2] + 1];
    const [pa, pb, pc] = [position(ix[t]), position(ix[t + 1]), position(ix[t + 2])];
    lines.push(`f ${pa}/${a}/${a} ${pb}/${b}/${b} ${pc}/${c}/${c}`);
  }
  lines.push('');
  return new TextEncoder().encode(lines.join('\n'));
}
