/// <reference lib="webworker" />
// The export worker: loads its own instance of the core, bakes and encodes off the main thread and
// reports progress, so the app never freezes. Protocol (see run-export-in-worker.ts):
//   in:  { type: 'export', params, options, scene? }  options = ExportAnimationOptions without callbacks;
//                                                     scene = the imported cape and avatar (apply-scene.ts)
//        { type: 'cancel' }                       honoured between frames of the bake
//   out: { type: 'progress', progress } ... then { type: 'done', result } | { type: 'error', message, cancelled }
// Baking yields to the event loop between chunks of frames so a 'cancel' message gets through; the
// factorisation and the encoding are single calls, which is why the client also terminates the
// worker when a cancel is not acknowledged quickly.
import { Billow, loadCore } from '../core/billow.js';
import type { Params } from '../core/billow.js';
import { applyScene, capeSource } from '../import/apply-scene.js';
import type { SceneImports } from '../import/apply-scene.js';
import { checkRequest, encodeBake } from './export-animation.js';
import type { ExportAnimationOptions } from './export-animation.js';
import { bakeFrames } from './bake-frames.js';
import { loopsByDefault, recipeTiming } from './recipe-timing.js';
import { ExportCancelledError } from './types.js';
import type { Bake, ExportProgress, ExportResult } from './types.js';

/** Messages to the worker. */
export type ExportWorkerRequest =
  | { type: 'export'; params: Params; options: Omit<Partial<ExportAnimationOptions>, 'onProgress' | 'signal'>; scene?: SceneImports }
  | { type: 'cancel' };

/** Messages from the worker. */
export type ExportWorkerResponse =
  | { type: 'progress'; progress: ExportProgress }
  | { type: 'done'; result: ExportResult }
  | { type: 'error'; message: string; cancelled: boolean };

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
  run(request.params, request.options, request.scene, current.signal).catch((error: unknown) => {
    const cancelled = error instanceof ExportCancelledError;
    post({ type: 'error', message: cancelled ? 'Export cancelled.' : ((error as Error).message ?? String(error)), cancelled });
  });
});

async function run(
  params: Params,
  requested: Omit<Partial<ExportAnimationOptions>, 'onProgress' | 'signal'>,
  scene: SceneImports | undefined,
  signal: AbortSignal,
): Promise<void> {
  await loadCore();
  const billow = new Billow(params);
  const onProgress = (progress: ExportProgress) => post({ type: 'progress', progress });
  let bake: Bake;
  let options = requested;
  try {
    // The same setup as the app's core, so the worker bakes the scene the app shows.
    const applied = scene ? applyScene(billow, scene) : undefined;
    if (scene?.cape) options = { ...options, source: capeSource(scene.cape.mesh, applied?.cape ?? undefined) };
    // The avatar in a glb is the mannequin's capsules; an imported avatar is already in the user's
    // scene, and the capsules would stand where it is not.
    if (scene?.avatar) options = { ...options, avatar: false };
    checkRequest(billow, { format: options.format ?? 'glb', frameCount: options.frameCount ?? 240 });
    bake = await bakeInChunks(billow, params, options, signal, onProgress);
  } finally {
    billow.dispose();
  }
  const result = await encodeBake(bake, { ...options, onProgress, signal });
  post(
    { type: 'done', result },
    result.files.map((f) => f.bytes.buffer as ArrayBuffer),
  );
}

/** bakeFrames in chunks of frames with a yield between them, so 'cancel' messages are received. */
async function bakeInChunks(
  billow: Billow,
  params: Params,
  options: Omit<Partial<ExportAnimationOptions>, 'onProgress' | 'signal'>,
  signal: AbortSignal,
  onProgress: (p: ExportProgress) => void,
): Promise<Bake> {
  const start = options.startFrame ?? 0;
  const total = options.frameCount ?? 240;
  const chunk = 16;
  const parts: Bake[] = [];
  for (let done = 0; done < total; done += chunk) {
    await new Promise((resolve) => setTimeout(resolve, 0));
    if (signal.aborted) throw new ExportCancelledError();
    const count = Math.min(chunk, total - done);
    parts.push(
      bakeFrames(billow, {
        startFrame: start + done,
        frameCount: count,
        fps: options.fps ?? recipeTiming(params).fps,
        loop: options.loop ?? loopsByDefault(recipeTiming(params), total),
        seek: done === 0,
        params,
        source: options.source,
        signal,
      }),
    );
    onProgress({ phase: 'bake', done: done + count, total });
  }
  return joinBakes(parts, start);
}

function joinBakes(parts: Bake[], startFrame: number): Bake {
  const first = parts[0];
  const cat = (pick: (b: Bake) => Float32Array) => {
    const out = new Float32Array(parts.reduce((s, b) => s + pick(b).length, 0));
    let at = 0;
    for (const b of parts) {
      out.set(pick(b), at);
      at += pick(b).length;
    }
    return out;
  };
  return {
    ...first,
    startFrame,
    frameCount: parts.reduce((s, b) => s + b.frameCount, 0),
    positions: cat((b) => b.positions),
    normals: cat((b) => b.normals),
    offsets: cat((b) => b.offsets),
  };
}
