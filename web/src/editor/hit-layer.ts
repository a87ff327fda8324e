// Hit-testing for the editor: whatever can be pointed at registers a shape in screen space while it
// is drawn, and pick() answers "what is under the cursor". Pan/zoom never need a separate pass, and
// new kinds of targets (the emitter handles) only register shapes with a higher priority.

/** Something under the pointer: a kind (e.g. 'peak', 'emitter-origin') and an index in its list. */
export interface HitTarget {
  kind: string;
  index: number;
}

interface Circle {
  x: number;
  y: number;
  r: number;
  priority: number;
  target: HitTarget;
}

export class HitLayer {
  private circles: Circle[] = [];

  clear(): void {
    this.circles.length = 0;
  }

  /** Registers a disc of radius `r` pixels. Higher priority wins over lower when both contain the point. */
  addCircle(x: number, y: number, r: number, target: HitTarget, priority = 0): void {
    this.circles.push({ x, y, r, priority, target });
  }

  /** The highest-priority target containing (x, y); among equals, the one whose centre is nearest. */
  pick(x: number, y: number): HitTarget | undefined {
    let best: Circle | undefined;
    let bestDist = Infinity;
    for (const c of this.circles) {
      const d = Math.hypot(x - c.x, y - c.y);
      if (d > c.r) continue;
      if (!best || c.priority > best.priority || (c.priority === best.priority && d < bestDist)) {
        best = c;
        bestDist = d;
      }
    }
    return best?.target;
  }

  get size(): number {
    return this.circles.length;
  }
}
