// The keyboard shortcuts, shown with `?` and closed with Esc (or a click outside). The list is data,
// so the overlay, the docs (docs/links.md) and the key handler stay easy to compare.

const SHORTCUTS: readonly { keys: string[]; action: string }[] = [
  { keys: ['Space'], action: 'Play / pause' },
  { keys: ['←', '→'], action: 'Previous / next frame (with Shift: 10 frames)' },
  { keys: ['Ctrl Z'], action: 'Undo (⌘ Z on macOS)' },
  { keys: ['Ctrl Shift Z', 'Ctrl Y'], action: 'Redo (⌘ Shift Z on macOS)' },
  { keys: ['A'], action: 'Add an emitter' },
  { keys: ['D'], action: 'Duplicate the selected emitter' },
  { keys: ['Delete', 'Backspace'], action: 'Delete the selected emitter' },
  { keys: ['Shift + drag a tip'], action: 'Aim in 15° steps' },
  { keys: ['?'], action: 'Show these shortcuts' },
  { keys: ['Esc'], action: 'Close this list' },
];

export class ShortcutsOverlay {
  private root: HTMLElement | undefined;
  private returnFocus: Element | null = null;

  constructor(private readonly host: HTMLElement) {}

  get isOpen(): boolean {
    return this.root !== undefined;
  }

  toggle(): void {
    if (this.isOpen) this.close();
    else this.open();
  }

  open(): void {
    if (this.root) return;
    this.returnFocus = document.activeElement;
    const root = document.createElement('div');
    root.className = 'shortcuts-backdrop';
    root.addEventListener('pointerdown', (e) => {
      if (e.target === root) this.close();
    });
    const box = document.createElement('div');
    box.className = 'shortcuts';
    box.setAttribute('role', 'dialog');
    box.setAttribute('aria-modal', 'true');
    box.setAttribute('aria-labelledby', 'shortcuts-title');
    box.tabIndex = -1;
    const title = document.createElement('h2');
    title.id = 'shortcuts-title';
    title.textContent = 'Keyboard shortcuts';
    const table = document.createElement('table');
    for (const { keys, action } of SHORTCUTS) {
      const row = table.insertRow();
      const keyCell = row.insertCell();
      keys.forEach((key, i) => {
        if (i > 0) keyCell.append(' / ');
        const kbd = document.createElement('kbd');
        kbd.textContent = key;
        keyCell.append(kbd);
      });
      row.insertCell().textContent = action;
    }
    const note = document.createElement('p');
    note.className = 'shortcuts-note';
    note.textContent =
      'Keys do nothing while you type in a field. Drag an arrow’s base to move it, its tip to aim it; its length is the distance the wind travels in one second.';
    const close = document.createElement('button');
    close.type = 'button';
    close.className = 'panel-action shortcuts-close';
    close.textContent = 'Close';
    close.addEventListener('click', () => this.close());
    box.append(title, table, note, close);
    root.append(box);
    this.host.append(root);
    this.root = root;
    box.focus();
  }

  close(): void {
    if (!this.root) return;
    this.root.remove();
    this.root = undefined;
    if (this.returnFocus instanceof HTMLElement) this.returnFocus.focus();
  }
}
