import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { MAX_SCALE, MIN_SCALE, unionBounds, ViewTransform } from '../src/editor/view-transform';

const SEED = { seed: 20261213 }; // fixed, so a failure reproduces

function view(): ViewTransform {
  const t = new ViewTransform();
  t.setSize(800, 600);
  t.fit([0, 0, 1.3, 1.1]);
  return t;
}

describe('ViewTransform', () => {
  it('maps model to screen and back (what is drawn is what is picked)', () => {
    const t = view();
    fc.assert(
      fc.property(fc.double({ min: -5, max: 5, noNaN: true }), fc.double({ min: -5, max: 5, noNaN: true }), (u, v) => {
        const s = t.toScreen(u, v);
        const m = t.toModel(s.x, s.y);
        expect(m.u).toBeCloseTo(u, 9);
        expect(m.v).toBeCloseTo(v, 9);
      }),
      SEED,
    );
  });

  it('puts v up on screen, like the pattern drawn on paper', () => {
    const t = view();
    expect(t.toScreenY(1)).toBeLessThan(t.toScreenY(0));
    expect(t.toScreenX(1)).toBeGreaterThan(t.toScreenX(0));
  });

  it('fits the pattern inside the canvas with the margin', () => {
    const t = view();
    const a = t.toScreen(0, 0);
    const b = t.toScreen(1.3, 1.1);
    for (const p of [a, b]) {
      expect(p.x).toBeGreaterThanOrEqual(32 - 1e-9);
      expect(p.x).toBeLessThanOrEqual(800 - 32 + 1e-9);
      expect(p.y).toBeGreaterThanOrEqual(32 - 1e-9);
      expect(p.y).toBeLessThanOrEqual(600 - 32 + 1e-9);
    }
  });

  it('zooms about the cursor: the point under it stays under it', () => {
    fc.assert(
      fc.property(
        fc.double({ min: 0, max: 800, noNaN: true }),
        fc.double({ min: 0, max: 600, noNaN: true }),
        fc.double({ min: 0.5, max: 2, noNaN: true }),
        (x, y, factor) => {
          const t = view();
          const before = t.toModel(x, y);
          t.zoomAt(x, y, factor);
          const after = t.toScreen(before.u, before.v);
          expect(after.x).toBeCloseTo(x, 6);
          expect(after.y).toBeCloseTo(y, 6);
        },
      ),
      SEED,
    );
  });

  it('clamps zoom so the view can always come back', () => {
    const t = view();
    t.zoomAt(0, 0, 1e9);
    expect(t.scale).toBe(MAX_SCALE);
    t.zoomAt(0, 0, 1e-9);
    expect(t.scale).toBe(MIN_SCALE);
  });

  it('pans with the pointer', () => {
    const t = view();
    const p = t.toScreen(0.5, 0.5);
    t.panBy(10, -20);
    const q = t.toScreen(0.5, 0.5);
    expect(q.x - p.x).toBeCloseTo(10, 9);
    expect(q.y - p.y).toBeCloseTo(-20, 9);
  });

  it('gives a canvas matrix that agrees with toScreen', () => {
    const t = view();
    const dpr = 2;
    const [a, , , d, e, f] = t.canvasMatrix(dpr);
    expect(a * 0.7 + e).toBeCloseTo(t.toScreenX(0.7) * dpr, 9);
    expect(d * 0.3 + f).toBeCloseTo(t.toScreenY(0.3) * dpr, 9);
  });

  it('unions bounds and ignores non-finite boxes', () => {
    expect(unionBounds([0, 0, 1, 1], [0.5, -1, 2, 0.5], [NaN, 0, 1, 1])).toEqual([0, -1, 2, 1]);
    expect(unionBounds()).toEqual([0, 0, 1, 1]);
  });
});

describe('ViewTransform turned', () => {
  function turned(angle: number): ViewTransform {
    const t = new ViewTransform();
    t.setSize(800, 600);
    t.setRotation(angle);
    t.fit([0, 0, 1.3, 1.1]);
    return t;
  }

  it('maps model to screen and back at any rotation', () => {
    fc.assert(
      fc.property(
        fc.double({ min: -Math.PI, max: Math.PI, noNaN: true }),
        fc.double({ min: -5, max: 5, noNaN: true }),
        fc.double({ min: -5, max: 5, noNaN: true }),
        (angle, u, v) => {
          const t = turned(angle);
          const s = t.toScreen(u, v);
          const m = t.toModel(s.x, s.y);
          expect(m.u).toBeCloseTo(u, 9);
          expect(m.v).toBeCloseTo(v, 9);
        },
      ),
      SEED,
    );
  });

  it('a quarter turn counter-clockwise puts the pattern’s +u side at the top', () => {
    const t = turned(Math.PI / 2);
    // u grows upwards on screen (y down), v grows to the left.
    expect(t.toScreen(1, 0).y).toBeLessThan(t.toScreen(0, 0).y);
    expect(t.toScreen(1, 0).x).toBe(t.toScreen(0, 0).x);
    expect(t.toScreen(0, 1).x).toBeLessThan(t.toScreen(0, 0).x);
  });

  it('draws paths where it draws points: canvasMatrix agrees with toScreen', () => {
    const t = turned(0.7);
    const [a, b, c, d, e, f] = t.canvasMatrix(2);
    for (const [u, v] of [
      [0, 0],
      [1.3, 0.2],
      [-0.4, 1.1],
    ]) {
      const s = t.toScreen(u, v);
      // dpr 2: device pixels are twice the CSS pixels toScreen gives.
      expect((a * u + c * v + e) / 2).toBeCloseTo(s.x, 9);
      expect((b * u + d * v + f) / 2).toBeCloseTo(s.y, 9);
    }
  });

  it('fits the turned pattern inside the canvas with the margin', () => {
    const t = turned(0.5);
    for (const [u, v] of [
      [0, 0],
      [1.3, 0],
      [0, 1.1],
      [1.3, 1.1],
    ]) {
      const p = t.toScreen(u, v);
      expect(p.x).toBeGreaterThanOrEqual(32 - 1e-9);
      expect(p.x).toBeLessThanOrEqual(800 - 32 + 1e-9);
      expect(p.y).toBeGreaterThanOrEqual(32 - 1e-9);
      expect(p.y).toBeLessThanOrEqual(600 - 32 + 1e-9);
    }
  });

  it('turns directions as it turns points', () => {
    const t = turned(Math.PI / 2);
    // Model +u is screen up (−y) after a quarter turn counter-clockwise.
    const d = t.toScreenDirection(1, 0);
    expect(d.x).toBe(0);
    expect(d.y).toBe(-t.scale);
  });
});
