// When the core traps or the 3D view loses its GPU context, the page says so and offers Reload:
// the link in the address bar and the imports kept in the browser (import-store.ts) bring back
// the same scene in a fresh page, with a fresh core (the failed one is never called again).

export interface FailurePanelOptions {
  /** Before reloading: writes what the address bar must hold (UrlSync.flush). */
  beforeReload: () => void;
  reload: () => void;
}

export class FailurePanel {
  private element: HTMLElement | undefined;

  constructor(
    private readonly root: HTMLElement,
    private readonly options: FailurePanelOptions,
  ) {}

  get shown(): boolean {
    return this.element !== undefined;
  }

  /** Shows `title` and `detail` (text only: a message may quote a file's name) with Reload. */
  show(title: string, detail: string): void {
    if (this.element) {
      // The first failure is the cause; later ones follow from it.
      return;
    }
    const box = document.createElement('div');
    box.className = 'failure-panel';
    box.dataset.testid = 'failure';
    box.setAttribute('role', 'alertdialog');
    const heading = document.createElement('strong');
    heading.textContent = title;
    const text = document.createElement('p');
    text.textContent = `${detail} Reload opens the same scene again: the link and your imported files are kept.`;
    const button = document.createElement('button');
    button.type = 'button';
    button.textContent = 'Reload';
    button.dataset.testid = 'reload';
    button.addEventListener('click', () => {
      this.options.beforeReload();
      this.options.reload();
    });
    box.append(heading, text, button);
    this.root.append(box);
    this.element = box;
    button.focus();
  }
}
