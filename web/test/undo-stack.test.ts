// Undo/redo as a user meets it: each edit is a step, a gesture (drag, slider) is one step, redo is
// lost after a new edit, and nothing breaks at either end of the history.
import { describe, expect, it } from 'vitest';
import { UndoStack } from '../src/ui/undo-stack';

describe('UndoStack', () => {
  it('undoes and redoes single edits in order', () => {
    const s = new UndoStack({ x: 0 });
    s.commit({ x: 1 });
    s.commit({ x: 2 });
    expect(s.undo()).toEqual({ x: 1 });
    expect(s.undo()).toEqual({ x: 0 });
    expect(s.undo()).toBeUndefined();
    expect(s.present).toEqual({ x: 0 });
    expect(s.redo()).toEqual({ x: 1 });
    expect(s.redo()).toEqual({ x: 2 });
    expect(s.redo()).toBeUndefined();
    expect(s.canRedo).toBe(false);
    expect(s.canUndo).toBe(true);
  });

  it('makes one step of a gesture, however many changes it has', () => {
    const s = new UndoStack(0);
    for (let x = 1; x <= 50; x++) s.commit(x, 'drag-1');
    s.endGroup();
    expect(s.present).toBe(50);
    expect(s.undo()).toBe(0);
    expect(s.canUndo).toBe(false);
    expect(s.redo()).toBe(50);
  });

  it('starts a new step for the same key after the gesture ended, and for another key', () => {
    const s = new UndoStack(0);
    s.commit(1, 'slider:spacing');
    s.commit(2, 'slider:spacing');
    s.endGroup();
    s.commit(3, 'slider:spacing');
    s.commit(4, 'slider:step');
    expect(s.undo()).toBe(3);
    expect(s.undo()).toBe(2);
    expect(s.undo()).toBe(0);
  });

  it('does not lose the state before a gesture whose first change changed nothing', () => {
    const s = new UndoStack(0);
    s.commit(0, 'drag'); // a press without movement
    s.commit(5, 'drag');
    s.endGroup();
    expect(s.undo()).toBe(0);
  });

  it('adds no step for an edit that changes nothing', () => {
    const s = new UndoStack({ a: [1, 2] });
    s.commit({ a: [1, 2] });
    expect(s.canUndo).toBe(false);
  });

  it('clears redo on a new edit, and closes a gesture on undo', () => {
    const s = new UndoStack(0);
    s.commit(1);
    s.commit(2);
    s.undo();
    s.commit(7);
    expect(s.canRedo).toBe(false);
    expect(s.undo()).toBe(1);
    s.commit(8, 'drag');
    s.undo();
    s.commit(9, 'drag'); // same key after undo: a new step, the undone one stays undone
    expect(s.undo()).toBe(1);
  });

  it('keeps at most `limit` steps, dropping the oldest', () => {
    const s = new UndoStack(0, { limit: 3 });
    for (let x = 1; x <= 10; x++) s.commit(x);
    expect([s.undo(), s.undo(), s.undo(), s.undo()]).toEqual([9, 8, 7, undefined]);
  });
});
