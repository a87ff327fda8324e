// The app: one Billow (the core) and the views of it. The app owns the playback state and is the
// only place that calls into the core per frame; views receive the core and copy what they need
// right away (wasm views are never kept across calls).
import { Billow, BillowError, defaultParams, paramLimits, presets, validateParams } from './core/billow';
import type { Params } from './core/billow';
import { PatternEditor } from './editor/pattern-editor';
import { Notices } from './ui/notices';
import { ParamsPanel } from './ui/params-panel';
import { PlaybackClock } from './ui/playback-clock';
import { Stats } from './ui/stats';
import { Timeline } from './ui/timeline';
import { createViewPanel } from './ui/view-panel';
import type { ViewOptions } from './ui/view-panel';
import { OFFSET_COLOUR_RANGE } from './view3d/cape-mesh';
import { CapeView } from './view3d/cape-view';

/** The export dialog (web/src/export/, issue 5), loaded on demand. */
interface ExportDialogModule {
  openExportDialog(getParams: () => Params): void | Promise<void>;
}

// A glob instead of a plain import('./export/export-dialog'): it resolves to nothing (rather than
// failing the build) while the export module does not exist yet, and to a lazy chunk once it does.
const exportDialogLoaders = import.meta.glob<ExportDialogModule>('./export/export-dialog.ts');

/** Playback loops back to frame 0 after this many seconds unless the user sets another end. */
const DEFAULT_LENGTH_SECONDS = 10;

export interface AppElements {
  patternPane: HTMLElement;
  patternCanvas: HTMLCanvasElement;
  tooltip: HTMLElement;
  capePane: HTMLElement;
  capeCanvas: HTMLCanvasElement;
  stats: HTMLElement;
  panel: HTMLElement;
  timeline: HTMLElement;
  notices: HTMLElement;
  offsetLegend: HTMLElement;
}

export class App {
  private readonly billow: Billow;
  private params: Params;
  private readonly capeView: CapeView;
  private readonly editor: PatternEditor;
  private readonly panel: ParamsPanel;
  private readonly timeline: Timeline;
  private readonly stats: Stats;
  private readonly notices: Notices;
  private readonly clock = new PlaybackClock();
  private playing = true;
  private end: number;
  private pending: Params | undefined;
  private frameDirty = true;
  private lastTick = 0;
  private deformability: Float32Array;
  private running = true;
  private exporting = false;

  constructor(el: AppElements) {
    this.notices = new Notices(el.notices);
    this.billow = new Billow(defaultParams());
    this.params = this.billow.params;
    this.clock.fps = this.params.frameRate;
    this.end = Math.round(DEFAULT_LENGTH_SECONDS * this.params.frameRate);
    this.deformability = this.billow.deformability();

    this.capeView = new CapeView(el.capeCanvas, el.capePane);
    this.capeView.setBody(this.billow.bodyCapsules());
    this.capeView.setTemplate(this.billow);
    el.capeCanvas.addEventListener('webglcontextlost', () =>
      this.notices.show('The GPU reset the 3D view; it comes back when the browser restores it.', 'error'),
    );

    this.editor = new PatternEditor(el.patternCanvas, el.patternPane, el.tooltip);
    this.editor.setFrame(this.billow, this.params.emitters, this.params.frameRate);
    this.editor.setTemplate(this.billow);

    const winds = presets();
    this.panel = new ParamsPanel(el.panel, this.params, paramLimits(), {
      presets: {
        names: winds.map((p) => p.name),
        choose: (index) => this.requestParams(structuredClone(winds[index].params)),
      },
      onChange: (next) => this.requestParams(next),
      actions: [
        { label: 'Export…', run: () => void this.openExport(), primary: true },
        { label: 'New seed', run: () => this.requestParams({ ...this.getParams(), seed: randomSeed() }) },
        { label: 'Reset', run: () => this.requestParams(defaultParams()) },
      ],
      describe: {
        pointRange: pointSliderRange(this.billow.patternBounds()),
        accepts: (p) => validateParams(p) === undefined,
      },
    });

    const range = `${Math.round(OFFSET_COLOUR_RANGE * 100)} cm`;
    const ramp = document.createElement('i');
    ramp.className = 'offset-ramp';
    el.offsetLegend.replaceChildren(`in −${range}`, ramp, `+${range} out`);
    createViewPanel(el.panel, (view: ViewOptions) => {
      this.editor.setLayers(view);
      this.capeView.cape.setShowOffsets(view.offsetColours, this.billow);
      this.capeView.setDisplay({ showAvatar: view.showAvatar, shadows: view.shadows });
      el.offsetLegend.hidden = !view.offsetColours;
    });

    this.timeline = new Timeline(el.timeline, {
      togglePlay: () => this.setPlaying(!this.playing),
      step: (delta) => this.stepBy(delta),
      seek: (frame) => this.seekTo(frame),
      setSpeed: (speed) => {
        this.clock.speed = speed;
      },
      setEnd: (frame) => {
        this.end = frame;
        this.frameDirty = true;
      },
    });

    this.stats = new Stats(el.stats);
    this.stats.setVertexCount(this.billow.vertexCount);
    window.addEventListener('keydown', (e) => this.onKey(e));
    requestAnimationFrame(this.tick);
  }

  /**
   * Asks for new parameters; they are applied on the next frame. Coalesced: sliders and drags fire
   * faster than frames, and a resolution change rebuilds the template. Every edit (panel, and the
   * editor's handles in issue 4) goes through here.
   */
  requestParams(next: Params): void {
    this.pending = next;
  }

  /** The parameters of the running animation (what an export or a link must reproduce). */
  getParams(): Params {
    return structuredClone(this.params);
  }

  setPlaying(playing: boolean): void {
    this.playing = playing;
    this.clock.reset();
    this.frameDirty = true;
  }

  private stepBy(delta: number): void {
    this.setPlaying(false);
    this.seekTo(Math.max(0, this.billow.frame + delta));
  }

  private seekTo(frame: number): void {
    this.coreCall(() => {
      if (frame === this.billow.frame + 1) this.billow.step();
      else this.billow.seek(frame);
    });
  }

  /** Times a call into the core and turns a failure into a visible notice and a paused app. */
  private coreCall(call: () => void): boolean {
    const t0 = performance.now();
    try {
      call();
      return true;
    } catch (error) {
      this.setPlaying(false);
      this.notices.show(`The core failed: ${messageOf(error)}`, 'error', 0);
      return false;
    } finally {
      this.stats.recordCore(performance.now() - t0);
      this.frameDirty = true;
    }
  }

  /** Applies new parameters; on rejection shows the core's message and keeps the previous state. */
  private applyParams(next: Params): void {
    const before = this.params;
    const vertexCount = this.billow.vertexCount;
    const triangleCount = this.billow.triangleCount;
    const t0 = performance.now();
    try {
      this.billow.setParams(next);
    } catch (error) {
      const message = messageOf(error);
      this.panel.showError(`${message}. Kept the previous value.`);
      this.panel.refresh(before);
      return;
    } finally {
      this.stats.recordCore(performance.now() - t0);
    }
    this.panel.showError(undefined);
    const after = this.billow.params;
    this.params = after;
    this.clock.fps = after.frameRate;
    if (
      this.billow.vertexCount !== vertexCount ||
      this.billow.triangleCount !== triangleCount ||
      after.resolution !== before.resolution
    ) {
      this.capeView.setTemplate(this.billow);
      this.editor.setTemplate(this.billow);
      this.deformability = this.billow.deformability();
      this.stats.setVertexCount(this.billow.vertexCount);
    } else {
      const k = this.billow.deformability();
      if (!sameValues(k, this.deformability)) {
        this.deformability = k;
        this.editor.setDeformability(k);
      }
    }
    this.capeView.setBody(this.billow.bodyCapsules());
    // In a seamless loop of T frames, frame f shows what frame f mod T shows: bring the playhead
    // into the loop without a visible change.
    const loop = this.loopFrames();
    if (loop > 0 && this.billow.frame >= loop) {
      const frame = this.billow.frame % loop;
      this.coreCall(() => this.billow.seek(frame));
    }
    // Show the normalised values (e.g. a unit direction) unless another edit is already queued.
    if (!this.pending) this.panel.refresh(after);
    this.frameDirty = true;
  }

  private loopFrames(): number {
    const loop = this.params.loopFrames;
    return typeof loop === 'number' && loop > 0 ? loop : 0;
  }

  /**
   * The last frame playback shows before wrapping to 0. In a seamless loop of T frames, frame T is
   * frame 0 again, so playback shows 0..T-1; otherwise it runs to the user's end frame.
   */
  private lastFrame(): number {
    const loop = this.loopFrames();
    return loop > 0 ? loop - 1 : this.end;
  }

  private readonly tick = (now: number): void => {
    if (!this.running) return;
    requestAnimationFrame(this.tick);
    const dt = this.lastTick > 0 ? (now - this.lastTick) / 1000 : 0;
    this.lastTick = now;

    if (this.pending) {
      const next = this.pending;
      this.pending = undefined;
      this.applyParams(next);
    }

    if (this.playing) {
      const steps = this.clock.advance(dt);
      if (steps > 0) {
        this.coreCall(() => {
          const last = this.lastFrame();
          for (let i = 0; i < steps; i++) {
            if (this.billow.frame >= last) this.billow.seek(0);
            else this.billow.step();
          }
        });
      }
    }

    if (this.frameDirty) {
      this.frameDirty = false;
      const t0 = performance.now();
      this.capeView.updateFrame(this.billow);
      this.stats.recordUpload(performance.now() - t0);
      this.editor.setFrame(this.billow, this.params.emitters, this.params.frameRate);
      this.timeline.show({
        frame: this.billow.frame,
        end: this.lastFrame(),
        endLockedBy: this.loopFrames() > 0 ? 'Loop length' : undefined,
        frameRate: this.params.frameRate,
        playing: this.playing,
      });
    }

    this.editor.render();
    const t1 = performance.now();
    if (this.capeView.render()) this.stats.recordRender(performance.now() - t1);
    this.stats.tick(now);
  };

  private onKey(e: KeyboardEvent): void {
    if (e.defaultPrevented || e.ctrlKey || e.metaKey || e.altKey) return;
    if (isTextEntry(e.target)) return;
    if (e.code === 'Space') {
      e.preventDefault();
      if (!e.repeat) this.setPlaying(!this.playing);
    } else if ((e.key === 'ArrowRight' || e.key === 'ArrowLeft') && !isRange(e.target)) {
      e.preventDefault();
      this.stepBy(e.key === 'ArrowRight' ? 1 : -1);
    }
  }

  private async openExport(): Promise<void> {
    if (this.exporting) return;
    const load = exportDialogLoaders['./export/export-dialog.ts'];
    if (!load) {
      this.notices.show('Export is not available in this build yet.', 'info');
      return;
    }
    this.exporting = true;
    try {
      const module = await load();
      await module.openExportDialog(() => this.getParams());
    } catch (error) {
      this.notices.show(`Export could not open: ${messageOf(error)}`, 'error');
    } finally {
      this.exporting = false;
    }
  }

  dispose(): void {
    this.running = false;
    this.panel.dispose();
    this.editor.dispose();
    this.capeView.dispose();
    this.billow.dispose();
  }
}

/** A fresh u32 seed. The seed then lives in Params, so the result is as reproducible as any other. */
function randomSeed(): number {
  return crypto.getRandomValues(new Uint32Array(1))[0];
}

function messageOf(error: unknown): string {
  if (error instanceof BillowError || error instanceof Error) return error.message;
  return String(error);
}

/** Emitters usually sit on or just outside the pattern: its box plus half a metre on each side. */
function pointSliderRange(bounds: [number, number, number, number]): { min: number; max: number } {
  const margin = 0.5;
  return { min: Math.min(bounds[0], bounds[1]) - margin, max: Math.max(bounds[2], bounds[3]) + margin };
}

function sameValues(a: Float32Array, b: Float32Array): boolean {
  if (a.length !== b.length) return false;
  for (let i = 0; i < a.length; i++) if (a[i] !== b[i]) return false;
  return true;
}

function isTextEntry(target: EventTarget | null): boolean {
  if (!(target instanceof HTMLElement)) return false;
  if (target.isContentEditable || target instanceof HTMLTextAreaElement || target instanceof HTMLSelectElement) {
    return true;
  }
  if (!(target instanceof HTMLInputElement)) return false;
  return !['range', 'checkbox', 'radio', 'button'].includes(target.type);
}

function isRange(target: EventTarget | null): boolean {
  return target instanceof HTMLInputElement && target.type === 'range';
}
