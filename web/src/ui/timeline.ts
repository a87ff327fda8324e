// The timeline bar: play/pause, step, scrub, frame counter, end frame and speed, a mark over the
// scrub bar for every key frame and one under it for every crest edit. It only reports what the
// user asked for; the app owns the playback state, the keys and the edits and calls show(),
// showKeys() and showCrestEdits() with them.
import type { CrestEdit, Ease } from '../core/billow';
import { crestEditTitle } from '../editor/crest-edits';
import type { KeyMark } from '../keys/track-edits';
import { keyIcon } from './key-icon';

interface TimelineHandlers {
  togglePlay: () => void;
  step: (delta: number) => void;
  seek: (frame: number) => void;
  setSpeed: (speed: number) => void;
  setEnd: (frame: number) => void;
  /** What the marks do to the keys at their frame. */
  keys: {
    /** What the user calls a track's field ("Emitter 1 speed"). */
    label: (field: string) => string;
    /** Moves the keys at `from` to `to`; false when refused (the app says why). */
    move: (from: number, to: number) => boolean;
    remove: (frame: number) => void;
    setEase: (frame: number, ease: Ease) => void;
  };
  /** What the crest edits' marks do, by the edit's index in the scene's list. */
  crestEdits: {
    /** Goes to the edit's frame and selects its peak. */
    select: (index: number) => void;
    remove: (index: number) => void;
  };
}

interface TimelineState {
  frame: number;
  end: number;
  /** When a parameter fixes the end (a seamless loop), its name; the end field is then read-only. */
  endLockedBy?: string | undefined;
  frameRate: number;
  playing: boolean;
}

const SPEEDS = [0.25, 0.5, 1, 2, 4] as const;

const EASES: { ease: Ease; label: string }[] = [
  { ease: 'constant', label: 'Constant' },
  { ease: 'linear', label: 'Linear' },
  { ease: 'smooth', label: 'Smooth (ease in/out)' },
];

/** The scrub bar's thumb width (px), as styles.css draws it: frame f sits this far in from each end. */
const THUMB_PX = 16;

/** A press that moves less than this (px) is a click on the mark, not a drag. */
const DRAG_PX = 3;

export class Timeline {
  private readonly play: HTMLButtonElement;
  private readonly scrub: HTMLInputElement;
  private readonly counter: HTMLElement;
  private readonly time: HTMLElement;
  private readonly end: HTMLInputElement;
  private scrubbing = false;
  private readonly marks: HTMLElement;
  private readonly editMarks: HTMLElement;
  private shownEdits = '';
  private readonly keyTools: HTMLElement;
  private readonly easeSelect: HTMLSelectElement;
  /** The frame of the selected mark, if one is (kept while no mark is there: an undo brings it back). */
  private selected: number | undefined;
  private shownMarks: { marks: KeyMark[]; end: number; signature: string } = { marks: [], end: 0, signature: '' };
  /** Set by a drag that just ended, so the click that follows it does not select. */
  private dragged = false;
  private readonly handlers: TimelineHandlers;

  constructor(
    private readonly root: HTMLElement,
    handlers: TimelineHandlers,
  ) {
    root.replaceChildren();
    this.play = button('play', 'Play (Space)', handlers.togglePlay);
    const back = button('step-back', 'Previous frame (←)', () => handlers.step(-1));
    back.append(icon(ICONS.stepBack));
    const forward = button('step', 'Next frame (→)', () => handlers.step(1));
    forward.append(icon(ICONS.stepForward));

    this.scrub = document.createElement('input');
    this.scrub.type = 'range';
    this.scrub.min = '0';
    this.scrub.step = '1';
    this.scrub.className = 'timeline-scrub';
    this.scrub.setAttribute('aria-label', 'Frame');
    this.scrub.addEventListener('input', () => {
      this.scrubbing = true;
      handlers.seek(Number(this.scrub.value));
    });
    this.scrub.addEventListener('change', () => {
      this.scrubbing = false;
    });

    this.counter = document.createElement('span');
    this.counter.className = 'timeline-frame';
    this.counter.dataset.testid = 'frame-counter';
    this.time = document.createElement('span');
    this.time.className = 'timeline-time';

    this.end = document.createElement('input');
    this.end.type = 'number';
    this.end.min = '1';
    this.end.step = '1';
    this.end.className = 'timeline-end';
    this.end.title = 'Last frame: playback loops back to 0 after it';
    this.end.setAttribute('aria-label', 'End frame');
    this.end.addEventListener('change', () => {
      const value = Math.round(Number(this.end.value));
      if (Number.isFinite(value) && value >= 1) handlers.setEnd(value);
    });

    const speed = document.createElement('select');
    speed.className = 'timeline-speed';
    speed.title = 'Playback speed';
    speed.setAttribute('aria-label', 'Playback speed');
    for (const s of SPEEDS) {
      const option = document.createElement('option');
      option.value = String(s);
      option.textContent = `${s}×`;
      option.selected = s === 1;
      speed.append(option);
    }
    speed.addEventListener('change', () => handlers.setSpeed(Number(speed.value)));

    const endLabel = document.createElement('label');
    endLabel.className = 'timeline-label';
    endLabel.append('end', this.end);
    const speedLabel = document.createElement('label');
    speedLabel.className = 'timeline-label';
    speedLabel.append('speed', speed);

    // The marks lie over the scrub bar, at the x the thumb takes at their frame.
    this.marks = document.createElement('div');
    this.marks.className = 'timeline-keys';
    const track = document.createElement('div');
    track.className = 'timeline-track';
    track.style.setProperty('--thumb', `${THUMB_PX}px`);
    this.editMarks = document.createElement('div');
    this.editMarks.className = 'timeline-crest-edits';
    track.append(this.scrub, this.marks, this.editMarks);

    this.keyTools = document.createElement('div');
    this.keyTools.className = 'timeline-key-tools';
    this.keyTools.hidden = true;
    this.easeSelect = document.createElement('select');
    this.easeSelect.className = 'timeline-ease';
    this.easeSelect.title = 'How the curve runs from the selected key to the next';
    this.easeSelect.setAttribute('aria-label', 'Interpolation from the selected key');
    const mixed = document.createElement('option');
    mixed.value = '';
    mixed.textContent = 'Mixed';
    mixed.disabled = true;
    this.easeSelect.append(mixed);
    for (const { ease, label } of EASES) {
      const option = document.createElement('option');
      option.value = ease;
      option.textContent = label;
      this.easeSelect.append(option);
    }
    this.easeSelect.addEventListener('change', () => {
      const ease = EASES.find((e) => e.ease === this.easeSelect.value)?.ease;
      if (ease !== undefined && this.selected !== undefined) handlers.keys.setEase(this.selected, ease);
      this.easeSelect.blur();
    });
    const remove = button('delete-key', 'Delete the keys at the selected frame (Delete)', () => {
      if (this.selected !== undefined) handlers.keys.remove(this.selected);
    });
    remove.textContent = 'Delete key';
    this.keyTools.append(this.easeSelect, remove);

    this.handlers = handlers;
    root.append(this.play, back, forward, track, this.counter, this.time, this.keyTools, endLabel, speedLabel);
  }

  /**
   * Shows a mark per key frame over the scrub bar, whose last frame is `end`. Rebuilt only when
   * the marks change (this runs on every frame of playback).
   */
  showKeys(marks: KeyMark[], end: number): void {
    const signature = JSON.stringify([marks, end, this.selected]);
    if (signature === this.shownMarks.signature) return;
    const focused = (document.activeElement as HTMLElement | null)?.dataset.keyFrame;
    this.shownMarks = { marks, end, signature };
    this.marks.replaceChildren(...marks.map((mark) => this.markButton(mark, end)));
    if (focused !== undefined) this.marks.querySelector<HTMLElement>(`[data-key-frame="${focused}"]`)?.focus();
    const selected = marks.find((m) => m.frame === this.selected);
    this.keyTools.hidden = selected === undefined;
    if (selected) this.easeSelect.value = selected.ease ?? '';
  }

  /** Shows a mark under the scrub bar per crest edit, at its frame. Rebuilt only when the edits change. */
  showCrestEdits(edits: readonly CrestEdit[], end: number): void {
    const signature = JSON.stringify([edits, end]);
    if (signature === this.shownEdits) return;
    this.shownEdits = signature;
    this.editMarks.replaceChildren(
      ...edits.map((edit, index) => {
        const b = document.createElement('button');
        b.type = 'button';
        b.className = 'timeline-crest-edit';
        b.dataset.editFrame = String(edit.frame);
        b.style.setProperty('--at', String(end > 0 ? Math.min(1, edit.frame / end) : 0));
        const what = crestEditTitle(edit);
        b.title = `${what} (click to go there and select the peak, Delete to remove)`;
        b.setAttribute('aria-label', what);
        b.append(ringIcon());
        b.addEventListener('click', () => {
          this.handlers.crestEdits.select(index);
          b.blur();
        });
        b.addEventListener('keydown', (e) => {
          if (e.key !== 'Delete' && e.key !== 'Backspace') return;
          e.preventDefault();
          e.stopPropagation();
          if (!e.repeat) this.handlers.crestEdits.remove(index);
        });
        return b;
      }),
    );
  }

  private markButton(mark: KeyMark, end: number): HTMLButtonElement {
    const b = document.createElement('button');
    b.type = 'button';
    b.className = 'timeline-key';
    b.dataset.keyFrame = String(mark.frame);
    b.style.setProperty('--at', String(end > 0 ? Math.min(1, mark.frame / end) : 0));
    const what = `Frame ${mark.frame}: ${mark.fields.map(this.handlers.keys.label).join(', ')}`;
    b.title = `${what} (click to go there, drag to move, Delete to remove)`;
    b.setAttribute('aria-label', `Key at ${what}`);
    b.setAttribute('aria-pressed', String(mark.frame === this.selected));
    b.append(keyIcon());
    b.addEventListener('click', () => {
      if (this.dragged) return;
      this.select(mark.frame);
      this.handlers.seek(mark.frame);
    });
    b.addEventListener('keydown', (e) => {
      if (e.key !== 'Delete' && e.key !== 'Backspace') return;
      // The keys at this frame, not the selected emitter (the app's Delete shortcut).
      e.preventDefault();
      e.stopPropagation();
      if (!e.repeat) this.handlers.keys.remove(mark.frame);
    });
    b.addEventListener('pointerdown', (e) => this.dragMark(b, mark.frame, e));
    return b;
  }

  private select(frame: number): void {
    this.selected = frame;
    const { marks, end } = this.shownMarks;
    this.shownMarks.signature = '';
    this.showKeys(marks, end);
  }

  /** A press on a mark: past DRAG_PX it drags the mark (whole frames, 0 … end), moving its keys on release. */
  private dragMark(b: HTMLButtonElement, from: number, down: PointerEvent): void {
    if (down.button !== 0) return;
    this.dragged = false;
    const rect = this.marks.getBoundingClientRect();
    const end = this.shownMarks.end;
    const frameAt = (x: number): number => {
      const t = (x - rect.left - THUMB_PX / 2) / Math.max(1, rect.width - THUMB_PX);
      return Math.min(end, Math.max(0, Math.round(t * end)));
    };
    let to = from;
    b.setPointerCapture(down.pointerId);
    const move = (e: PointerEvent): void => {
      if (!this.dragged && Math.abs(e.clientX - down.clientX) < DRAG_PX) return;
      this.dragged = true;
      to = frameAt(e.clientX);
      b.style.setProperty('--at', String(end > 0 ? to / end : 0));
    };
    const up = (): void => {
      b.removeEventListener('pointermove', move);
      b.removeEventListener('pointerup', up);
      b.removeEventListener('pointercancel', up);
      if (!this.dragged) return;
      // The click that follows the release is part of the drag.
      setTimeout(() => (this.dragged = false));
      this.shownMarks.signature = '';
      if (to !== from && this.handlers.keys.move(from, to) && this.selected === from) this.selected = to;
      // Back where it was until the moved keys come back from the core.
      this.showKeys(this.shownMarks.marks, end);
    };
    b.addEventListener('pointermove', move);
    b.addEventListener('pointerup', up);
    b.addEventListener('pointercancel', up);
  }

  show(state: TimelineState): void {
    if (this.play.dataset.icon !== String(state.playing)) {
      this.play.dataset.icon = String(state.playing);
      this.play.replaceChildren(icon(state.playing ? ICONS.pause : ICONS.play));
    }
    this.play.title = state.playing ? 'Pause (Space)' : 'Play (Space)';
    this.play.setAttribute('aria-pressed', String(state.playing));
    this.root.dataset.playing = String(state.playing);
    this.root.dataset.frame = String(state.frame);
    this.scrub.max = String(state.end);
    if (!this.scrubbing || document.activeElement !== this.scrub) this.scrub.value = String(state.frame);
    const digits = String(state.end).length;
    this.counter.textContent = `${String(state.frame).padStart(digits, '0')} / ${state.end}`;
    this.time.textContent = `${(state.frame / state.frameRate).toFixed(2)} s`;
    if (document.activeElement !== this.end) this.end.value = String(state.end);
    this.end.disabled = state.endLockedBy !== undefined;
    this.end.title = state.endLockedBy
      ? `Last frame of the seamless loop (set by ${state.endLockedBy})`
      : 'Last frame: playback loops back to 0 after it';
  }
}

// Inline SVG paths (16×16): icon fonts and emoji glyphs are missing on many machines.
const ICONS = {
  play: 'M4 2.5v11l9-5.5z',
  pause: 'M3.5 2.5h3v11h-3zM9.5 2.5h3v11h-3z',
  stepForward: 'M3 3v10l7-5zM11 3h2v10h-2z',
  stepBack: 'M13 3v10L6 8zM3 3h2v10H3z',
};

function icon(path: string): SVGSVGElement {
  const ns = 'http://www.w3.org/2000/svg';
  const svg = document.createElementNS(ns, 'svg');
  svg.setAttribute('viewBox', '0 0 16 16');
  svg.setAttribute('width', '14');
  svg.setAttribute('height', '14');
  svg.setAttribute('aria-hidden', 'true');
  const p = document.createElementNS(ns, 'path');
  p.setAttribute('d', path);
  p.setAttribute('fill', 'currentColor');
  svg.append(p);
  return svg;
}

/** A crest edit's mark: a 10×10 ring, coloured by the stylesheet. */
function ringIcon(): SVGSVGElement {
  const ns = 'http://www.w3.org/2000/svg';
  const svg = document.createElementNS(ns, 'svg');
  svg.setAttribute('viewBox', '0 0 10 10');
  svg.setAttribute('width', '10');
  svg.setAttribute('height', '10');
  svg.setAttribute('aria-hidden', 'true');
  const ring = document.createElementNS(ns, 'circle');
  ring.setAttribute('cx', '5');
  ring.setAttribute('cy', '5');
  ring.setAttribute('r', '3.4');
  ring.setAttribute('fill', 'none');
  ring.setAttribute('stroke', 'currentColor');
  ring.setAttribute('stroke-width', '1.8');
  svg.append(ring);
  return svg;
}

function button(name: string, title: string, onClick: () => void): HTMLButtonElement {
  const b = document.createElement('button');
  b.type = 'button';
  b.className = `timeline-button timeline-${name}`;
  b.title = title;
  b.setAttribute('aria-label', title);
  b.addEventListener('click', () => {
    onClick();
    // Keep Space for play/pause instead of re-clicking the focused button.
    b.blur();
  });
  return b;
}
