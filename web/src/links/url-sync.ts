// Keeps the address bar's hash on the current parameters. Edits replace the current history entry
// (history.replaceState), so dragging an arrow never floods Back; only discrete jumps such as
// choosing a preset push an entry, so Back returns to the scene before it. During a continuous edit
// the writes are throttled: browsers limit how often a page may call replaceState.

export type UrlWriteMode = 'replace' | 'push' | 'throttled';

/** Writes at most this often during a continuous edit (Chromium allows ~100 per 10 s). */
const THROTTLE_MS = 200;

export class UrlSync {
  private lastWrite = -Infinity;
  private timer: ReturnType<typeof setTimeout> | undefined;
  private queued: string | undefined;

  /** The hash (without `#`) this page wrote last; a hashchange to it is our own. */
  written = '';

  write(hash: string, mode: UrlWriteMode): void {
    if (mode === 'throttled') {
      this.queued = hash;
      const wait = this.lastWrite + THROTTLE_MS - performance.now();
      if (wait <= 0) this.flush();
      else this.timer ??= setTimeout(() => this.flush(), wait);
      return;
    }
    this.cancel();
    this.set(hash, mode === 'push');
  }

  /** Writes a throttled hash now, if one is waiting. */
  flush(): void {
    const hash = this.queued;
    this.cancel();
    if (hash !== undefined) this.set(hash, false);
  }

  private cancel(): void {
    if (this.timer !== undefined) clearTimeout(this.timer);
    this.timer = undefined;
    this.queued = undefined;
  }

  private set(hash: string, push: boolean): void {
    this.lastWrite = performance.now();
    this.written = hash;
    if (location.hash.slice(1) === hash) return;
    const url = `${location.pathname}${location.search}#${hash}`;
    try {
      if (push) history.pushState(null, '', url);
      else history.replaceState(history.state, '', url);
    } catch {
      // A browser that refuses (rate limit, sandboxed frame) keeps the old URL; Copy link still works.
    }
  }
}

/** Copies text to the clipboard: the async API where allowed, else a selected textarea. */
export async function copyText(text: string): Promise<boolean> {
  try {
    if (navigator.clipboard && window.isSecureContext) {
      await navigator.clipboard.writeText(text);
      return true;
    }
  } catch {
    // Permission denied or not focused: try the old way.
  }
  const area = document.createElement('textarea');
  area.value = text;
  area.setAttribute('readonly', '');
  area.style.position = 'fixed';
  area.style.opacity = '0';
  document.body.append(area);
  area.select();
  try {
    // Deprecated, but the only path left on plain-http origins and in older browsers.
    return document.execCommand('copy');
  } catch {
    return false;
  } finally {
    area.remove();
  }
}
