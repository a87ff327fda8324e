import type { Params } from '../core/billow.js';
import type { SceneImports } from '../import/apply-scene.js';
import type { ExportAnimationOptions } from './export-animation.js';
import type { ExportWorkerRequest, ExportWorkerResponse } from './export-worker.js';
import { ExportCancelledError } from './types.js';
import type { ExportProgress, ExportResult } from './types.js';
import { assignDefaults } from './assign-defaults.js';

/** Options of {@link runExportInWorker}. */
interface RunExportInWorkerOptions {
  /** The export's settings (format, frame range, ...). */
  export: Omit<Partial<ExportAnimationOptions>, 'onProgress' | 'signal'>;
  /** The imported cape and avatar the app shows (and the paint); the worker sets its core up with them. */
  scene?: SceneImports;
  onProgress?: (progress: ExportProgress) => void;
  /** How long a cancel may take before the worker is terminated, ms (factor/encode cannot stop midway). */
  cancelGraceMs: number;
  /** Makes the worker; the default is Vite's module-worker pattern for export-worker.ts. */
  createWorker: () => Worker;
}

const RUN_EXPORT_IN_WORKER_DEFAULTS: Omit<RunExportInWorkerOptions, 'export' | 'onProgress' | 'scene'> = {
  cancelGraceMs: 300,
  createWorker: () => new Worker(new URL('./export-worker.ts', import.meta.url), { type: 'module' }),
};

/** A running export. */
export interface ExportJob {
  /** Resolves with the files; rejects with ExportCancelledError on cancel, or an Error with a readable message. */
  result: Promise<ExportResult>;
  /** Stops the export now: asks the worker, and terminates it if it does not stop within the grace time. */
  cancel(): void;
}

/** Runs one export in a fresh worker (its own core instance), so the page stays responsive. */
export function runExportInWorker(params: Params, options: Partial<RunExportInWorkerOptions> = {}): ExportJob {
  const o = assignDefaults(RUN_EXPORT_IN_WORKER_DEFAULTS, options);
  const worker = o.createWorker();
  let settle: { resolve: (r: ExportResult) => void; reject: (e: Error) => void } | undefined;
  let finished = false;
  const finish = () => {
    finished = true;
    worker.terminate();
  };
  const result = new Promise<ExportResult>((resolve, reject) => {
    settle = { resolve, reject };
  });
  worker.addEventListener('message', (event: MessageEvent<ExportWorkerResponse>) => {
    const message = event.data;
    if (finished) return;
    if (message.type === 'progress') o.onProgress?.(message.progress);
    else if (message.type === 'done') {
      finish();
      settle?.resolve(message.result);
    } else {
      finish();
      settle?.reject(message.cancelled ? new ExportCancelledError() : new Error(message.message));
    }
  });
  worker.addEventListener('error', (event) => {
    if (finished) return;
    finish();
    settle?.reject(new Error(`the export worker failed: ${event.message || 'could not start (is the core built?)'}`));
  });
  // A copy of the scene, its arrays moved rather than copied again: the app keeps its own.
  const scene = o.scene ? structuredClone(o.scene) : undefined;
  const request: ExportWorkerRequest = { type: 'export', params: structuredClone(params), options: o.export ?? {}, scene };
  worker.postMessage(request, scene ? buffersOf(scene) : []);
  return {
    result,
    cancel() {
      if (finished) return;
      worker.postMessage({ type: 'cancel' } satisfies ExportWorkerRequest);
      setTimeout(() => {
        if (finished) return;
        finish();
        settle?.reject(new ExportCancelledError());
      }, o.cancelGraceMs);
    },
  };
}

/** Every ArrayBuffer under `value`, once each (a buffer listed twice in a transfer list is an error). */
export function buffersOf(value: unknown, found = new Set<ArrayBuffer>()): ArrayBuffer[] {
  if (ArrayBuffer.isView(value)) {
    if (value.buffer instanceof ArrayBuffer) found.add(value.buffer);
  } else if (typeof value === 'object' && value !== null) {
    for (const item of Object.values(value)) buffersOf(item, found);
  }
  return [...found];
}
