/**
 * The unique edges of a triangle mesh as pairs of vertex indices [a0, b0, a1, b1, ...] with a < b:
 * each edge shared by two triangles is drawn once.
 */
export function uniqueEdges(indices: Uint32Array, vertexCount: number): Uint32Array {
  const seen = new Set<number>();
  const out: number[] = [];
  const add = (a: number, b: number): void => {
    const lo = Math.min(a, b);
    const hi = Math.max(a, b);
    const key = lo * vertexCount + hi; // < 2^53 for any mesh that fits in memory
    if (seen.has(key)) return;
    seen.add(key);
    out.push(lo, hi);
  };
  for (let t = 0; t + 2 < indices.length; t += 3) {
    const a = indices[t];
    const b = indices[t + 1];
    const c = indices[t + 2];
    add(a, b);
    add(b, c);
    add(c, a);
  }
  return Uint32Array.from(out);
}
