/// <reference lib="webworker" />
// The export worker: loads its own instance of the core, bakes and encodes off the main thread and
// reports progress, so the app never freezes. Protocol (see run-export-in-worker.ts):
//   in:  { type: 'export', params, options, scene? }  options = ExportAnimationOptions without callbacks;
//                                                     scene = the imported cape and avatar (apply-scene.ts)
//        { type: 'cancel' }                       honoured between chunks of frames of the bake
//   out: { type: 'progress', progress } ... then { type: 'done', result } | { type: 'error', message, cancelled }
// The request itself runs in run-export-request.ts. Baking yields to the event loop between chunks
// of frames so a 'cancel' message gets through; the factorisation and the encoding are single
// calls, which is why the client also terminates the worker when a cancel is not acknowledged quickly.
import { runExportRequest } from './run-export-request.js';
import type { ExportWorkerRequest, ExportWorkerResponse } from './run-export-request.js';

export type { ExportWorkerRequest, ExportWorkerResponse } from './run-export-request.js';

declare const self: DedicatedWorkerGlobalScope;

let controller: AbortController | undefined;

const post = (message: ExportWorkerResponse, transfer: Transferable[] = []) => self.postMessage(message, transfer);

self.addEventListener('message', (event: MessageEvent<ExportWorkerRequest>) => {
  const request = event.data;
  if (request.type === 'cancel') {
    controller?.abort();
    return;
  }
  controller?.abort();
  const current = new AbortController();
  controller = current;
  void runExportRequest(request, { post, signal: current.signal });
});
