// An imported avatar's rig handed to a core: the ImportedRig's plain arrays (read-rig.ts) made
// into a Rig (clips looping, as three.js's LoopRepeat plays them), given to Billow's
// setAvatarSkeleton with the avatar's mesh, and freed (the core copies what it needs). The core
// worker, the export worker and the bake command all go through here, so each core rides the
// same rig.
import { Rig } from './billow';
import type { Billow, ClipInfo } from './billow';
import type { ImportedRig } from '../import/read-rig';

/** The core's Rig of an imported rig: its skeleton, every clip (looping) and the mesh's skin. */
export function rigOfImported(rig: ImportedRig): Rig {
  return new Rig(
    rig,
    rig.clips.map((clip) => ({ name: clip.name, channels: clip.channels, looping: true })),
    { joints: rig.skinJoints, weights: rig.skinWeights },
  );
}

/**
 * Gives `billow` (which has the avatar `positions` / `indices` from setAvatar) the avatar's rig;
 * returns the clips it can now play. Throws BillowError naming what does not fit; the core's
 * previous state stays.
 */
export function setAvatarRig(billow: Billow, rig: ImportedRig, positions: Float32Array, indices: Uint32Array): ClipInfo[] {
  const handle = rigOfImported(rig);
  try {
    return billow.setAvatarSkeleton(handle, positions, indices);
  } finally {
    handle.dispose();
  }
}
