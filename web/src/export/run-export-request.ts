// One export request as the export worker runs it, apart from the worker's globals so that tests
// can run it in Node with a core of their choosing: set the core up with the app's imports, then
// exportAnimation (the caps checked before baking, the bake allocated once and yielding between
// chunks so a cancel gets through), then the result with its files' buffers to transfer.
import { Billow, loadCore } from '../core/billow.js';
import type { Params } from '../core/billow.js';
import { capeSource, openScene } from '../import/apply-scene.js';
import type { SceneImports } from '../import/apply-scene.js';
import { exportAnimation } from './export-animation.js';
import type { ExportAnimationOptions } from './export-animation.js';
import { ExportCancelledError } from './types.js';
import type { ExportProgress, ExportResult, FrameSource } from './types.js';

/** Messages to the worker. */
export type ExportWorkerRequest =
  | { type: 'export'; params: Params; options: Omit<Partial<ExportAnimationOptions>, 'onProgress' | 'signal'>; scene?: SceneImports }
  | { type: 'cancel' };

/** Messages from the worker. */
export type ExportWorkerResponse =
  | { type: 'progress'; progress: ExportProgress }
  | { type: 'done'; result: ExportResult }
  | { type: 'error'; message: string; cancelled: boolean };

/** A core the request bakes from: frames, and a way to free it. */
export type ExportCore = FrameSource & { dispose(): void };

/** Options of {@link runExportRequest}. */
export interface RunExportRequestOptions {
  post: (message: ExportWorkerResponse, transfer?: Transferable[]) => void;
  signal: AbortSignal;
  /** Makes the core; the default loads the wasm and sets the scene's imports up (applyScene). */
  createCore?: (params: Params, scene: SceneImports | undefined) => Promise<{ core: ExportCore; options: Partial<ExportAnimationOptions> }>;
}

/** Runs one export and posts its progress and its outcome (done, or an error with a message). Never throws. */
export async function runExportRequest(
  request: Extract<ExportWorkerRequest, { type: 'export' }>,
  o: RunExportRequestOptions,
): Promise<void> {
  const onProgress = (progress: ExportProgress) => o.post({ type: 'progress', progress });
  try {
    const { core, options } = await (o.createCore ?? createWasmCore)(request.params, request.scene);
    let result: ExportResult;
    try {
      result = await exportAnimation(core, { ...request.options, ...options, params: request.params, onProgress, signal: o.signal });
    } finally {
      core.dispose();
    }
    o.post(
      { type: 'done', result },
      result.files.map((f) => f.bytes.buffer as ArrayBuffer),
    );
  } catch (error) {
    const cancelled = error instanceof ExportCancelledError;
    o.post({ type: 'error', message: cancelled ? 'Export cancelled.' : ((error as Error).message ?? String(error)), cancelled });
  }
}

/** The app's core, set up as the app's is, so the worker bakes the scene the app shows. */
async function createWasmCore(
  params: Params,
  scene: SceneImports | undefined,
): Promise<{ core: ExportCore; options: Partial<ExportAnimationOptions> }> {
  await loadCore();
  if (!scene) return { core: new Billow(params), options: {} };
  // The avatar's rig too (a clip may be one of its own), so the export bakes the frames the app shows.
  const { billow, applied } = openScene(params, scene);
  const options: Partial<ExportAnimationOptions> = {};
  if (scene.cape) options.source = capeSource(scene.cape.mesh, applied.cape ?? undefined);
  // The avatar in a glb is the mannequin's capsules; an imported avatar is already in the user's
  // scene, and the capsules would stand where it is not.
  if (scene.avatar) options.avatar = false;
  return { core: billow, options };
}
