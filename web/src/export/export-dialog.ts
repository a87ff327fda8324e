// The export dialog: format, frame range, fps, loop, error bound; predicted size before exporting;
// then progress with a Cancel button, the actual size and error, and Save. The work runs in a Web
// Worker (run-export-in-worker.ts), so the page keeps animating. Styled to sit next to a lil-gui panel.
import './export-dialog.css';
import type { Params } from '../core/billow.js';
import { estimateExportSize } from './estimate-export-size.js';
import { exportLimitProblem, frameRangeProblem } from './export-limits.js';
import { loopsByDefault, recipeTiming } from './recipe-timing.js';
import type { SceneImports } from '../import/apply-scene.js';
import { runExportInWorker } from './run-export-in-worker.js';
import type { ExportJob } from './run-export-in-worker.js';
import { ExportCancelledError } from './types.js';
import { MORPH_TARGET_LIMIT, morphTargetLimitMessage } from './write-glb.js';
import { vatLayout } from './write-vat.js';
import type { ExportFile, ExportFormat, ExportProgress, ExportResult } from './types.js';

/** Where the dialog's Preview shows a VAT export: the app's 3D view (vat-preview.ts). */
export interface VatPreviewHost {
  /** Plays the export's files beside the live cape, in step with the timeline. */
  show(files: ExportFile[]): Promise<void>;
  /** Removes the preview. */
  hide(): void;
}

const FORMATS: { value: ExportFormat; label: string }[] = [
  { value: 'glb', label: 'glTF binary, exact (.glb)' },
  { value: 'compact', label: 'glTF binary, compact (.glb)' },
  { value: 'pc2', label: 'Point cache (.pc2 + .obj)' },
  { value: 'usd', label: 'USD point cache (.usda)' },
  { value: 'vat', label: 'Vertex animation textures (.glb + .png/.exr + .json)' },
];

const PHASES: Record<ExportProgress['phase'], string> = {
  bake: 'Baking frames',
  factor: 'Factoring (SVD)',
  encode: 'Encoding and measuring the error',
};

let openDialog: HTMLElement | undefined;

/** What an export of a scene whose character plays `clip` holds of the character's motion. */
function motionNoteText(clip: string, format: ExportFormat): string {
  const plays = `The character plays ${clip}: `;
  if (format === 'glb' || format === 'compact')
    return `${plays}the cape is skinned to its rig, and the animation moves both (and the avatar, if included).`;
  if (format === 'usd') return `${plays}the cape's points move with it (and the avatar's, if included).`;
  return `${plays}the cape is baked as it moves with the character; the character is not in the file.`;
}

/**
 * Opens the export dialog. `getParams` is called when the user starts an export, so the current
 * scene is exported even if it changed while the dialog was open; `getScene` likewise gives the
 * imported cape and avatar (none: Billow's own). With `preview`, a finished VAT export offers a
 * Preview in the 3D view, during which the dialog steps aside so the view and timeline can be used.
 * One dialog at a time.
 */
export function openExportDialog(getParams: () => Params, getScene?: () => SceneImports, preview?: VatPreviewHost): void {
  if (openDialog) {
    openDialog.querySelector<HTMLElement>('select, input, button')?.focus();
    return;
  }
  const initial = getParams();
  const timing = recipeTiming(initial);
  const previousFocus = document.activeElement as HTMLElement | null;

  const backdrop = el('div', { className: 'billow-export-backdrop' });
  const dialog = el('div', { className: 'billow-export' });
  dialog.setAttribute('role', 'dialog');
  dialog.setAttribute('aria-modal', 'true');
  dialog.setAttribute('aria-labelledby', 'billow-export-title');
  backdrop.append(dialog);
  const title = el('h2', { id: 'billow-export-title', textContent: 'Export animation' });

  const format = el('select', {});
  for (const f of FORMATS) format.append(el('option', { value: f.value, textContent: f.label }));
  const start = numberInput(0, 0, 1);
  // A looping scene exports one loop by default, closed; any other scene 240 frames.
  const frames = numberInput(timing.loopFrames || 240, 1, 1);
  const fps = numberInput(timing.fps, 1, 1);
  fps.max = '1000';
  const loop = el('input', { type: 'checkbox', checked: loopsByDefault(timing, Number(frames.value)) });
  const errorBound = numberInput(0.5, 0.01, 0.05);
  errorBound.max = '100';
  const avatar = el('input', { type: 'checkbox', checked: false });
  const quantize = el('input', { type: 'checkbox', checked: true });

  const rows = {
    format: row('Format', format),
    start: row('Start frame', start),
    frames: row('Frames', frames),
    fps: row('Frames per second', fps),
    loop: row('Loop (last frame = first)', loop),
    error: row('Max RMS error (% of largest offset)', errorBound),
    avatar: row('Include avatar', avatar),
    quantize: row('Quantise morph targets', quantize),
  };
  // While the character plays a clip, what of its motion the chosen format carries.
  const motionNote = el('div', { className: 'info hidden' });
  const estimate = el('div', { className: 'info' });
  const progressRow = el('div', { className: 'row idle' });
  const progress = el('progress', { max: 1, value: 0 });
  const phase = el('span', {});
  phase.className = 'phase';
  progressRow.append(progress, phase);
  const outcome = el('div', { className: 'info' });
  outcome.setAttribute('aria-live', 'polite');

  const exportButton = el('button', { className: 'primary', textContent: 'Export' });
  const cancelButton = el('button', { textContent: 'Cancel', disabled: true });
  const saveButton = el('button', { className: 'primary', textContent: 'Save', disabled: true });
  const closeButton = el('button', { textContent: 'Close' });
  const previewButton = el('button', { className: 'hidden', textContent: 'Preview' });
  const buttons = el('div', { className: 'buttons' });
  buttons.append(exportButton, cancelButton, saveButton, previewButton, closeButton);
  dialog.append(title, ...Object.values(rows), motionNote, estimate, progressRow, outcome, buttons);

  let job: ExportJob | undefined;
  let result: ExportResult | undefined;
  let previewing = false;
  const stopPreview = () => {
    if (previewing) preview?.hide();
    previewing = false;
    backdrop.classList.remove('previewing');
    previewButton.textContent = 'Preview';
  };
  const offerPreview = () => {
    stopPreview();
    previewButton.classList.toggle('hidden', !(preview && result?.format === 'vat'));
    previewButton.disabled = false;
  };

  const settings = () => {
    const f = format.value as ExportFormat;
    return {
      format: f,
      startFrame: Math.round(Number(start.value)),
      frameCount: Math.round(Number(frames.value)),
      fps: Number(fps.value),
      loop: loop.checked,
      relativeError: Number(errorBound.value) / 100,
      avatar: f !== 'pc2' && f !== 'vat' && avatar.checked,
      quantize: quantize.checked,
      baseName: 'billow',
    };
  };
  // The cape the worker bakes: the imported one's vertices, else the resolution's target count.
  const scene = getScene?.();
  const vertexCount = scene?.cape
    ? scene.cape.mesh.positions.length / 3
    : typeof initial.resolution === 'number'
      ? initial.resolution
      : 6000;
  const problem = (s: ReturnType<typeof settings>): string | undefined => {
    // The same checks and words as exportAnimation and the bake command (export-limits.ts).
    const range = frameRangeProblem(s);
    if (range) return sentence(range);
    if (s.format === 'compact' && !(s.relativeError > 0 && s.relativeError <= 1))
      return 'The error bound must be above 0 and at most 100%.';
    const size = exportLimitProblem({ ...s, vertexCount, triangleCount: 2 * vertexCount, normals: true });
    if (size !== undefined) return sentence(size);
    if (s.format === 'glb' && s.frameCount > MORPH_TARGET_LIMIT)
      return sentence(morphTargetLimitMessage(s.frameCount, 'the compact glb or a vertex animation texture (VAT)'));
    if (s.format === 'vat') {
      try {
        vatLayout(vertexCount, s.frameCount);
      } catch (error) {
        return sentence((error as Error).message);
      }
    }
    return undefined;
  };
  // Offered with the exact glb's morph-target refusal: the same frames as a compact glb.
  const useCompact = el('button', { textContent: 'Use the compact glb' });
  const useCompactRow = el('div', { className: 'buttons hidden' });
  useCompactRow.append(useCompact);
  estimate.after(useCompactRow);
  useCompact.addEventListener('click', () => {
    format.value = 'compact';
    refresh();
    format.focus();
  });

  const refresh = () => {
    const s = settings();
    const glb = s.format === 'glb' || s.format === 'compact';
    rows.error.classList.toggle('hidden', s.format !== 'compact');
    rows.avatar.classList.toggle('hidden', !glb && s.format !== 'usd');
    rows.quantize.classList.toggle('hidden', !glb);
    const clip = getParams().clip;
    motionNote.classList.toggle('hidden', !clip);
    motionNote.textContent = clip ? motionNoteText(clip, s.format) : '';
    // A finished export no longer matches changed settings.
    result = undefined;
    offerPreview();
    saveButton.disabled = true;
    outcome.textContent = '';
    const bad = problem(s);
    exportButton.disabled = job !== undefined || bad !== undefined;
    // Toggled, never rebuilt: the blur that precedes a click on it refreshes the dialog.
    useCompactRow.classList.toggle('hidden', !(s.format === 'glb' && s.frameCount > MORPH_TARGET_LIMIT));
    if (bad) {
      estimate.innerHTML = '';
      estimate.append(el('span', { className: 'error', textContent: bad }));
      return;
    }
    const size = estimateExportSize({ ...s, vertexCount, triangleCount: 2 * vertexCount, normals: true });
    estimate.innerHTML = '';
    estimate.append(
      'Predicted size: ',
      el('strong', { textContent: `${size.upperBound ? 'at most ' : '≈ '}${formatBytes(size.bytes)}` }),
      s.format === 'compact'
        ? ' (K and the error are known after export)'
        : s.format === 'glb'
          ? s.quantize
            ? ' · error ≤ 0.03 mm'
            : ' · float32, exact'
          : s.format === 'vat'
            ? ' · 16-bit PNG and float32 EXR'
            : ' · exact',
    );
  };
  for (const input of [format, start, frames, fps, loop, errorBound, avatar, quantize]) {
    input.addEventListener('input', refresh);
    input.addEventListener('change', refresh);
  }

  const setBusy = (busy: boolean) => {
    for (const input of [format, start, frames, fps, loop, errorBound, avatar, quantize]) input.disabled = busy;
    exportButton.disabled = busy;
    cancelButton.disabled = !busy;
    progressRow.classList.toggle('idle', !busy);
  };

  exportButton.addEventListener('click', () => {
    const s = settings();
    if (problem(s) || job) return;
    result = undefined;
    saveButton.disabled = true;
    outcome.textContent = '';
    progress.value = 0;
    phase.textContent = 'Starting…';
    setBusy(true);
    const current = runExportInWorker(getParams(), {
      export: s,
      scene: getScene?.(),
      onProgress: (p) => {
        // The bake is most of the time for glb and pc2; factoring dominates for compact.
        // Shares of the time per phase, from bench:export (240 frames of the default cape).
        const share = {
          glb: { bake: [0, 0.25], factor: [0.25, 0.25], encode: [0.25, 1] },
          compact: { bake: [0, 0.05], factor: [0.05, 0.2], encode: [0.2, 1] },
          pc2: { bake: [0, 0.8], factor: [0.8, 0.8], encode: [0.8, 1] },
          usd: { bake: [0, 0.3], factor: [0.3, 0.3], encode: [0.3, 1] },
          vat: { bake: [0, 0.5], factor: [0.5, 0.5], encode: [0.5, 1] },
        }[s.format];
        const [a, b] = share[p.phase];
        progress.value = a + ((b - a) * p.done) / Math.max(1, p.total);
        phase.textContent = PHASES[p.phase];
      },
    });
    job = current;
    current.result
      .then((r) => {
        result = r;
        offerPreview();
        saveButton.disabled = false;
        outcome.innerHTML = '';
        outcome.append(...describe(r));
        saveButton.focus();
      })
      .catch((error: Error) => {
        outcome.innerHTML = '';
        outcome.append(
          el('span', {
            className: error instanceof ExportCancelledError ? '' : 'error',
            textContent: error instanceof ExportCancelledError ? 'Export cancelled.' : `Export failed: ${error.message}`,
          }),
        );
      })
      .finally(() => {
        if (job === current) job = undefined;
        setBusy(false);
        exportButton.disabled = problem(settings()) !== undefined;
      });
  });
  cancelButton.addEventListener('click', () => job?.cancel());
  saveButton.addEventListener('click', () => {
    if (result) download(result);
  });
  previewButton.addEventListener('click', () => {
    if (!preview || !result) return;
    if (previewing) {
      stopPreview();
      return;
    }
    const shown = result;
    previewButton.disabled = true;
    preview
      .show(shown.files)
      .then(() => {
        // Settings changed (or the dialog closed) while the files were read: not this preview.
        if (result !== shown || !openDialog) return preview.hide();
        previewing = true;
        backdrop.classList.add('previewing');
        previewButton.textContent = 'Close preview';
      })
      .catch((error: Error) => {
        outcome.append(el('br', {}), el('span', { className: 'error', textContent: `Preview failed: ${error.message}` }));
      })
      .finally(() => {
        previewButton.disabled = false;
      });
  });
  const close = () => {
    stopPreview();
    job?.cancel();
    backdrop.remove();
    document.removeEventListener('keydown', onKey, true);
    openDialog = undefined;
    previousFocus?.focus?.();
  };
  const onKey = (event: KeyboardEvent) => {
    if (event.key === 'Escape') {
      event.stopPropagation();
      if (job) job.cancel();
      else close();
    }
  };
  closeButton.addEventListener('click', close);
  backdrop.addEventListener('mousedown', (event) => {
    if (event.target === backdrop && !job) close();
  });
  document.addEventListener('keydown', onKey, true);

  document.body.append(backdrop);
  openDialog = backdrop;
  refresh();
  format.focus();
}

function describe(r: ExportResult): (string | HTMLElement)[] {
  const parts: (string | HTMLElement)[] = ['Actual size: ', el('strong', { textContent: formatBytes(r.byteLength) })];
  parts.push(` · ${r.vertexCount.toLocaleString()} vertices × ${r.frameCount} frames`);
  if (r.format === 'compact') parts.push(` · K = ${r.components} basis shapes (+1 bias target)`);
  if (r.format === 'pc2' || r.format === 'usd') parts.push(' · exact positions');
  else if (r.format === 'vat') {
    parts.push(
      el('br', {}),
      `${r.files.length} files · error of the 16-bit PNG: RMS `,
      el('strong', { textContent: mm(r.error.rms) }),
      ', max ',
      el('strong', { textContent: mm(r.error.max) }),
      ' (the EXR: float32)',
    );
  } else {
    parts.push(
      el('br', {}),
      'Error: RMS ',
      el('strong', { textContent: mm(r.error.rms) }),
      ', max ',
      el('strong', { textContent: mm(r.error.max) }),
    );
    if (r.error.bound !== undefined) parts.push(` (bound ${mm(r.error.bound)})`);
  }
  if (r.normalError) {
    parts.push(
      el('br', {}),
      'Normals: RMS ',
      el('strong', { textContent: `${r.normalError.rms.toFixed(2)}°` }),
      ', max ',
      el('strong', { textContent: `${r.normalError.max.toFixed(1)}°` }),
    );
  }
  return parts;
}

function download(r: ExportResult): void {
  for (const file of r.files) {
    const url = URL.createObjectURL(new Blob([file.bytes as Uint8Array<ArrayBuffer>], { type: file.mimeType }));
    const a = el('a', { href: url, download: file.name });
    document.body.append(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(url), 10_000);
  }
}

function formatBytes(bytes: number): string {
  if (bytes < 1024) return `${bytes} B`;
  if (bytes < 1024 * 1024) return `${(bytes / 1024).toFixed(1)} KB`;
  return `${(bytes / 1024 / 1024).toFixed(2)} MB`;
}

function mm(metres: number): string {
  return `${(metres * 1000).toPrecision(2)} mm`;
}

function el<K extends keyof HTMLElementTagNameMap>(tag: K, props: Partial<HTMLElementTagNameMap[K]>): HTMLElementTagNameMap[K] {
  return Object.assign(document.createElement(tag), props);
}

function numberInput(value: number, min: number, step: number): HTMLInputElement {
  return el('input', { type: 'number', value: String(value), min: String(min), step: String(step) });
}

let rowId = 0;
function row(label: string, control: HTMLInputElement | HTMLSelectElement): HTMLDivElement {
  const id = `billow-export-${rowId++}`;
  control.id = id;
  const r = el('div', { className: 'row' });
  r.append(el('label', { htmlFor: id, textContent: label }), control);
  return r;
}

/** A message of export-limits.ts as a sentence of the dialog. */
function sentence(text: string): string {
  return `${text.charAt(0).toUpperCase()}${text.slice(1)}.`;
}
