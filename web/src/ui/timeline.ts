// The timeline bar: play/pause, step, scrub, frame counter, end frame and speed. It only reports
// what the user asked for; the app owns the playback state and calls show() with it.

interface TimelineHandlers {
  togglePlay: () => void;
  step: (delta: number) => void;
  seek: (frame: number) => void;
  setSpeed: (speed: number) => void;
  setEnd: (frame: number) => void;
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

export class Timeline {
  private readonly play: HTMLButtonElement;
  private readonly scrub: HTMLInputElement;
  private readonly counter: HTMLElement;
  private readonly time: HTMLElement;
  private readonly end: HTMLInputElement;
  private scrubbing = false;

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

    root.append(this.play, back, forward, this.scrub, this.counter, this.time, endLabel, speedLabel);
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
