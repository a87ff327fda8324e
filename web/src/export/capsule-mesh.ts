import { assignDefaults } from './assign-defaults.js';
/** Options of {@link capsuleMesh}. */
interface CapsuleMeshOptions {
  /** Segments around each capsule's axis. */
  radialSegments: number;
  /** Rings from equator to pole of each hemisphere. */
  capRings: number;
}

const CAPSULE_MESH_DEFAULTS: CapsuleMeshOptions = { radialSegments: 24, capRings: 8 };

/** An indexed triangle mesh. */
interface TriangleMesh {
  positions: Float32Array;
  normals: Float32Array;
  indices: Uint32Array;
}

/**
 * One mesh of simple capsules, e.g. the avatar from `bodyCapsules()` (stride 7: ax, ay, az, bx, by,
 * bz, radius; a sphere is a capsule with a == b). Triangles are counter-clockwise seen from outside.
 */
export function capsuleMesh(capsules: Float32Array, options: Partial<CapsuleMeshOptions> = {}): TriangleMesh {
  const { radialSegments: S, capRings: R } = assignDefaults(CAPSULE_MESH_DEFAULTS, options);
  const count = Math.floor(capsules.length / 7);
  const perCapsule = 2 + 2 * R * S;
  const positions = new Float32Array(count * perCapsule * 3);
  const normals = new Float32Array(count * perCapsule * 3);
  const indices: number[] = [];
  let vertex = 0;
  for (let c = 0; c < count; c++) {
    const [ax, ay, az, bx, by, bz, r] = capsules.subarray(c * 7, c * 7 + 7);
    let ux = bx - ax;
    let uy = by - ay;
    let uz = bz - az;
    const len = Math.hypot(ux, uy, uz);
    if (len > 1e-9) {
      ux /= len;
      uy /= len;
      uz /= len;
    } else {
      [ux, uy, uz] = [0, 1, 0];
    }
    // An orthonormal frame (p, q, u) around the axis u.
    const [hx, hy, hz] = Math.abs(uy) < 0.9 ? [0, 1, 0] : [1, 0, 0];
    let px = hy * uz - hz * uy;
    let py = hz * ux - hx * uz;
    let pz = hx * uy - hy * ux;
    const pl = Math.hypot(px, py, pz);
    px /= pl;
    py /= pl;
    pz /= pl;
    const qx = uy * pz - uz * py;
    const qy = uz * px - ux * pz;
    const qz = ux * py - uy * px;
    const base = vertex;
    const put = (cx: number, cy: number, cz: number, nx: number, ny: number, nz: number) => {
      positions.set([cx + r * nx, cy + r * ny, cz + r * nz], vertex * 3);
      normals.set([nx, ny, nz], vertex * 3);
      vertex++;
    };
    put(ax, ay, az, -ux, -uy, -uz); // bottom pole
    // 2R rings: R on the bottom hemisphere (around a) up to its equator, then R on the top one (around b).
    for (let ring = 0; ring < 2 * R; ring++) {
      const bottom = ring < R;
      const theta = bottom ? -Math.PI / 2 + ((ring + 1) * Math.PI) / 2 / R : ((ring - R) * Math.PI) / 2 / R;
      const [cx, cy, cz] = bottom ? [ax, ay, az] : [bx, by, bz];
      const cr = Math.cos(theta);
      const sr = Math.sin(theta);
      for (let s = 0; s < S; s++) {
        const phi = (2 * Math.PI * s) / S;
        const cp = Math.cos(phi) * cr;
        const sp = Math.sin(phi) * cr;
        put(cx, cy, cz, cp * px + sp * qx + sr * ux, cp * py + sp * qy + sr * uy, cp * pz + sp * qz + sr * uz);
      }
    }
    put(bx, by, bz, ux, uy, uz); // top pole
    const ringStart = (ring: number) => base + 1 + ring * S;
    const top = base + perCapsule - 1;
    for (let s = 0; s < S; s++) {
      const s1 = (s + 1) % S;
      indices.push(base, ringStart(0) + s1, ringStart(0) + s);
      for (let ring = 0; ring + 1 < 2 * R; ring++) {
        const a0 = ringStart(ring) + s;
        const a1 = ringStart(ring) + s1;
        const b0 = ringStart(ring + 1) + s;
        const b1 = ringStart(ring + 1) + s1;
        indices.push(a0, a1, b1, a0, b1, b0);
      }
      indices.push(top, ringStart(2 * R - 1) + s, ringStart(2 * R - 1) + s1);
    }
  }
  const out = Uint32Array.from(indices);
  orientOutward(positions, normals, out);
  return { positions, normals, indices: out };
}

/** Flips any triangle whose winding disagrees with its vertex normals (keeps the ring code simple). */
function orientOutward(positions: Float32Array, normals: Float32Array, indices: Uint32Array): void {
  for (let t = 0; t < indices.length; t += 3) {
    const [i, j, k] = [indices[t], indices[t + 1], indices[t + 2]];
    const e1 = [0, 1, 2].map((c) => positions[j * 3 + c] - positions[i * 3 + c]);
    const e2 = [0, 1, 2].map((c) => positions[k * 3 + c] - positions[i * 3 + c]);
    const cross = [e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]];
    let dot = 0;
    for (let c = 0; c < 3; c++) dot += cross[c] * (normals[i * 3 + c] + normals[j * 3 + c] + normals[k * 3 + c]);
    if (dot < 0) {
      indices[t + 1] = k;
      indices[t + 2] = j;
    }
  }
}
