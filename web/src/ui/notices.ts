// Short messages for the user (a rejected value, a missing feature). Text only: nothing passed in
// is ever parsed as HTML.

type NoticeKind = 'info' | 'error';

export class Notices {
  constructor(private readonly root: HTMLElement) {}

  show(message: string, kind: NoticeKind = 'info', timeoutMs = 6000): void {
    const notice = document.createElement('div');
    notice.className = `notice notice-${kind}`;
    notice.setAttribute('role', kind === 'error' ? 'alert' : 'status');
    notice.textContent = message;
    const close = document.createElement('button');
    close.type = 'button';
    close.className = 'notice-close';
    close.setAttribute('aria-label', 'Dismiss');
    close.textContent = '×';
    close.addEventListener('click', () => notice.remove());
    notice.append(close);
    this.root.append(notice);
    while (this.root.childElementCount > 3) this.root.firstElementChild?.remove();
    if (timeoutMs > 0) setTimeout(() => notice.remove(), timeoutMs);
  }
}
