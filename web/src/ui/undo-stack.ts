// Undo/redo over whole states (the app keeps Params, which are small). A continuous gesture (a drag
// of an emitter handle, a slider drag, typing into a number box) is one step: its changes carry the
// same group key and replace the step they opened until the group ends.

interface UndoStackOptions<T> {
  /** Steps kept; the oldest are dropped beyond this. */
  limit?: number;
  /** When two states are the same (a commit of an unchanged state adds no step). */
  equals?: (a: T, b: T) => boolean;
}

export class UndoStack<T> {
  private readonly past: T[] = [];
  private readonly future: T[] = [];
  private openGroup: string | undefined;
  /** Whether the open group has pushed its step yet (its first changes may have changed nothing). */
  private groupHasStep = false;
  private readonly limit: number;
  private readonly equals: (a: T, b: T) => boolean;

  constructor(
    private presentState: T,
    options: UndoStackOptions<T> = {},
  ) {
    this.limit = options.limit ?? 200;
    this.equals = options.equals ?? ((a, b) => JSON.stringify(a) === JSON.stringify(b));
  }

  /** The state after the last commit, undo or redo. */
  get present(): T {
    return this.presentState;
  }

  get canUndo(): boolean {
    return this.past.length > 0;
  }

  get canRedo(): boolean {
    return this.future.length > 0;
  }

  /**
   * Records a new state. With the `group` of the step that is still open, it replaces that step's
   * result instead of adding a step. Redo is cleared by any change.
   */
  commit(state: T, group?: string): void {
    const sameGroup = group !== undefined && group === this.openGroup;
    if (sameGroup && this.groupHasStep) {
      this.presentState = state;
      this.future.length = 0;
      return;
    }
    this.openGroup = group;
    this.groupHasStep = false;
    if (this.equals(state, this.presentState)) return;
    this.groupHasStep = true;
    this.past.push(this.presentState);
    if (this.past.length > this.limit) this.past.shift();
    this.presentState = state;
    this.future.length = 0;
  }

  /** Ends the open group: the next change is a new step even with the same key. */
  endGroup(): void {
    this.openGroup = undefined;
  }

  /** Goes one step back; returns the state to show, or undefined when there is nothing to undo. */
  undo(): T | undefined {
    this.openGroup = undefined;
    const previous = this.past.pop();
    if (previous === undefined) return undefined;
    this.future.push(this.presentState);
    this.presentState = previous;
    return previous;
  }

  /** Goes one step forward again; undefined when there is nothing to redo. */
  redo(): T | undefined {
    this.openGroup = undefined;
    const next = this.future.pop();
    if (next === undefined) return undefined;
    this.past.push(this.presentState);
    this.presentState = next;
    return next;
  }
}
