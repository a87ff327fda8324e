// The paint's undo: each stroke is one revision, kept as what it changed (the vertices and their
// values before and after), so a long session of strokes on a 100k-vertex cape costs memory in
// proportion to the painted area, not a copy of the paint per step.
//
// How it joins the app's undo: the app's undo entries are { params, paint: revision }. A stroke
// commits a new entry with the same params and the stroke's revision; undo and redo restore the
// entry's params and move the paint to its revision (goTo). The history is linear like the undo
// stack: a stroke made after undoing drops the revisions past the current one, exactly as the undo
// stack drops its redo entries, so every revision an undo entry names still exists.
import { clonePaint } from './paint-brush';
import type { Paint, StrokeChange } from './paint-brush';

export class PaintHistory {
  private readonly paintNow: Paint;
  private readonly steps: StrokeChange[] = [];
  private at = 0;

  constructor(start: Paint) {
    this.paintNow = clonePaint(start);
  }

  /** The current revision: 0 for the paint the history started with, +1 per stroke kept. */
  get revision(): number {
    return this.at;
  }

  /** The paint at the current revision (the history's own arrays: copy before keeping). */
  get paint(): Paint {
    return this.paintNow;
  }

  /** Records a stroke's change as the next revision; returns that revision. */
  commit(change: StrokeChange): number {
    this.steps.length = this.at;
    this.apply(change, 'after');
    this.steps.push(change);
    this.at = this.steps.length;
    return this.at;
  }

  /** Moves the paint to `revision` (clamped to the revisions kept); returns whether it changed. */
  goTo(revision: number): boolean {
    const target = Math.max(0, Math.min(this.steps.length, Math.floor(revision)));
    if (target === this.at) return false;
    while (this.at > target) this.apply(this.steps[--this.at], 'before');
    while (this.at < target) this.apply(this.steps[this.at++], 'after');
    return true;
  }

  private apply(change: StrokeChange, side: 'before' | 'after'): void {
    const values = change[side];
    change.vertices.forEach((v, k) => {
      this.paintNow.pins[v] = values.pins[k];
      this.paintNow.response[v] = values.response[k];
    });
  }
}
