// The paint brush as a painter meets it: a stroke paints what is under it and nothing else, going
// over a place twice in one stroke changes nothing more, fast drags leave no gaps, welded copies
// along a seam are painted together, and undo returns the paint exactly.
import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { brushWeight, clonePaint, PaintStroke, VertexGrid, WeldGroups } from '../src/editor/paint-brush';
import type { BrushSettings, Paint } from '../src/editor/paint-brush';
import { PaintHistory } from '../src/editor/paint-history';

const SEED = 20_261_216;

/** A (n+1)² lattice of vertices over the unit square, row by row. */
function lattice(n: number): Float32Array {
  const uvs = new Float32Array(2 * (n + 1) * (n + 1));
  for (let r = 0; r <= n; r++) {
    for (let c = 0; c <= n; c++) {
      uvs[2 * (r * (n + 1) + c)] = c / n;
      uvs[2 * (r * (n + 1) + c) + 1] = r / n;
    }
  }
  return uvs;
}

function freshPaint(n: number): Paint {
  return { pins: new Uint8Array(n), response: new Float32Array(n).fill(1) };
}

const RESPONSE: BrushSettings = { mode: 'response', radius: 0.1, value: 0, falloff: 0.5 };

describe('brushWeight', () => {
  it('is 1 in the hard core, 0 at and beyond the rim, and falls monotonically between', () => {
    expect(brushWeight(0.05, 0.1, 0.5)).toBe(1);
    expect(brushWeight(0.1, 0.1, 0.5)).toBe(0);
    expect(brushWeight(0.2, 0.1, 0.5)).toBe(0);
    expect(brushWeight(0.075, 0.1, 0.5)).toBeCloseTo(0.5, 12); // the middle of the smoothstep
    expect(brushWeight(0.099, 0.1, 0)).toBe(1); // a hard brush
    let previous = 1;
    for (let d = 0; d <= 0.1; d += 0.001) {
      const w = brushWeight(d, 0.1, 1);
      expect(w).toBeLessThanOrEqual(previous);
      previous = w;
    }
  });
});

describe('VertexGrid', () => {
  it('finds exactly the vertices a brute-force search finds', () => {
    const uvs = new Float32Array(2 * 2000);
    let state = 12345;
    const random = (): number => ((state = (state * 1103515245 + 12345) >>> 0) / 2 ** 32) * 3 - 1;
    for (let i = 0; i < uvs.length; i++) uvs[i] = random();
    const grid = new VertexGrid(uvs);
    fc.assert(
      fc.property(
        fc.double({ min: -2, max: 3, noNaN: true }),
        fc.double({ min: -2, max: 3, noNaN: true }),
        fc.double({ min: 0, max: 1.5, noNaN: true }),
        (u, v, r) => {
          const found: number[] = [];
          grid.forEachWithin({ u, v }, r, (i) => found.push(i));
          const expected: number[] = [];
          for (let i = 0; i < 2000; i++) if (Math.hypot(uvs[2 * i] - u, uvs[2 * i + 1] - v) < r) expected.push(i);
          expect(found.sort((a, b) => a - b)).toEqual(expected);
        },
      ),
      { seed: SEED, numRuns: 200 },
    );
  });
});

describe('PaintStroke', () => {
  it('paints the response under the brush and leaves the rest', () => {
    const uvs = lattice(20);
    const grid = new VertexGrid(uvs);
    const start = freshPaint(grid.vertexCount);
    const stroke = new PaintStroke(grid, start, RESPONSE);
    stroke.addSample({ u: 0.5, v: 0.5 });
    const centre = 10 * 21 + 10;
    expect(stroke.paint.response[centre]).toBe(0); // inside the hard core: the brush's value
    expect(stroke.paint.response[centre + 4]).toBe(1); // 0.2 m away, beyond the radius
    // The diagonal neighbour, √2·0.05 m away, is in the soft rim: blended by the brush's weight there.
    const soft = stroke.paint.response[11 * 21 + 11];
    expect(soft).toBeCloseTo(1 - brushWeight(Math.SQRT2 * 0.05, 0.1, 0.5), 6);
    expect(soft).toBeGreaterThan(0.2); // about 0.37: neither untouched nor fully painted
    expect(soft).toBeLessThan(0.6);
    expect(start.response.every((r) => r === 1)).toBe(true); // the stroke works on a copy
    expect(stroke.takeChanged()).toBe(true);
    expect(stroke.takeChanged()).toBe(false);
  });

  it('changes nothing more going over the same place again in one stroke', () => {
    const grid = new VertexGrid(lattice(20));
    const soft = { ...RESPONSE, value: 0.25, falloff: 1 };
    const once = new PaintStroke(grid, freshPaint(grid.vertexCount), soft);
    once.addSample({ u: 0.5, v: 0.5 });
    const scrubbed = new PaintStroke(grid, freshPaint(grid.vertexCount), soft);
    for (let k = 0; k < 5; k++) {
      scrubbed.addSample({ u: 0.5, v: 0.5 });
      scrubbed.addSample({ u: 0.5, v: 0.5 });
    }
    expect(scrubbed.paint).toEqual(once.paint);
  });

  it('fills in between samples far apart, as slow samples along the same line would', () => {
    const grid = new VertexGrid(lattice(40));
    const fast = new PaintStroke(grid, freshPaint(grid.vertexCount), RESPONSE);
    fast.addSample({ u: 0.1, v: 0.5 });
    fast.addSample({ u: 0.9, v: 0.5 });
    // Every vertex on the line is inside the hard core of some filled-in sample.
    for (let c = 4; c <= 36; c++) expect(fast.paint.response[20 * 41 + c]).toBe(0);
  });

  it('pins on and off where the brush is at least half strength', () => {
    const grid = new VertexGrid(lattice(20));
    const pinned = new PaintStroke(grid, freshPaint(grid.vertexCount), { ...RESPONSE, mode: 'pin' });
    pinned.addSample({ u: 0, v: 1 });
    const corner = 20 * 21;
    expect(pinned.paint.pins[corner]).toBe(1);
    expect(pinned.paint.pins[corner + 3]).toBe(0); // 0.15 m: outside the radius
    expect(pinned.paint.response[corner]).toBe(1); // pin strokes leave the response
    const unpinned = new PaintStroke(grid, pinned.paint, { ...RESPONSE, mode: 'unpin' });
    unpinned.addSample({ u: 0, v: 1 });
    expect(unpinned.paint.pins.every((p) => p === 0)).toBe(true);
  });

  it('paints welded copies together, even where only one copy is under the brush', () => {
    // Vertex 0 at the brush, vertex 1 far away in uv but welded to it (the other side of a seam).
    const uvs = new Float32Array([0, 0, 5, 5, 6, 6]);
    const grid = new VertexGrid(uvs);
    const welds = new WeldGroups(new Uint32Array([0, 0, 2]));
    const stroke = new PaintStroke(grid, freshPaint(3), { ...RESPONSE, mode: 'pin' }, welds);
    stroke.addSample({ u: 0, v: 0 });
    expect(Array.from(stroke.paint.pins)).toEqual([1, 1, 0]);
  });

  it('reports only the vertices it changed', () => {
    const grid = new VertexGrid(lattice(4));
    const start = freshPaint(grid.vertexCount);
    const nothing = new PaintStroke(grid, start, { ...RESPONSE, value: 1 });
    nothing.addSample({ u: 0.5, v: 0.5 });
    expect(nothing.change()).toBeUndefined(); // painting the value a vertex already has
    const stroke = new PaintStroke(grid, start, RESPONSE);
    stroke.addSample({ u: 0.5, v: 0.5 });
    expect(Array.from(stroke.change()?.vertices ?? [])).toEqual([12]); // only the centre of a 0.25 m lattice is within 0.1 m
  });

  it('refuses a paint of another vertex count', () => {
    expect(() => new PaintStroke(new VertexGrid(lattice(2)), freshPaint(3), RESPONSE)).toThrow(/3 pins and 3 responses for 9 vertices/);
  });
});

describe('PaintHistory', () => {
  it('undoes and redoes strokes exactly, and drops undone strokes when a new one is made', () => {
    const grid = new VertexGrid(lattice(20));
    const history = new PaintHistory(freshPaint(grid.vertexCount));
    const original = clonePaint(history.paint);
    const strokeAt = (u: number, settings: BrushSettings): Paint => {
      const stroke = new PaintStroke(grid, history.paint, settings);
      stroke.addSample({ u, v: 0.5 });
      const change = stroke.change();
      expect(change).toBeDefined();
      history.commit(change!);
      return clonePaint(history.paint);
    };
    const afterFirst = strokeAt(0.3, RESPONSE);
    const afterSecond = strokeAt(0.35, { ...RESPONSE, mode: 'pin' });
    expect(history.revision).toBe(2);
    expect(history.goTo(1)).toBe(true);
    expect(history.paint).toEqual(afterFirst);
    expect(history.goTo(0)).toBe(true);
    expect(history.paint).toEqual(original);
    expect(history.goTo(2)).toBe(true);
    expect(history.paint).toEqual(afterSecond);
    expect(history.goTo(2)).toBe(false);

    history.goTo(1);
    const other = strokeAt(0.8, RESPONSE);
    expect(history.revision).toBe(2);
    expect(history.goTo(3)).toBe(false); // the undone stroke is gone
    expect(history.paint).toEqual(other);
  });
});
