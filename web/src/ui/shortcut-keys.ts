// The keys that SHORTCUTS (shortcuts-overlay.ts) lists, turned into the app's actions.
import type { ShortcutsOverlay } from './shortcuts-overlay';

/** What the keys do; the app supplies each. */
interface ShortcutActions {
  undo(): void;
  redo(): void;
  togglePlay(): void;
  /** Moves the playhead by `frames` (negative: back). */
  stepBy(frames: number): void;
  addEmitter(): void;
  duplicateEmitter(): void;
  deleteEmitter(): void;
}

/** Listens for the shortcuts on the whole window; `overlay` is the list that `?` shows. */
export function bindShortcutKeys(target: Window, overlay: ShortcutsOverlay, actions: ShortcutActions): void {
  target.addEventListener('keydown', (e) => onKey(e, overlay, actions));
}

function onKey(e: KeyboardEvent, overlay: ShortcutsOverlay, actions: ShortcutActions): void {
  if (e.defaultPrevented) return;
  // Typing in a field keeps every key, including the field's own Ctrl+Z.
  if (isTextEntry(e.target)) return;
  if (overlay.isOpen) {
    if (e.key === 'Escape' || e.key === '?') {
      e.preventDefault();
      overlay.close();
    }
    return;
  }
  // Ctrl on Windows and Linux, Cmd on macOS.
  if ((e.ctrlKey || e.metaKey) && !e.altKey) {
    const key = e.key.toLowerCase();
    if (key === 'z') {
      e.preventDefault();
      if (e.shiftKey) actions.redo();
      else actions.undo();
    } else if (key === 'y' && !e.shiftKey) {
      e.preventDefault();
      actions.redo();
    }
    return;
  }
  if (e.ctrlKey || e.metaKey || e.altKey) return;
  if (e.code === 'Space') {
    e.preventDefault();
    if (!e.repeat) actions.togglePlay();
  } else if ((e.key === 'ArrowRight' || e.key === 'ArrowLeft') && !isRange(e.target)) {
    e.preventDefault();
    actions.stepBy((e.key === 'ArrowRight' ? 1 : -1) * (e.shiftKey ? 10 : 1));
  } else if (e.key === 'Delete' || e.key === 'Backspace') {
    e.preventDefault();
    if (!e.repeat) actions.deleteEmitter();
  } else if (e.key === '?') {
    e.preventDefault();
    overlay.open();
  } else if ((e.key === 'a' || e.key === 'A') && !e.repeat) {
    actions.addEmitter();
  } else if ((e.key === 'd' || e.key === 'D') && !e.repeat) {
    actions.duplicateEmitter();
  }
}

function isTextEntry(target: EventTarget | null): boolean {
  if (!(target instanceof HTMLElement)) return false;
  if (target.isContentEditable || target instanceof HTMLTextAreaElement || target instanceof HTMLSelectElement) {
    return true;
  }
  if (!(target instanceof HTMLInputElement)) return false;
  return !['range', 'checkbox', 'radio', 'button'].includes(target.type);
}

/** A focused slider keeps the arrow keys: they move it. */
function isRange(target: EventTarget | null): boolean {
  return target instanceof HTMLInputElement && target.type === 'range';
}
