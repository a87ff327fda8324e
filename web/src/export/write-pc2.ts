import { sourceRepresentatives } from './source-space.js';
import type { Bake } from './types.js';

/** Options of {@link writePc2}. */
interface WritePc2Options {
  /**
   * The host frame of the first sample, written in the header (3ds Max uses it). Blender's Mesh Cache
   * modifier in its default Frame time mode ignores it: Blender frame f shows sample f (checked with
   * Blender 4.5 by scripts/blender-check.py), which matches the glb import, where key j is frame j.
   */
  startFrame: number;
}

const WRITE_PC2_DEFAULTS: WritePc2Options = { startFrame: 0 };

/** Bytes of the PC2 header. */
const PC2_HEADER_BYTES = 32;

/**
 * A PC2 point cache (the format of 3ds Max and Blender's Mesh Cache modifier), little-endian:
 * char[12] "POINTCACHE2\0", int32 version 1, int32 points, float32 start frame, float32 sample rate
 * (1 = one sample per frame), int32 samples; then samples × points × float32 xyz. Coordinates are the
 * bake's (metres, y up; the node's space for the user's cape), vertex order that of the OBJ from
 * {@link writeObj}: the file's own vertex list for the user's cape (a file vertex no triangle uses
 * stays at its rest position), so the cache applies to the user's mesh as it is. With `bake.loop` a
 * closing sample equal to the first is appended, as in the glb.
 */
export function writePc2(bake: Bake, options: Partial<WritePc2Options> = {}): Uint8Array {
  const o = { ...WRITE_PC2_DEFAULTS, ...options };
  const n3 = bake.vertexCount * 3;
  const points = bake.source?.sourceVertexCount ?? bake.vertexCount;
  const representative = sourceRepresentatives(bake);
  const unused = bake.source?.filePositions;
  const samples = bake.frameCount + (bake.loop ? 1 : 0);
  const bytes = new Uint8Array(PC2_HEADER_BYTES + samples * points * 12);
  const view = new DataView(bytes.buffer);
  const magic = 'POINTCACHE2';
  for (let i = 0; i < magic.length; i++) bytes[i] = magic.charCodeAt(i);
  view.setInt32(12, 1, true);
  view.setInt32(16, points, true);
  view.setFloat32(20, o.startFrame, true);
  view.setFloat32(24, 1, true);
  view.setInt32(28, samples, true);
  let at = PC2_HEADER_BYTES;
  for (let s = 0; s < samples; s++) {
    const j = s % bake.frameCount;
    const frame = bake.positions.subarray(j * n3, (j + 1) * n3);
    for (let i = 0; i < points; i++) {
      const v = representative[i];
      for (let c = 0; c < 3; c++, at += 4) view.setFloat32(at, v >= 0 ? frame[v * 3 + c] : (unused?.[i * 3 + c] ?? 0), true);
    }
  }
  return bytes;
}
