// Turns wall-clock time into whole animation frames at the scene's frame rate and the chosen
// speed. The core evaluates frame by frame, so playback steps it an integer number of times per
// display refresh and carries the fraction over.

/** At most this many core frames per display refresh; a slow machine drops time instead of spiralling. */
export const MAX_STEPS_PER_TICK = 4;

export class PlaybackClock {
  private carry = 0;

  constructor(
    public fps = 30,
    public speed = 1,
  ) {}

  /** Frames to advance for `dtSeconds` of wall-clock time. */
  advance(dtSeconds: number): number {
    if (!(dtSeconds > 0) || !(this.fps > 0) || !(this.speed > 0)) return 0;
    this.carry += dtSeconds * this.fps * this.speed;
    const whole = Math.floor(this.carry);
    if (whole > MAX_STEPS_PER_TICK) {
      this.carry = 0;
      return MAX_STEPS_PER_TICK;
    }
    this.carry -= whole;
    return whole;
  }

  reset(): void {
    this.carry = 0;
  }
}
