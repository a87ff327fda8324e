// The brush's glue as the app drives it: many pointer moves in a frame reach the core once, a stroke
// is one revision, and moving to an earlier revision gives the core the earlier paint.
import { describe, expect, it } from 'vitest';
import { BRUSH_DEFAULTS } from '../src/editor/paint-brush';
import { PaintController } from '../src/editor/paint-controller';
import type { PaintCore } from '../src/editor/paint-controller';

/** A stand-in core over an n×n lattice: deformability = response where unpinned, 0 where pinned. */
class FakeCore implements PaintCore {
  calls = 0;
  pins: Uint8Array;
  resp: Float32Array;
  refuse = false;
  constructor(readonly n: number) {
    this.pins = new Uint8Array(n * n);
    this.resp = new Float32Array(n * n).fill(1);
  }
  setPaint(pins: Uint8Array, response: Float32Array): void {
    if (this.refuse) throw new Error('response: a value is not in 0–1');
    this.calls++;
    this.pins = new Uint8Array(pins);
    this.resp = new Float32Array(response);
  }
  pinned(): Uint8Array {
    return new Uint8Array(this.pins);
  }
  response(): Float32Array {
    return new Float32Array(this.resp);
  }
  welds(): Uint32Array {
    return Uint32Array.from({ length: this.n * this.n }, (_, i) => i);
  }
  deformability(): Float32Array {
    return this.resp.map((r, i) => (this.pins[i] ? 0 : r));
  }
  uvs(): Float32Array {
    const uvs = new Float32Array(2 * this.n * this.n);
    for (let i = 0; i < this.n * this.n; i++) {
      uvs[2 * i] = (i % this.n) / (this.n - 1);
      uvs[2 * i + 1] = Math.floor(i / this.n) / (this.n - 1);
    }
    return uvs;
  }
}

describe('PaintController', () => {
  it('gives the core the paint at most once per frame, and a stroke is one revision', () => {
    const core = new FakeCore(21);
    const paint = new PaintController();
    paint.setTemplate(core.uvs(), core);
    const brush = { ...BRUSH_DEFAULTS, radius: 0.1, value: 0, falloff: 0 };
    paint.beginStroke({ u: 0.1, v: 0.5 }, brush);
    for (let k = 1; k <= 20; k++) paint.moveStroke({ u: 0.1 + k * 0.02, v: 0.5 });
    const k = paint.frame(core, () => {});
    expect(core.calls).toBe(1); // 21 samples, one frame: one call
    expect(k?.[10 * 21 + 10]).toBe(0); // the centre, under the stroke, no longer deforms
    expect(paint.frame(core, () => {})).toBeUndefined(); // nothing new: no call
    expect(core.calls).toBe(1);
    expect(paint.endStroke()).toBe(1);
    expect(paint.revision).toBe(1);

    paint.goTo(0);
    const restored = paint.frame(core, () => {});
    expect(restored?.every((x) => x === 1)).toBe(true); // back to the paint before the stroke
    expect(core.calls).toBe(2);
  });

  it('makes no revision of a stroke that changed nothing', () => {
    const core = new FakeCore(5);
    const paint = new PaintController();
    paint.setTemplate(core.uvs(), core);
    paint.beginStroke({ u: 0.5, v: 0.5 }, { ...BRUSH_DEFAULTS, mode: 'unpin' });
    expect(paint.endStroke()).toBeUndefined();
    expect(paint.revision).toBe(0);
  });

  it('reports a paint the core refuses, and tries again only after the next change', () => {
    const core = new FakeCore(5);
    core.refuse = true;
    const paint = new PaintController();
    paint.setTemplate(core.uvs(), core);
    paint.beginStroke({ u: 0.5, v: 0.5 }, BRUSH_DEFAULTS);
    const errors: unknown[] = [];
    expect(paint.frame(core, (e) => errors.push(e))).toBeUndefined();
    expect(errors).toHaveLength(1);
    expect(paint.frame(core, (e) => errors.push(e))).toBeUndefined();
    expect(errors).toHaveLength(1);
  });
});
