/** Export timing that a recipe implies unless the caller overrides it. */
interface RecipeTiming {
  /** The recipe's `frameRate`, else 30. */
  fps: number;
  /**
   * The recipe's `loop` field: `loop: true` or `loop: { enabled: true, ... }`. The core's own loop
   * setting, `loopFrames`, is not read here.
   */
  loop: boolean;
}

/** Reads fps and loop from a recipe (params object); missing or odd fields give 30 fps, no loop. */
export function recipeTiming(params: Record<string, unknown> | undefined): RecipeTiming {
  const fps = params?.frameRate;
  const loop = params?.loop;
  let looping = false;
  if (typeof loop === 'boolean') looping = loop;
  else if (loop && typeof loop === 'object' && 'enabled' in loop) looping = Boolean(loop.enabled);
  return { fps: typeof fps === 'number' && fps > 0 ? fps : 30, loop: looping };
}
