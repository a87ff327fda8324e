// The app: the core (in its worker, through CoreClient) and the views of it. The app owns the
// playback state and is the only place that asks the core for frames; the views read the page's
// copy of what the worker last sent, so nothing on this thread waits for the core. The page's own
// instance of the core answers only the stateless questions (defaults, limits, presets,
// validation) that the link reader needs at once, and the parameters at the frame shown
// (paramsAtFrame: the keyed fields' values there, which the panel and the arrows show).
import { BillowError, defaultParams, paramLimits, paramsAtFrame, presets, toBillowError, validateParams } from './core/billow';
import type { AvatarInfo, CapeImportReport, CrestEdit, ParamLimits, Params } from './core/billow';
import { CoreClient } from './core/core-client';
import type { Outcome } from './core/core-client';
import type { CoreMemoryUse } from './core/core-protocol';
import { CoreStatus } from './ui/core-status';
import { FailurePanel } from './ui/failure-panel';
import { addEmitter, deleteEmitter, duplicateEmitter } from './editor/emitter-edits';
import type { EmitterEdit } from './editor/emitter-edits';
import type { VatPreview } from './view3d/vat-preview';
import { createEmitterDragHandlers } from './editor/emitter-handles';
import { PatternEditor } from './editor/pattern-editor';
import { KeyedTrailCache } from './editor/keyed-trails';
import {
  crestEditsOf,
  DEFAULT_CREST_EDIT_BLEND,
  findCrestEdit,
  missingCrestEditsNotice,
  nearestActingEdit,
  removeCrestEdit,
  setCrestEditValues,
} from './editor/crest-edits';
import type { CrestEditValues, PeakRef } from './editor/crest-edits';
import { createCrestDragHandlers, findShownPeak, peakUnder } from './editor/crest-handles';
import { ImportStore } from './import/import-store';
import type { StoredImport, StoredPaint } from './import/import-store';
import { LinkImportsSession } from './import/link-imports-session';
import type { ImportToLoad } from './import/resolve-imports';
import { showMissingImportsPrompt } from './import/missing-imports-prompt';
import type { MissingImportsPrompt } from './import/missing-imports-prompt';
import { readInWorker } from './import/read-in-worker';
import { sha256Hex } from './import/sha256';
import { PaintSession } from './editor/paint-session';
import { downloadScene, openSceneFile } from './import/scene-actions';
import { createRotationControls } from './editor/rotation-controls';
import type { RotationControls } from './editor/rotation-controls';
import { capeProblem } from './import/check-cape-mesh';
import { ImportError } from './import/imported-mesh';
import type { ImportedMesh } from './import/imported-mesh';
import { clipProblem, fitNotice, rigProblemNotice, rigRefusedNotice, type SceneImports } from './import/apply-scene';
import { ImportPanel } from './import/import-panel';
import type { ImportSource } from './import/import-panel';
import { pinsUpRotation, placeEmitters } from './import/place-emitters';
import {
  autoKey,
  describeRefusal,
  fieldLabel,
  keyMarks,
  moveKeysAt,
  removeKeysAt,
  setEaseAt,
  toggleKey,
  tracksOfEmitters,
} from './keys/track-edits';
import { decodeLink } from './links/decode-link';
import { formatNotice } from './links/link-notice';
import type { LinkNotice } from './links/link-notice';
import { encodeLink } from './links/link-v1';
import type { LinkImports } from './links/link-imports';
import { repairParams } from './links/repair-params';
import { copyText, UrlSync } from './links/url-sync';
import { Notices } from './ui/notices';
import { ParamsPanel } from './ui/params-panel';
import { PlaybackClock } from './ui/playback-clock';
import { bindShortcutKeys } from './ui/shortcut-keys';
import { ShortcutsOverlay } from './ui/shortcuts-overlay';
import { Stats } from './ui/stats';
import { CrestEditPanel } from './ui/crest-edit-panel';
import { Timeline } from './ui/timeline';
import { UndoStack } from './ui/undo-stack';
import { createViewPanel } from './ui/view-panel';
import type { ViewOptions } from './ui/view-panel';
import { OFFSET_COLOUR_RANGE } from './view3d/cape-mesh';
import { CapeView } from './view3d/cape-view';

/** Playback loops back to frame 0 after this many seconds unless the user sets another end. */
const DEFAULT_LENGTH_SECONDS = 10;

const DEGREES = 180 / Math.PI;

/** A scene without crest edits, as one array: the editor redraws when the edits it is given change. */
const NO_CREST_EDITS: readonly CrestEdit[] = [];

/** One undo step: the parameters and the paint's revision (paint-history.ts) they go with. */
interface UndoState {
  params: Params;
  paint: number;
}

/** How the app uses an imported file: its store record and the mesh (the link names both). */
interface ImportInUse {
  record: StoredImport;
  mesh: number;
}

/** One requested edit, applied on the next frame. */
interface Edit {
  params: Params;
  /** Edits of one gesture (drag, slider) share a group: one undo step. */
  group?: string | undefined;
  /** The gesture ended with this edit. */
  endsGesture?: boolean;
  /** False for undo/redo and Back: they move through the history instead of adding to it. */
  record?: boolean;
  /** A discrete jump (a preset): a new browser history entry, so Back returns to the scene before. */
  push?: boolean;
}

/** The small hook the browser tests use (window.__billow, in test builds only); nothing else reads it. */
interface BillowTestHook {
  /** The core's hash of frames 0..frames-1 of the running animation (after every request sent). */
  frameHash(frames: number): Promise<string>;
  /** The frame shown. */
  frame(): number;
  /** Whether the core has answered everything asked of it and the views show its latest frame. */
  idle(): boolean;
  /** The core worker's memory (its wasm memory; its JS heap where the browser tells) and the page's JS heap. */
  memory(): Promise<CoreMemoryUse & { pageHeapBytes?: number }>;
  /** Makes the core trap (billow-wasm's trapForTests): the failure message and Reload follow. */
  trap(): Promise<void>;
  /** Where each emitter's handles are drawn, in CSS pixels from the pattern canvas's top left. */
  emitterHandles(): { origin: [number, number]; tip: [number, number] }[];
  /** The peaks of the frame shown: each one's emitter and key, its material-space place, height and weight, where it is drawn. */
  peaks(): ReturnType<PatternEditor['shownPeaks']>;
  /** What is imported now (mesh names, null for the default cape / the mannequin) and the cape's size. */
  imports(): { cape: string | null; avatar: string | null; vertexCount: number; uvScale: number | null };
  /** The centres of the mannequin's capsules as the 3D view shows them (x, y, z each): they move while a clip plays. */
  avatarCentres(): number[];
  /** The imported avatar's vertices as the 3D view draws them (x, y, z each), null with none: they move while a clip plays on its rig. */
  avatarPositions(): number[] | null;
  /** The clips the Character picker lists. */
  clips(): string[];
  /** The sum of the current frame's positions: it changes from frame to frame while the cape moves. */
  positionsSum(): number;
  /** The deformability the pattern editor shows now (per vertex; 0 = pinned). */
  deformability(): number[];
  /** The link the address bar holds (without `#`). */
  link(): string;
  /** The current frame's positions, copied. */
  capePositions(): number[];
  /** The positions the VAT preview's shader computes for the frame it shows (read back from the GPU); null without a preview. */
  vatPreviewPositions(): number[] | null;
}

declare global {
  interface Window {
    __billow?: BillowTestHook;
  }
}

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
  private readonly core: CoreClient;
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
  private pending: Edit | undefined;
  /** The newest edit sent to the core and not answered. */
  private sending: Edit | undefined;
  private frameDirty = true;
  /** The client's revisions the views show (core-client.ts): a new one updates them. */
  private shown = { frame: -1, state: -1, template: -1 };
  private readonly status: CoreStatus;
  private readonly failure: FailurePanel;
  private lastTick = 0;
  private deformability: Float32Array;
  private running = true;
  private exporting = false;
  /** A VAT export played beside the cape (the Export dialog's Preview), in step with the timeline. */
  private vatPreview: VatPreview | undefined;
  private readonly defaults: Params;
  private readonly limits: ParamLimits;
  private undo: UndoStack<UndoState>;
  private readonly url = new UrlSync();
  /** The keyed trails of the current parameters, computed again only when they change. */
  private readonly keyedTrails = new KeyedTrailCache();
  /** The last notice about crest edits that edit nothing, so an unchanged one is not shown again. */
  private missingCrestEditsShown: string | undefined;
  /** Imported files kept across reloads (IndexedDB; in memory when the browser refuses storage). */
  private readonly store = ImportStore.open();
  /** The stored records of the imports in use, which Save scene… writes with the link. */
  private sceneImports: StoredImport[] = [];
  /** The imported cape's and avatar's files as the link names them. */
  private capeInUse: ImportInUse | undefined;
  private avatarInUse: ImportInUse | undefined;
  /** The imports of the link being opened, and the request for the files this browser lacks. */
  private linkImports: LinkImportsSession | undefined;
  /** What the opened link names that is not in use (yet): still loading, or asked for. The link keeps it. */
  private requested: LinkImports = {};
  private missingPrompt: MissingImportsPrompt | undefined;
  private readonly noticesRoot: HTMLElement;
  private readonly paint: PaintSession;
  private readonly shortcuts: ShortcutsOverlay;
  private selected = 0;
  /** The peak selected in the pattern editor (its crest edits are made at the frame shown). */
  private selectedPeak: PeakRef | undefined;
  /** The blend (frames) the next crest edit gets. */
  private newCrestBlend = DEFAULT_CREST_EDIT_BLEND;
  private readonly crestPanel: CrestEditPanel;
  private gestureOpen = false;
  /** The last parameters read at a frame (paramsAtFrame), kept while neither changes. */
  private shownAt: { params: Params; frame: number; shown: Params } | undefined;
  /** What the panel shows now: the parameters and the frame it read them at. */
  private panelShows: { params: Params; frame: number } | undefined;
  private readonly rotation: RotationControls;
  private readonly importPanel: ImportPanel;
  private importedCape:
    | { mesh: ImportedMesh; source: ImportSource; report: CapeImportReport; uvScale: number | undefined; paint: StoredPaint | null }
    | undefined;
  private importedAvatar: { mesh: ImportedMesh; source: ImportSource; info: AvatarInfo } | undefined;
  /**
   * The clip a link names beside an imported avatar, kept aside until that avatar's rig is set
   * (the link's parameters are checked against the mannequin, which may lack it); the link keeps it.
   */
  private heldClip: string | undefined;

  /**
   * Opens the link in the address bar: the page's core checks and repairs its parameters at once,
   * the worker builds the scene, and the app starts when it has the first frame.
   */
  static async start(el: AppElements): Promise<App> {
    const defaults = defaultParams();
    const limits = paramLimits();
    const link = decodeLink(location.hash, { defaults, limits, validate: validateParams });
    const notices = [...link.notices];
    // validateParams checks what building the scene checks: the repaired parameters build.
    const params = repairParams(link.params, validateParams, defaults, notices);
    let failed: ((message: string) => void) | undefined;
    let failure: string | undefined;
    const core = new CoreClient({
      onFailure: (message) => {
        failure = message;
        failed?.(message);
      },
    });
    let opened = await core.open(params);
    if (opened.kind === 'refused') opened = await core.open(structuredClone(defaults));
    if (opened.kind !== 'done') throw new BillowError(failure ?? 'The core could not open the scene.');
    return new App(el, core, { defaults, limits, notices, imports: link.imports, avatarClip: link.avatarClip }, (fail) => (failed = fail));
  }

  private constructor(
    el: AppElements,
    core: CoreClient,
    opened: {
      defaults: Params;
      limits: ParamLimits;
      notices: LinkNotice[];
      imports: LinkImports | undefined;
      avatarClip: string | undefined;
    },
    onFailure: (show: (message: string) => void) => void,
  ) {
    this.notices = new Notices(el.notices);
    this.defaults = opened.defaults;
    this.limits = opened.limits;
    this.noticesRoot = el.notices;
    this.core = core;
    this.failure = new FailurePanel(document.body, { beforeReload: () => this.url.flush(), reload: () => location.reload() });
    onFailure((message) => this.coreFailed(message));
    this.showLinkNotices(opened.notices);
    this.params = this.core.params;
    this.noticeMissingCrestEdits();
    this.undo = new UndoStack<UndoState>({ params: this.params, paint: 0 });
    // A link naming imports keeps them in the address bar while they load (or are asked for).
    this.requested = { ...opened.imports };
    this.heldClip = opened.avatarClip;
    this.url.write(encodeLink(this.withHeldClip(this.params), opened.imports), 'replace');
    this.shortcuts = new ShortcutsOverlay(document.body);
    this.clock.fps = this.params.frameRate;
    this.end = Math.round(DEFAULT_LENGTH_SECONDS * this.params.frameRate);
    this.deformability = this.core.deformability();

    this.capeView = new CapeView(el.capeCanvas, el.capePane);
    this.capeView.setBody(this.core.bodyCapsules());
    this.capeView.setTemplate(this.core);
    el.capeCanvas.addEventListener('webglcontextlost', () =>
      this.failure.show(
        'The 3D view lost its GPU context',
        'The browser took the graphics context away (a GPU reset or too many pages using it).',
      ),
    );

    this.editor = new PatternEditor(el.patternCanvas, el.patternPane, el.tooltip);
    this.editor.setFrame(this.core, this.shownAtFrame(this.params).emitters, this.params.frameRate);
    this.editor.setTemplate(this.core);
    this.shown = { frame: this.core.frameRevision, state: this.core.stateRevision, template: this.core.templateRevision };
    this.editor.setSelectedEmitter(this.selected);
    this.rotation = createRotationControls(el.patternPane, this.editor);
    const handles = createEmitterDragHandlers({
      // The arrows are drawn, and dragged, at the current frame: a keyed origin or direction is keyed there.
      params: () => structuredClone(this.shownAtFrame(this.latest())),
      rules: () => ({ frameRate: this.params.frameRate, minArrowLength: this.editor.minArrowLength(), limits: this.limits }),
      requestParams: (next, group) => this.editShown(next, group),
      endGesture: () => this.endGesture(),
      select: (index) => this.select(index),
    });
    this.editor.setDragHandler('emitter-origin', handles.origin);
    this.editor.setDragHandler('emitter-tip', handles.tip);
    const crests = createCrestDragHandlers({
      params: () => this.latest(),
      frame: () => this.core.frame,
      peak: (index) => this.editor.peak(index),
      blend: () => this.newCrestBlend,
      select: (peak) => this.selectPeak(peak),
      requestParams: (next, group) => this.requestParams(next, { group }),
      endGesture: () => this.endGesture(),
      refused: (message) => this.notices.show(message, 'info'),
    });
    this.editor.setDragHandler('peak', crests.peak);
    this.editor.setDragHandler('crest-weight', crests.weight);
    this.editor.setEmptyClickHandler(() => this.selectPeak(undefined));
    // A click on a crest of the 3D cape selects its peak, as a click on it in the pattern does.
    this.capeView.onCapeClick(([u, v]) => {
      const frame = this.editor.frameShown();
      const index = frame ? peakUnder(frame, u, v) : -1;
      const peak = index >= 0 ? this.editor.peak(index) : undefined;
      return peak && (() => this.selectPeak(peak.ref));
    });

    // Each preset is a link: choosing one opens its hash, as pasting the link would, except that a
    // preset changes the wind, not the cape: the imports in use stay.
    const winds = presets().map((p) => ({ name: p.name, hash: encodeLink(p.params) }));
    this.panel = new ParamsPanel(el.panel, this.params, this.limits, {
      presets: {
        names: winds.map((p) => p.name),
        choose: (index) => this.openHash(winds[index].hash, { push: true, keepImports: true }),
      },
      onChange: (next, group) => this.editShown(next, group),
      onCommit: () => this.endGesture(),
      character: { choose: (clip) => this.chooseClip(clip) },
      toggleKey: (field) => {
        const base = this.latest();
        this.requestParams(toggleKey(base, this.shownAtFrame(base), field, this.core.frame));
      },
      emitters: {
        add: () => this.addEmitter(),
        duplicate: () => this.duplicateEmitter(),
        remove: () => this.deleteEmitter(),
        select: (index) => this.select(index),
      },
      actions: [
        { label: 'Export…', run: () => void this.openExport(), primary: true },
        { label: 'Copy link', run: () => void this.copyLink() },
        { label: 'Save scene…', run: () => this.saveScene() },
        { label: 'Open scene…', run: () => this.chooseScene() },
        { label: 'Undo', run: () => this.undoStep() },
        { label: 'Redo', run: () => this.redoStep() },
        { label: 'New seed', run: () => this.requestParams({ ...this.getParams(), seed: randomSeed() }) },
        { label: 'Reset', run: () => this.requestParams(defaultParams()) },
      ],
      describe: {
        pointRange: pointSliderRange(this.core.patternBounds()),
      },
    });
    this.panel.showClips(this.core.clips(), this.params.clip);

    this.crestPanel = new CrestEditPanel(el.panel, {
      set: (values) => this.setCrestEdit(values),
      setNewBlend: (blend) => {
        this.newCrestBlend = blend;
        this.frameDirty = true;
      },
      remove: () => this.removeSelectedCrestEdit(),
      deselect: () => this.selectPeak(undefined),
    });

    this.importPanel = new ImportPanel(el.panel, {
      cape: (mesh, source) => this.importCape(mesh, source),
      avatar: (mesh, source) => this.importAvatar(mesh, source),
      defaultCape: () => this.backToDefaultCape(),
      mannequin: () => this.backToMannequin(),
      setUvScale: (scale) => {
        if (this.importedCape)
          return this.importCape(this.importedCape.mesh, this.importedCape.source, scale, { paint: this.importedCape.paint });
      },
      notify: (message, kind) => this.notices.show(message, kind, kind === 'error' ? 0 : 6000),
    });

    this.paint = new PaintSession(this.editor, el.panel, {
      strokeEnded: (revision) => {
        this.undo.commit({ params: this.params, paint: revision });
        this.updateUndoButtons();
      },
      problem: (message) => this.notices.show(message, 'error'),
      paintChanged: (paint) => this.paintChanged(paint),
    });

    const range = `${Math.round(OFFSET_COLOUR_RANGE * 100)} cm`;
    const ramp = document.createElement('i');
    ramp.className = 'offset-ramp';
    el.offsetLegend.replaceChildren(`in −${range}`, ramp, `+${range} out`);
    createViewPanel(el.panel, (view: ViewOptions) => {
      this.editor.setLayers(view);
      this.capeView.cape.setShowOffsets(view.offsetColours, this.core);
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
      keys: {
        label: (field) => fieldLabel(field, this.limits),
        move: (from, to) => this.moveKeys(from, to),
        remove: (frame) => this.requestParams(removeKeysAt(this.latest(), frame)),
        setEase: (frame, ease) => this.requestParams(setEaseAt(this.latest(), frame, ease)),
      },
      crestEdits: {
        select: (index) => {
          const edit = crestEditsOf(this.params)[index];
          if (!edit) return;
          this.selectPeak({ emitter: edit.emitter, peak: edit.peak });
          this.seekTo(edit.frame);
        },
        remove: (index) => {
          // The marks show the scene's edits; an edit waiting for the core may have changed the list since.
          const edit = crestEditsOf(this.params)[index];
          const latest = this.latest();
          const at = edit ? findCrestEdit(latest, edit) : -1;
          if (at >= 0) this.requestParams(removeCrestEdit(latest, at));
        },
      },
    });

    this.stats = new Stats(el.stats);
    this.stats.setVertexCount(this.core.vertexCount);
    this.status = new CoreStatus(el.stats);
    this.core.onProgress = () => this.status.show(this.core.busy());
    this.updateUndoButtons();
    this.panel.setAction('Undo', { title: 'Undo (Ctrl+Z)' });
    this.panel.setAction('Redo', { title: 'Redo (Ctrl+Shift+Z)' });
    this.panel.setAction('Copy link', { title: 'Copy a link that reproduces this animation exactly' });
    bindShortcutKeys(window, this.shortcuts, {
      undo: () => this.undoStep(),
      redo: () => this.redoStep(),
      togglePlay: () => this.setPlaying(!this.playing),
      stepBy: (frames) => this.stepBy(frames),
      addEmitter: () => this.addEmitter(),
      duplicateEmitter: () => this.duplicateEmitter(),
      deleteEmitter: () => this.deleteEmitter(),
    });
    // A link pasted into the address bar, or Back/Forward over preset choices.
    window.addEventListener('hashchange', () => {
      const hash = location.hash.slice(1);
      if (hash !== this.url.written) this.openHash(hash, {});
    });
    // Test builds only (vite build --mode test, as the browser tests build): the production
    // bundle has no such hook, so a page cannot be driven through it.
    if (import.meta.env.MODE === 'test') {
      window.__billow = {
        frameHash: async (frames) => {
          const outcome = await this.core.request<string>({ op: 'frameHash', frames });
          return expectDone(outcome, 'frameHash');
        },
        frame: () => this.core.frame,
        memory: async () => {
          const outcome = await this.core.request<CoreMemoryUse>({ op: 'memory' });
          const page = (performance as unknown as { memory?: { usedJSHeapSize?: number } }).memory?.usedJSHeapSize;
          return { ...expectDone(outcome, 'memory'), ...(page !== undefined ? { pageHeapBytes: page } : {}) };
        },
        trap: async () => {
          await this.core.request({ op: 'trap' });
        },
        emitterHandles: () => this.editor.emitterHandles(),
        peaks: () => this.editor.shownPeaks(),
        imports: () => ({
          cape: this.importedCape?.mesh.name ?? null,
          avatar: this.importedAvatar?.mesh.name ?? null,
          vertexCount: this.core.vertexCount,
          uvScale: this.importedCape?.report.uvScale ?? null,
        }),
        idle: () =>
          this.core.busy() === undefined &&
          !this.pending &&
          this.core.frame === this.core.targetFrame &&
          this.shown.frame === this.core.frameRevision &&
          !this.frameDirty,
        positionsSum: () => this.core.positions().reduce((sum, x) => sum + x, 0),
        avatarCentres: () => this.capeView.avatarCentres(),
        avatarPositions: () => this.capeView.avatarMeshPositions(),
        clips: () => this.core.clips().map((c) => c.name),
        capePositions: () => Array.from(this.core.positions()),
        vatPreviewPositions: () => (this.vatPreview ? Array.from(this.vatPreview.readPositions(this.capeView.renderer)) : null),
        deformability: () => Array.from(this.deformability),
        link: () => this.url.written,
      };
    }
    requestAnimationFrame(this.tick);
    if (opened.imports) void this.openImports(opened.imports);
  }

  /** The core trapped or its worker stopped: the message and Reload (failure-panel.ts); playback stops. */
  private coreFailed(message: string): void {
    this.playing = false;
    this.failure.show('The Billow core stopped', message);
  }

  /**
   * Asks for new parameters; they are applied on the next frame. Coalesced: sliders and drags fire
   * faster than frames, and a resolution change rebuilds the template. Every edit (panel, editor
   * handles, presets, undo, links) goes through here. Edits with the same `group` form one undo
   * step until endGesture().
   */
  requestParams(next: Params, options: Omit<Edit, 'params'> = {}): void {
    // Replacing a queued edit that ended its gesture, or one of another gesture: that gesture is over.
    const queued = this.pending;
    if (queued && (queued.endsGesture || (queued.group !== undefined && queued.group !== options.group))) {
      this.undo.endGroup();
    }
    this.pending = { ...options, params: next };
    this.gestureOpen = options.group !== undefined;
  }

  /** The continuous edit (drag, slider) is over: its changes are one undo step, the URL is final. */
  endGesture(): void {
    if (this.pending) {
      this.pending.endsGesture = true;
    } else if (this.sending) {
      // applyParams reads it when the core answers.
      this.sending.endsGesture = true;
    } else {
      this.undo.endGroup();
      this.url.flush();
    }
    this.gestureOpen = false;
  }

  /**
   * Replaces the cape by an imported mesh (`uvScale` metres per UV unit; undefined: the core's
   * median ratio; `paint`: pins and response painted on it). Throws with a message and keeps the
   * previous cape when the mesh or the core refuses. `fromLink`: the link's parameters (emitters
   * included) stay as they are, so a reload shows the same frames.
   */
  private async importCape(
    mesh: ImportedMesh,
    source: ImportSource,
    uvScale?: number,
    options: { paint?: StoredPaint | null; rotation?: number; fromLink?: boolean } = {},
  ): Promise<void> {
    const problem = capeProblem(mesh);
    if (problem !== null) throw new ImportError(problem);
    const paint = options.paint ?? undefined;
    const cape = {
      positions: mesh.positions,
      normals: mesh.normals,
      uvs: mesh.uvs!,
      indices: mesh.indices,
      uvScale,
      pins: paint?.pins,
      response: paint?.response,
    };
    const report = expectDone(await this.core.request<CapeImportReport>({ op: 'setCape', cape }), 'setCape');
    this.importedCape = { mesh, source, report, uvScale, paint: paint ?? null };
    if (!options.fromLink) delete this.requested.cape;
    this.paint.setCape(this.paintCore, this.core.uvs());
    // The paint's revisions belong to this mesh: undo steps before it would point at another one.
    this.restartUndo();
    this.capeChanged({ placeEmitters: options.fromLink !== true, keepParams: options.fromLink === true });
    if (options.rotation !== undefined && options.rotation !== 0) {
      this.editor.setRotation(options.rotation / DEGREES);
      this.rotation.show(options.rotation / DEGREES);
    }
    this.importPanel.showCape({ name: mesh.name, fileName: source.fileName, uvScale: report.uvScale, medianUvScale: report.medianUvScale });
    for (const notice of report.notices) this.notices.show(notice, 'info', 10_000);
    const use = {
      mesh: { index: source.meshIndex, name: mesh.name },
      uvScale: uvScale ?? null,
      rotation: this.editor.rotation * DEGREES,
      paint: paint ?? null,
    };
    void this.keepImport('cape', source, (record) => ({ ...record, cape: use }));
  }

  /** Puts an imported avatar in place of the mannequin; with the default cape, fits it to the avatar. */
  private async importAvatar(mesh: ImportedMesh, source: ImportSource, options: { fromLink?: boolean } = {}): Promise<void> {
    const avatar = { op: 'setAvatar', positions: mesh.positions, indices: mesh.indices, joints: mesh.joints ?? [] } as const;
    const info = expectDone(await this.core.request<AvatarInfo>(avatar), 'setAvatar');
    this.importedAvatar = { mesh, source, info };
    if (!options.fromLink) delete this.requested.avatar;
    const rigged = await this.setAvatarRig(mesh);
    this.capeView.setAvatarMesh(mesh, rigged ? mesh.rig : undefined);
    // Before the emitters are placed: their edit carries the clip the core now has.
    this.followCoreClip();
    this.importPanel.showAvatar({ name: mesh.name, fileName: source.fileName, triangles: info.triangles });
    if (!this.importedCape) {
      expectDone(await this.core.request({ op: 'avatarFitDefaultCape' }), 'avatarFitDefaultCape');
      this.notices.show(fitNotice(info.fit), 'info', 10_000);
    }
    // The pins follow the avatar's shoulders: the pattern's shading and the emitters follow them.
    if (!(await this.repinCape(options.fromLink === true)))
      this.capeChanged({ placeEmitters: options.fromLink !== true, keepParams: options.fromLink === true });
    if (options.fromLink) this.applyHeldClip();
    const use = { mesh: { index: source.meshIndex, name: mesh.name } };
    void this.keepImport('avatar', source, (record) => ({ ...record, avatar: use }));
  }

  /**
   * Gives the core the avatar's rig (after setAvatar), so its clips play; true when the core rides
   * it. A rig the reader refused, or the core does, is a notice: the avatar stands.
   */
  private async setAvatarRig(mesh: ImportedMesh): Promise<boolean> {
    if (mesh.rigProblem !== undefined) this.notices.show(rigProblemNotice(mesh.rigProblem), 'info', 10_000);
    if (!mesh.rig) return false;
    const outcome = await this.core.request({ op: 'setAvatarRig', rig: mesh.rig, positions: mesh.positions, indices: mesh.indices });
    if (outcome.kind === 'refused') this.notices.show(rigRefusedNotice(outcome.error.message), 'error', 10_000);
    return outcome.kind === 'done';
  }

  /** A new body may lack the clip playing (the core then stands the character): the app's parameters follow. */
  private followCoreClip(): void {
    const clip = this.core.params.clip;
    if (this.latest().clip !== clip) this.requestParams({ ...this.latest(), clip });
  }

  /** The clip an opened link named beside its avatar, once that avatar's rig is set: played, or a notice why not. */
  private applyHeldClip(): void {
    const clip = this.heldClip;
    if (clip === undefined) return;
    this.heldClip = undefined;
    const clips = this.core.clips();
    if (clipProblem(clip, clips, 'avatar') === undefined) {
      this.requestParams({ ...this.latest(), clip });
      return;
    }
    const names = clips.length > 0 ? clips.map((c) => c.name).join(', ') : 'it has none';
    this.notices.show(`The link's clip “${clip}” is not one of this avatar's clips (${names}); it stands.`, 'info', 10_000);
    this.url.write(this.linkOf(this.latest()), 'replace');
  }

  /** `params` with the clip kept aside for the link's avatar, while it is (what the link names). */
  private withHeldClip(params: Params): Params {
    return this.heldClip !== undefined && params.clip === '' ? { ...params, clip: this.heldClip } : params;
  }

  private async backToDefaultCape(): Promise<void> {
    const back = await this.core.request({ op: 'useDefaultCape' });
    if (back.kind !== 'done') return this.refusedImportChange(back);
    if (this.importedAvatar) {
      const fit = await this.core.request({ op: 'avatarFitDefaultCape' });
      if (fit.kind !== 'done') return this.refusedImportChange(fit);
    }
    this.importedCape = undefined;
    this.capeInUse = undefined;
    delete this.requested.cape;
    this.paint.setCape(undefined);
    this.restartUndo();
    this.importPanel.showCape(null);
    this.capeChanged({ placeEmitters: this.importedAvatar !== undefined });
    this.importsChanged();
  }

  /** A change of the imports that the core did not make: its message (a failure has said so already). */
  private refusedImportChange(outcome: Outcome): void {
    if (outcome.kind === 'refused') this.notices.show(outcome.error.message, 'error');
  }

  private async backToMannequin(): Promise<void> {
    const back = await this.core.request({ op: 'clearAvatar' });
    if (back.kind !== 'done') return this.refusedImportChange(back);
    this.importedAvatar = undefined;
    this.avatarInUse = undefined;
    delete this.requested.avatar;
    this.heldClip = undefined;
    this.capeView.setAvatarMesh(null);
    this.importPanel.showAvatar(null);
    this.followCoreClip();
    // A default cape fitted to the avatar goes back to the mannequin's with it.
    if (!(await this.repinCape(false))) this.capeChanged({ placeEmitters: this.importedCape !== undefined });
    this.importsChanged();
  }

  /**
   * An imported cape's default pins are where it lies on the body (the top band with none): on a
   * new body, a cape with no painted pins is imported again, so its pins depend on the cape and the
   * body only, never on which was imported first (a reload loads them in its own order). True when
   * it was; a refusal is a notice and the cape stays as it was.
   */
  private async repinCape(fromLink: boolean): Promise<boolean> {
    const cape = this.importedCape;
    if (!cape || cape.paint) return false;
    try {
      await this.importCape(cape.mesh, cape.source, cape.uvScale, { rotation: this.editor.rotation * DEGREES, fromLink });
      return true;
    } catch (error) {
      this.notices.show(`The cape's pins could not follow the new body: ${toBillowError(error).message}`, 'error');
      return false;
    }
  }

  /**
   * Keeps an imported file in the store (by its SHA-256, with how it is used) and names it in the
   * link. A file used both as the cape and the avatar is one record. Storage problems are notices:
   * the store keeps the record in memory for this page.
   */
  private async keepImport(kind: 'cape' | 'avatar', source: ImportSource, use: (record: StoredImport) => StoredImport): Promise<void> {
    const imported = kind === 'cape' ? this.importedCape : this.importedAvatar;
    let sha256: string;
    try {
      sha256 = await sha256Hex(source.bytes);
    } catch (error) {
      this.notices.show(`“${source.fileName}” is not kept across reloads: ${toBillowError(error).message}`, 'error');
      return;
    }
    const store = await this.store;
    const found = await store.get(sha256);
    const base: StoredImport = found.value ?? { sha256, fileName: source.fileName, bytes: source.bytes, cape: null, avatar: null };
    const record = use(base);
    const stored = await store.put(record);
    if (!stored.ok) this.notices.show(stored.message, 'error');
    // Another import may have replaced this one while the hash was computed.
    if ((kind === 'cape' ? this.importedCape : this.importedAvatar) !== imported) return;
    const inUse = { record, mesh: source.meshIndex };
    if (kind === 'cape') this.capeInUse = inUse;
    else this.avatarInUse = inUse;
    // One record per file in use, with both uses when cape and avatar come from the same file.
    if (this.capeInUse && this.avatarInUse && this.capeInUse.record.sha256 === this.avatarInUse.record.sha256) {
      const both = { ...record, cape: this.capeInUse.record.cape, avatar: this.avatarInUse.record.avatar };
      this.capeInUse.record = both;
      this.avatarInUse.record = both;
      const again = await store.put(both);
      if (!again.ok) this.notices.show(again.message, 'error');
    }
    this.importsChanged();
  }

  /** The imports in use changed: Save scene… writes them, and the link names them. */
  private importsChanged(): void {
    const records = [this.capeInUse?.record, this.avatarInUse?.record].filter((r): r is StoredImport => r !== undefined);
    this.sceneImports = records.filter((r, i) => records.findIndex((o) => o.sha256 === r.sha256) === i);
    this.url.write(this.linkOf(this.latest()), 'replace');
  }

  /** The imports the link names (undefined for the default cape on the mannequin: today's links). */
  private importsInUse(): LinkImports | undefined {
    if (!this.capeInUse && !this.avatarInUse && !this.requested.cape && !this.requested.avatar) return undefined;
    const imports: LinkImports = { ...this.requested };
    for (const [kind, use] of [
      ['cape', this.capeInUse],
      ['avatar', this.avatarInUse],
    ] as const) {
      if (use) imports[kind] = { sha256: use.record.sha256, mesh: use.mesh, name: use.record.fileName };
    }
    return imports;
  }

  /** The link of `params` with the imports in use. */
  private linkOf(params: Params): string {
    return encodeLink(this.withHeldClip(params), this.importsInUse());
  }

  /** A stroke, undo or redo changed the paint: the core has it (paint-session.ts); the store keeps it. */
  private paintChanged(paint: { pins: Uint8Array; response: Float32Array }): void {
    if (this.importedCape) this.importedCape.paint = { pins: paint.pins.slice(), response: paint.response.slice() };
    const use = this.capeInUse;
    if (!use?.record.cape) return;
    const cape = { ...use.record.cape, paint: { pins: paint.pins.slice(), response: paint.response.slice() } };
    use.record = { ...use.record, cape };
    if (this.avatarInUse?.record.sha256 === use.record.sha256) this.avatarInUse.record = use.record;
    this.importsChanged();
    void this.store.then(async (store) => {
      const stored = await store.update(use.record.sha256, { cape });
      if (!stored.ok) this.notices.show(stored.message, 'error');
    });
  }

  /** Undo starts over (a new cape's paint history starts over with it). */
  private restartUndo(): void {
    this.undo = new UndoStack<UndoState>({ params: this.latest(), paint: this.paint.revision });
    this.updateUndoButtons();
  }

  /**
   * Opens a link's imports: stored files load (the default cape shows meanwhile), missing ones are
   * asked for by name in a notice with a drop target.
   */
  private async openImports(imports: LinkImports | undefined): Promise<void> {
    const store = await this.store;
    const session = new LinkImportsSession(store, {
      load: (item) => this.loadStored(item),
      ask: (missing, problem) => {
        if (this.linkImports !== session) return;
        if (missing.length === 0) {
          this.missingPrompt?.remove();
          this.missingPrompt = undefined;
        } else if (this.missingPrompt?.element.isConnected) {
          this.missingPrompt.update(missing, problem);
        } else {
          this.missingPrompt = showMissingImportsPrompt(this.noticesRoot, missing, (files) => void this.supplyFiles(session, files));
          this.missingPrompt.update(missing, problem);
        }
      },
      problem: (message) => this.notices.show(message, 'error', 0),
    });
    this.linkImports = session;
    this.requested = { ...imports };
    await session.open(imports);
  }

  private async supplyFiles(session: LinkImportsSession, files: File[]): Promise<void> {
    const supplied = [];
    for (const file of files) supplied.push({ name: file.name, bytes: new Uint8Array(await file.arrayBuffer()) });
    await session.supply(supplied);
  }

  /** Loads a stored file the link names, with the choices and paint kept for it; a message when it cannot. */
  private async loadStored(item: ImportToLoad): Promise<string | undefined> {
    const message = await this.useStored(item);
    // What cannot be shown leaves the link: the link describes what shows.
    if (message !== undefined) {
      delete this.requested[item.kind];
      this.importsChanged();
    }
    return message;
  }

  private async useStored(item: ImportToLoad): Promise<string | undefined> {
    const { record } = item;
    let meshes: ImportedMesh[];
    try {
      meshes = (await readInWorker([{ name: record.fileName, bytes: record.bytes }])).meshes;
    } catch (error) {
      return `“${record.fileName}” could not be read again: ${toBillowError(error).message}`;
    }
    const mesh = meshes[item.mesh];
    if (!mesh)
      return `“${record.fileName}” has ${meshes.length} meshes; the link names mesh ${item.mesh + 1}. Showing the default instead.`;
    const source = { fileName: record.fileName, bytes: record.bytes, meshIndex: item.mesh };
    try {
      if (item.kind === 'cape') {
        const cape = item.cape;
        await this.importCape(mesh, source, cape?.uvScale ?? undefined, {
          paint: cape?.paint ?? null,
          rotation: cape?.rotation,
          fromLink: true,
        });
      } else {
        await this.importAvatar(mesh, source, { fromLink: true });
      }
    } catch (error) {
      return `“${record.fileName}” could not be used as the ${item.kind}: ${toBillowError(error).message}`;
    }
    return undefined;
  }

  /**
   * The core has a new cape (or new pins): the views take its template, the pattern view turns
   * its pins to the top, and the emitters are placed for it (the default emitters on the default
   * cape, so the scene is the default scene again). `keepParams`: the emitters stay (a link's).
   */
  private capeChanged(options: { placeEmitters: boolean; keepParams?: boolean }): void {
    this.syncViews();
    const k = this.deformability;
    const pattern = { uvs: this.core.uvs(), pinned: (v: number) => k[v] === 0 };
    const angle = pinsUpRotation(pattern);
    this.editor.setRotation(angle);
    this.rotation.show(angle);
    this.frameDirty = true;
    if (options.keepParams) return;
    const latest = this.latest();
    const emitters = options.placeEmitters ? placeEmitters(pattern, latest.emitters) : structuredClone(this.defaults.emitters);
    this.requestParams({ ...latest, emitters, tracks: tracksOfEmitters(latest.tracks, emitters.length) });
    this.frameDirty = true;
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
    this.seekTo(Math.max(0, this.core.targetFrame + delta));
  }

  /**
   * `params` as they stand at the frame shown: each keyed field at its curve's value there (the
   * core's paramsAtFrame, one small call, made again only when the parameters or the frame change).
   * Parameters the core has not accepted yet may not read: they show as they are.
   */
  private shownAtFrame(params: Params): Params {
    const frame = this.core.frame;
    if (params.tracks.length === 0) return params;
    const cached = this.shownAt;
    if (cached && cached.params === params && cached.frame === frame) return cached.shown;
    let shown: Params;
    try {
      shown = paramsAtFrame(params, frame);
    } catch (error) {
      if (!(error instanceof BillowError)) throw error;
      shown = params;
    }
    this.shownAt = { params, frame, shown };
    return shown;
  }

  /**
   * An edit of the values shown at the current frame (the panel, the emitter handles): a keyed
   * field it changes gets a key at this frame (auto-key), any other takes the new value.
   */
  private editShown(edited: Params, group?: string): void {
    const base = this.latest();
    this.requestParams(autoKey(base, this.shownAtFrame(base), edited, this.core.frame), { group });
  }

  /** A timeline mark dragged from frame `from` to `to`: its keys move (true), or a notice says why not. */
  private moveKeys(from: number, to: number): boolean {
    const moved = moveKeysAt(this.latest(), from, to, (field) => fieldLabel(field, this.limits));
    if ('refused' in moved) {
      this.notices.show(`The keys stay at frame ${from}: ${moved.refused}`, 'info', 4000);
      return false;
    }
    this.requestParams(moved.params);
    return true;
  }

  /** The panel shows the parameters at the frame shown (when not in the middle of an edit). */
  private refreshPanel(params: Params): void {
    this.panelShows = { params, frame: this.core.frame };
    this.panel.refresh(this.shownAtFrame(params), this.core.frame);
  }

  /** Asks the core for `frame`; the views show it when it arrives (core-client.ts coalesces). */
  private seekTo(frame: number): void {
    this.core.wantFrame(frame);
  }

  /**
   * Sends new parameters to the core; when it accepts them they become the app's (undo, link); on
   * rejection shows the core's message and keeps the previous state. A newer edit that superseded
   * this one carries on in its place.
   */
  private async applyParams(edit: Edit): Promise<void> {
    const next = edit.params;
    const before = this.params;
    this.sending = edit;
    const outcome = await this.core.request({ op: 'setParams', params: next });
    if (this.sending === edit) this.sending = undefined;
    if (outcome.kind === 'superseded') {
      // The newer edit holds all of this one's parameters; only the gesture's end must carry over.
      if (edit.endsGesture) {
        const newer = this.sending ?? this.pending;
        if (newer && newer !== edit && newer.group === edit.group) newer.endsGesture = true;
        else this.undo.endGroup();
      }
      return;
    }
    if (outcome.kind === 'failed') return;
    if (outcome.kind === 'refused') {
      this.panel.showError(`${describeRefusal(outcome.error, next, this.limits)}. Kept the previous value.`);
      if (!this.pending) this.refreshPanel(before);
      if (edit.endsGesture) this.undo.endGroup();
      return;
    }
    this.panel.showError(undefined);
    const after = this.core.params;
    this.params = after;
    this.noticeMissingCrestEdits();
    this.clock.fps = after.frameRate;
    if (edit.record !== false) this.undo.commit({ params: after, paint: this.paint.revision }, edit.group);
    if (edit.endsGesture) this.undo.endGroup();
    this.updateUndoButtons();
    const continuing = edit.group !== undefined && !edit.endsGesture && this.gestureOpen;
    this.url.write(this.linkOf(after), edit.push ? 'push' : continuing ? 'throttled' : 'replace');
    if (this.selected >= after.emitters.length) this.select(after.emitters.length - 1);
    this.syncViews();
    // In a seamless loop of T frames, frame f shows what frame f mod T shows: bring the playhead
    // into the loop without a visible change.
    const loop = this.loopFrames();
    const target = this.core.targetFrame;
    if (loop > 0 && target >= loop) this.seekTo(target % loop);
    // Show the normalised values (e.g. a unit direction) unless another edit is already queued.
    if (!this.pending) {
      this.refreshPanel(after);
      this.panel.focusEmitter(this.selected);
    }
    this.frameDirty = true;
  }

  /**
   * Opens a hash in the running app (a preset, a pasted link, Back, a scene): one undo step. Its
   * imports replace those in use, unless `keepImports` (a preset: the wind changes, not the cape).
   */
  private openHash(hash: string, options: { push?: boolean; keepImports?: boolean }): void {
    const link = decodeLink(hash, { defaults: this.defaults, limits: this.limits, validate: validateParams });
    this.showLinkNotices(link.notices);
    this.heldClip = link.avatarClip;
    this.requestParams(link.params, { push: options.push === true });
    const reopen = !options.keepImports && !sameImports(link.imports, this.importsInUse());
    // The link's avatar is the one in use: its rig is set, so the link's clip plays now.
    if (!reopen && this.importedAvatar) this.applyHeldClip();
    if (reopen) {
      void (async () => {
        if (this.importedCape && !link.imports?.cape) await this.backToDefaultCape();
        if (this.importedAvatar && !link.imports?.avatar) await this.backToMannequin();
        // The link's parameters hold, not the emitters placed for the defaults just put back.
        this.requestParams(link.params, { push: options.push === true });
        await this.openImports(link.imports);
      })();
    }
  }

  private showLinkNotices(notices: LinkNotice[]): void {
    if (notices.length === 0) return;
    const lines = notices.slice(0, 12).map((n) => `• ${formatNotice(n)}`);
    if (notices.length > 12) lines.push(`• … and ${notices.length - 12} more`);
    // Text only (Notices uses textContent): a link is untrusted input.
    this.notices.show(`Parts of this link could not be used; those fields take their defaults:\n${lines.join('\n')}`, 'error', 0);
  }

  /** Downloads a .billow.zip of the link and the imports in use (docs/links.md, Scene files). */
  private saveScene(): void {
    this.url.flush();
    downloadScene(this.linkOf(this.latest()), this.sceneImports);
  }

  /** Asks for a .billow.zip; its imports go to the store and its link opens (one undo step). */
  private chooseScene(): void {
    const input = document.createElement('input');
    input.type = 'file';
    input.accept = '.zip,application/zip';
    input.dataset.testid = 'open-scene';
    input.hidden = true;
    input.addEventListener('cancel', () => input.remove());
    input.addEventListener('change', () => {
      const file = input.files?.[0];
      input.remove();
      if (file) void this.openScene(file);
    });
    document.body.append(input);
    input.click();
  }

  private async openScene(file: File): Promise<void> {
    const opened = await openSceneFile(file, await this.store);
    if (!opened.ok) {
      this.notices.show(opened.message, 'error', 0);
      return;
    }
    for (const message of opened.notices) this.notices.show(message, 'error');
    this.openHash(opened.link, { push: true });
  }

  private async copyLink(): Promise<void> {
    const link = `${location.href.replace(/#.*$/, '')}#${this.linkOf(this.pending?.params ?? this.params)}`;
    this.url.flush();
    const ok = await copyText(link);
    if (ok) {
      this.panel.setAction('Copy link', { text: 'Copied ✓' });
      setTimeout(() => this.panel.setAction('Copy link', { text: 'Copy link' }), 1600);
      this.notices.show('Link copied: it opens this exact animation.', 'info', 2500);
    } else {
      this.notices.show('Could not copy; copy the address bar instead, it holds the same link.', 'error');
    }
  }

  private undoStep(): void {
    this.url.flush();
    const state = this.undo.undo();
    if (state) this.goTo(state);
    else this.notices.show('Nothing to undo.', 'info', 1500);
    this.updateUndoButtons();
  }

  private redoStep(): void {
    const state = this.undo.redo();
    if (state) this.goTo(state);
    else this.notices.show('Nothing to redo.', 'info', 1500);
    this.updateUndoButtons();
  }

  /** Undo/redo arrived at `state`: its parameters and its paint. */
  private goTo(state: UndoState): void {
    this.requestParams(structuredClone(state.params), { record: false });
    this.paint.goTo(state.paint);
  }

  private updateUndoButtons(): void {
    this.panel?.setAction('Undo', { disabled: !this.undo.canUndo });
    this.panel?.setAction('Redo', { disabled: !this.undo.canRedo });
  }

  /** The emitters as they will be after any queued edit (so quick key presses build on each other). */
  private latest(): Params {
    return this.pending?.params ?? this.params;
  }

  private select(index: number): void {
    this.selected = Math.max(0, index);
    this.editor.setSelectedEmitter(this.selected);
    this.panel?.focusEmitter(this.selected);
  }

  /** Selects a peak in the pattern editor (undefined: none); playback stops, as an edit belongs to a frame. */
  private selectPeak(peak: PeakRef | undefined): void {
    if (peak && this.playing) this.setPlaying(false);
    this.selectedPeak = peak ? { ...peak } : undefined;
    this.frameDirty = true;
  }

  /** The selected peak's edit at the frame shown takes `values` (made when there is none). */
  private setCrestEdit(values: CrestEditValues): void {
    const peak = this.selectedPeak;
    if (!peak) return;
    const made = setCrestEditValues(this.latest(), { ...peak, frame: this.core.frame }, values, this.newCrestBlend);
    if ('refused' in made) this.notices.show(made.refused, 'info');
    else this.requestParams(made.params);
  }

  private removeSelectedCrestEdit(): void {
    const peak = this.selectedPeak;
    const latest = this.latest();
    const index = peak ? findCrestEdit(latest, { ...peak, frame: this.core.frame }) : -1;
    if (index >= 0) this.requestParams(removeCrestEdit(latest, index));
  }

  /** The rings, the crest panel and the timeline's edit marks show the edits and the selected peak. */
  private showCrestEdits(): void {
    const frame = this.core.frame;
    const edits = this.params.crestEdits ?? NO_CREST_EDITS;
    this.editor.setCrestState({ edits, frame, loopFrames: this.loopFrames(), selected: this.selectedPeak });
    const peak = this.selectedPeak;
    const shown = this.editor.frameShown();
    this.crestPanel.show(
      peak && {
        peak,
        frame,
        edit: crestEditsOf(this.params)[findCrestEdit(this.params, { ...peak, frame })],
        easedBy: nearestActingEdit(this.params, peak, frame, this.loopFrames()),
        alive: shown !== undefined && findShownPeak(shown, peak) >= 0,
        blend: this.newCrestBlend,
      },
    );
    this.timeline.showCrestEdits(edits, this.lastFrame());
  }

  private addEmitter(): void {
    const options = {
      newEmitter: this.defaults.emitters[0],
      patternBounds: this.core.patternBounds(),
      maxEmitters: this.limits.maxEmitters,
    };
    this.applyEmitterEdit(addEmitter(this.latest(), options));
  }

  private duplicateEmitter(): void {
    this.applyEmitterEdit(duplicateEmitter(this.latest(), this.selected, { maxEmitters: this.limits.maxEmitters }));
  }

  private deleteEmitter(): void {
    const edit = deleteEmitter(this.latest(), this.selected);
    // The emitters after it are numbered down: the selected peak's name would no longer hold.
    if (!('refused' in edit)) this.selectPeak(undefined);
    this.applyEmitterEdit(edit);
  }

  /** Selects the emitter the edit selects and requests its Params, or says why it was refused. */
  private applyEmitterEdit(edit: EmitterEdit): void {
    if ('refused' in edit) {
      this.notices.show(edit.refused, 'info');
      return;
    }
    this.select(edit.selected);
    this.requestParams(edit.params);
  }

  /**
   * Plays clip `name` ('' stands the character still). In a seamless loop the loop's length becomes
   * the nearest whole number of the clip's cycles, so that the character's loop closes with the
   * cape's.
   */
  private chooseClip(name: string): void {
    this.heldClip = undefined;
    const base = this.latest();
    const next: Params = { ...base, clip: name };
    const clip = this.core.clips().find((c) => c.name === name);
    const loop = this.loopFrames();
    if (clip && clip.looping && loop > 0 && clip.duration > 0) {
      const cycle = clip.duration * base.frameRate;
      const cycles = Math.max(1, Math.round(loop / cycle));
      const frames = Math.round(cycles * cycle);
      if (frames !== loop && frames >= 2) {
        next.loopFrames = frames;
        this.notices.show(
          `The loop is now ${frames} frames: ${cycles} × “${clip.name}”, so the character loops with the cape.`,
          'info',
          6000,
        );
      }
    }
    this.requestParams(next);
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

    // At most one parameter change waits behind the one the core runs (it supersedes it once that
    // has run long enough: core-session.ts); newer edits wait in `pending`, coalesced.
    if (this.pending && this.core.paramsInFlight < 2) {
      const edit = this.pending;
      this.pending = undefined;
      void this.applyParams(edit);
    }

    // The paint reaches the core at most once a frame; its deformability shows when the core answers.
    this.paint.frame();

    if (this.playing) {
      const steps = this.clock.advance(dt);
      if (steps > 0) {
        const last = this.lastFrame();
        let frame = this.core.targetFrame;
        for (let i = 0; i < steps; i++) frame = frame >= last ? 0 : frame + 1;
        this.seekTo(frame);
      }
    }
    this.status.show(this.core.busy());

    this.syncViews();
    if (this.frameDirty) {
      this.frameDirty = false;
      const t0 = performance.now();
      this.capeView.updateFrame(this.core);
      this.capeView.poseAvatarMesh(this.core.skinning());
      this.stats.recordUpload(performance.now() - t0);
      this.editor.setFrame(this.core, this.shownAtFrame(this.params).emitters, this.params.frameRate);
      const shows = this.panelShows;
      if (!this.pending && !this.gestureOpen && (shows?.params !== this.params || shows.frame !== this.core.frame)) {
        this.refreshPanel(this.params);
      }
      this.timeline.showKeys(keyMarks(this.params), this.lastFrame());
      this.showCrestEdits();
      this.timeline.show({
        frame: this.core.frame,
        end: this.lastFrame(),
        endLockedBy: this.loopFrames() > 0 ? 'Loop length' : undefined,
        frameRate: this.params.frameRate,
        playing: this.playing,
      });
    }

    this.editor.render();
    if (this.vatPreview?.showFrame(this.core.frame)) this.capeView.invalidate();
    const t1 = performance.now();
    if (this.capeView.render()) this.stats.recordRender(performance.now() - t1);
    this.stats.tick(now);
  };

  private async openExport(): Promise<void> {
    if (this.exporting) return;
    this.exporting = true;
    try {
      // Loaded on first use: glTF-Transform and the writers stay out of the page's first load.
      const { openExportDialog } = await import('./export/export-dialog');
      openExportDialog(
        () => this.getParams(),
        () => this.exportScene(),
        {
          show: async (files) => {
            const { VatPreview } = await import('./view3d/vat-preview');
            const preview = await VatPreview.fromFiles(files);
            this.vatPreview?.dispose();
            this.vatPreview = preview;
            preview.addTo(this.capeView.scene, this.capeView.cape.mesh);
            this.capeView.invalidate();
          },
          hide: () => {
            this.vatPreview?.dispose();
            this.vatPreview = undefined;
            this.capeView.invalidate();
          },
        },
      );
    } catch (error) {
      this.notices.show(`Export could not open: ${toBillowError(error).message}`, 'error');
    } finally {
      this.exporting = false;
    }
  }

  /**
   * The imports as the export worker must set its core up to bake what this page shows: the cape
   * with the scale used and the core's current pins and response (painted or the defaults, the
   * same pins either way), and the avatar.
   */
  private exportScene(): SceneImports {
    const cape = this.importedCape;
    return {
      cape: cape
        ? { mesh: cape.mesh, uvScale: cape.report.uvScale, paint: { pins: this.core.pinned(), response: this.core.response() } }
        : null,
      avatar: this.importedAvatar?.mesh ?? null,
    };
  }

  dispose(): void {
    this.running = false;
    this.panel.dispose();
    this.editor.dispose();
    this.capeView.dispose();
    this.core.dispose();
  }

  /**
   * Brings the views up to what the core last sent: a new template rebuilds them, a new state
   * (pins, paint, the body) updates the pattern's shading and the body, a new frame is drawn.
   */
  /** Names the crest edits whose peak is not alive at their frame (nothing is deleted), once per change of that list. */
  private noticeMissingCrestEdits(): void {
    const notice = missingCrestEditsNotice(this.params, this.core.missingCrestEdits());
    // It stays until dismissed: the edits keep editing nothing until the parameters or the edits change.
    if (notice !== undefined && notice !== this.missingCrestEditsShown) this.notices.show(notice, 'info', 0);
    this.missingCrestEditsShown = notice;
  }

  private syncViews(): void {
    const core = this.core;
    this.editor.setKeyedTrails(this.keyedTrails.of(this.params));
    if (core.templateRevision !== this.shown.template) {
      this.shown.template = core.templateRevision;
      this.shown.state = -1;
      this.capeView.setTemplate(core);
      this.editor.setTemplate(core);
      this.deformability = core.deformability();
      this.stats.setVertexCount(core.vertexCount);
    }
    if (core.stateRevision !== this.shown.state) {
      this.shown.state = core.stateRevision;
      const k = core.deformability();
      if (!sameValues(k, this.deformability)) {
        this.deformability = k;
        this.editor.setDeformability(k);
      }
      this.paint.setDeformability(k);
      this.capeView.setBody(core.bodyCapsules());
      this.panel.showClips(core.clips(), core.params.clip);
    }
    if (core.frameRevision !== this.shown.frame) {
      this.shown.frame = core.frameRevision;
      this.stats.recordCore(core.lastRunMs);
      this.frameDirty = true;
    }
  }

  /** The paint brush's view of the core (paint-controller.ts): its paint goes to the worker in order. */
  private readonly paintCore = {
    setPaint: (pins: Uint8Array, response: Float32Array): void => {
      void this.core.request({ op: 'setPaint', pins: pins.slice(), response: response.slice() }).then((outcome) => {
        if (outcome.kind === 'refused') this.notices.show(outcome.error.message, 'error');
      });
    },
    pinned: () => this.core.pinned(),
    response: () => this.core.response(),
    welds: () => this.core.welds(),
    deformability: () => this.core.deformability(),
  };
}

/** An outcome's result, or a BillowError saying why there is none (refused, superseded, failed). */
function expectDone<T>(outcome: Outcome<T>, what: string): T {
  switch (outcome.kind) {
    case 'done':
      return outcome.result;
    case 'refused':
      throw new BillowError(outcome.error.message, outcome.error.field);
    case 'superseded':
      throw new BillowError(`${what}: a newer request took its place.`);
    case 'failed':
      throw new BillowError(`${what}: the core stopped.`);
  }
}

/** A fresh u32 seed. The seed then lives in Params, so the result is as reproducible as any other. */
function randomSeed(): number {
  return crypto.getRandomValues(new Uint32Array(1))[0];
}

/** Emitters usually sit on or just outside the pattern: its box plus half a metre on each side. */
function pointSliderRange(bounds: [number, number, number, number]): { min: number; max: number } {
  const margin = 0.5;
  return { min: Math.min(bounds[0], bounds[1]) - margin, max: Math.max(bounds[2], bounds[3]) + margin };
}

/** Whether two links name the same files (and meshes) for the cape and the avatar. */
function sameImports(a: LinkImports | undefined, b: LinkImports | undefined): boolean {
  const same = (x?: { sha256: string; mesh: number }, y?: { sha256: string; mesh: number }): boolean =>
    x === undefined ? y === undefined : y !== undefined && x.sha256 === y.sha256 && x.mesh === y.mesh;
  return same(a?.cape, b?.cape) && same(a?.avatar, b?.avatar);
}

function sameValues(a: Float32Array, b: Float32Array): boolean {
  if (a.length !== b.length) return false;
  for (let i = 0; i < a.length; i++) if (a[i] !== b[i]) return false;
  return true;
}
