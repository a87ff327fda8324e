import { describe, expect, it } from 'vitest';
import { crestOutline } from '../src/editor/draw-live-layer';
import { ViewTransform } from '../src/editor/view-transform';

/** The path calls a canvas receives, recorded. */
function recorder(): { ctx: CanvasRenderingContext2D; calls: { name: string; args: number[] }[] } {
  const calls: { name: string; args: number[] }[] = [];
  const record =
    (name: string) =>
    (...args: number[]) =>
      calls.push({ name, args });
  const ctx = { arc: record('arc'), ellipse: record('ellipse') } as unknown as CanvasRenderingContext2D;
  return { ctx, calls };
}

/** One peak at (0.5, 0.5) of weight 0.2 and ridge vector (ru, rv), stride 7. */
function peak(ru: number, rv: number): Float32Array {
  return Float32Array.from([0.5, 0.5, 0.05, 0.2, 0, ru, rv]);
}

function view(rotation = 0): ViewTransform {
  const t = new ViewTransform();
  t.setSize(800, 600);
  t.fit([0, 0, 1.3, 1.1]);
  t.setRotation(rotation);
  return t;
}

describe('crestOutline', () => {
  it('draws a round crest as a circle of its weight', () => {
    const { ctx, calls } = recorder();
    const t = view();
    crestOutline(ctx, t, peak(1, 0), 0);
    expect(calls).toHaveLength(1);
    expect(calls[0].name).toBe('arc');
    expect(calls[0].args[2]).toBeCloseTo(t.toScreenLength(0.2), 4);
  });

  it('draws a ridged crest as an ellipse along its ridge vector, as long as its ratio', () => {
    for (const rotation of [0, Math.PI / 2, 0.7]) {
      const { ctx, calls } = recorder();
      const t = view(rotation);
      // Wind along u: the ridge runs along v, three times the weight.
      crestOutline(ctx, t, peak(0, 3), 0);
      expect(calls).toHaveLength(1);
      const [x, y, long, short, angle] = calls[0].args;
      expect(calls[0].name).toBe('ellipse');
      expect(long).toBeCloseTo(3 * t.toScreenLength(0.2), 4);
      expect(short).toBeCloseTo(t.toScreenLength(0.2), 4);
      // The long axis's end lands where the model point weight × ridge away lands.
      const end = t.toScreen(0.5, 0.5 + Math.fround(0.2) * 3);
      expect(x + long * Math.cos(angle)).toBeCloseTo(end.x, 3);
      expect(y + long * Math.sin(angle)).toBeCloseTo(end.y, 3);
    }
  });
});
