// A small readout of where frame time goes: the core's evaluation, the copy into the GPU
// attributes, and the render. Smoothed and refreshed a few times a second so it can be read.

const SMOOTHING = 0.1;
const REFRESH_MS = 250;

export class Stats {
  private core = 0;
  private upload = 0;
  private render = 0;
  private fps = 0;
  private lastTick = 0;
  private lastShown = 0;
  private vertices = 0;

  constructor(private readonly element: HTMLElement) {}

  recordCore(ms: number): void {
    this.core += (ms - this.core) * SMOOTHING;
  }

  recordUpload(ms: number): void {
    this.upload += (ms - this.upload) * SMOOTHING;
  }

  recordRender(ms: number): void {
    this.render += (ms - this.render) * SMOOTHING;
  }

  setVertexCount(n: number): void {
    this.vertices = n;
  }

  /** Called once per display refresh. */
  tick(now: number): void {
    if (this.lastTick > 0) {
      const dt = now - this.lastTick;
      if (dt > 0) this.fps += (1000 / dt - this.fps) * SMOOTHING;
    }
    this.lastTick = now;
    if (now - this.lastShown < REFRESH_MS) return;
    this.lastShown = now;
    this.element.textContent =
      `core ${this.core.toFixed(2)} ms · upload ${this.upload.toFixed(2)} ms · ` +
      `render ${this.render.toFixed(1)} ms · ${Math.round(this.fps)} fps · ${this.vertices.toLocaleString('en')} vertices`;
  }
}
