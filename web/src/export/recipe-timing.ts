/** Export timing that a recipe implies unless the caller overrides it. */
export interface RecipeTiming {
  /** The recipe's `frameRate`, else 30. */
  fps: number;
  /** The recipe's seamless loop length `loopFrames` (frame f + T is frame f), 0 for none. */
  loopFrames: number;
}

/** Reads fps and the loop length from a recipe (params object); missing or odd fields give 30 fps, no loop. */
export function recipeTiming(params: Record<string, unknown> | undefined): RecipeTiming {
  const fps = params?.frameRate;
  const loopFrames = params?.loopFrames;
  return {
    fps: typeof fps === 'number' && fps > 0 ? fps : 30,
    loopFrames: typeof loopFrames === 'number' && Number.isInteger(loopFrames) && loopFrames > 0 ? loopFrames : 0,
  };
}

/**
 * Whether an export of `frameCount` frames closes its loop unless told otherwise: when the recipe
 * loops and the range is a whole number of its loops, so that the frame after the last is the
 * first (closing any other range would add a jump).
 */
export function loopsByDefault(timing: RecipeTiming, frameCount: number): boolean {
  return timing.loopFrames > 0 && frameCount > 0 && frameCount % timing.loopFrames === 0;
}
