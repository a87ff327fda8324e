// An imported avatar's mesh posed on the page with the core's pose: linear blend skinning of its
// rest positions and normals by the frame's skinning matrices (FrameData.skinning) and the mesh's
// own skin (ImportedRig.skinJoints / skinWeights), as three.js skins: Σ w_i (S_i · p) for a
// position, the blend's 3×3 part for a normal (docs/model.md §20). Writes into the caller's
// arrays: nothing is allocated per frame.

/** The mesh at rest and its skin: four (joint, weight) pairs a vertex. */
export interface AvatarSkinInput {
  restPositions: Float32Array;
  restNormals: Float32Array;
  joints: Uint32Array;
  weights: Float32Array;
}

/**
 * Writes the mesh posed by `matrices` (16 column-major per joint) into `positions` and `normals`
 * (3 per vertex). False, and nothing written, when the arrays do not fit together (another rig's
 * pose, a mesh of another size).
 */
export function skinAvatar(skin: AvatarSkinInput, matrices: Float32Array, positions: Float32Array, normals: Float32Array): boolean {
  const { restPositions: rest, restNormals: restN, joints, weights } = skin;
  const n = rest.length / 3;
  const jointCount = matrices.length / 16;
  if (
    !Number.isInteger(jointCount) ||
    jointCount === 0 ||
    restN.length !== rest.length ||
    joints.length !== 4 * n ||
    weights.length !== 4 * n ||
    positions.length !== rest.length ||
    normals.length !== rest.length
  )
    return false;
  for (let v = 0; v < n; v++) {
    const px = rest[3 * v];
    const py = rest[3 * v + 1];
    const pz = rest[3 * v + 2];
    const nx = restN[3 * v];
    const ny = restN[3 * v + 1];
    const nz = restN[3 * v + 2];
    let x = 0;
    let y = 0;
    let z = 0;
    let mx = 0;
    let my = 0;
    let mz = 0;
    for (let k = 4 * v; k < 4 * v + 4; k++) {
      const w = weights[k];
      const j = joints[k];
      if (w === 0 || j >= jointCount) continue;
      const s = 16 * j;
      x += w * (matrices[s] * px + matrices[s + 4] * py + matrices[s + 8] * pz + matrices[s + 12]);
      y += w * (matrices[s + 1] * px + matrices[s + 5] * py + matrices[s + 9] * pz + matrices[s + 13]);
      z += w * (matrices[s + 2] * px + matrices[s + 6] * py + matrices[s + 10] * pz + matrices[s + 14]);
      mx += w * (matrices[s] * nx + matrices[s + 4] * ny + matrices[s + 8] * nz);
      my += w * (matrices[s + 1] * nx + matrices[s + 5] * ny + matrices[s + 9] * nz);
      mz += w * (matrices[s + 2] * nx + matrices[s + 6] * ny + matrices[s + 10] * nz);
    }
    positions[3 * v] = x;
    positions[3 * v + 1] = y;
    positions[3 * v + 2] = z;
    // A normal the blend collapses keeps its rest direction.
    const length = Math.sqrt(mx * mx + my * my + mz * mz);
    if (length > 1e-12) {
      normals[3 * v] = mx / length;
      normals[3 * v + 1] = my / length;
      normals[3 * v + 2] = mz / length;
    } else {
      normals[3 * v] = nx;
      normals[3 * v + 1] = ny;
      normals[3 * v + 2] = nz;
    }
  }
  return true;
}
