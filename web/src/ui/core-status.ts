// What the core worker is busy with, shown once it has run long enough to be noticed: the page
// stays live meanwhile (the 3D view orbits the last frame, the panel and the editor take input).
import type { CoreBusy } from '../core/core-client';

/** Below this a request's wait is not worth a message: it shows as the next frame. */
const SHOW_AFTER_MS = 150;

export class CoreStatus {
  readonly element: HTMLElement;

  constructor(after: HTMLElement) {
    this.element = document.createElement('div');
    this.element.className = 'core-status';
    this.element.dataset.testid = 'core-busy';
    this.element.setAttribute('role', 'status');
    this.element.hidden = true;
    after.after(this.element);
  }

  /** Called once per display refresh with what the worker runs now (undefined: idle). */
  show(busy: CoreBusy | undefined): void {
    if (!busy || busy.ms < SHOW_AFTER_MS) {
      if (!this.element.hidden) this.element.hidden = true;
      return;
    }
    const part = busy.progress !== undefined ? ` ${Math.floor(100 * busy.progress)}%` : '';
    const text = `${describe(busy)}…${part} (${(busy.ms / 1000).toFixed(1)} s)`;
    if (this.element.textContent !== text) this.element.textContent = text;
    this.element.dataset.op = busy.op.op;
    this.element.hidden = false;
  }
}

function describe(busy: CoreBusy): string {
  const op = busy.op;
  switch (op.op) {
    case 'goto':
      return `Computing frame ${op.frame}`;
    case 'setParams':
      return 'Applying the parameters';
    case 'open':
      return 'Opening the scene';
    case 'setCape':
      return 'Building the imported cape';
    case 'setAvatar':
      return 'Building the avatar’s body';
    case 'frameHash':
      return 'Hashing frames';
    default:
      return 'The core is working';
  }
}
