// readMeshFile in a worker of its own (read-worker.ts), so a large import does not freeze the page;
// where workers cannot start, on the main thread. A refusal comes back as the same ImportError.
import { ImportError } from './imported-mesh';
import type { ReadMeshFile, SourceFile } from './read-mesh-file';
import type { ReadWorkerResponse } from './read-worker';

/** On the main thread, loaded on first use: glTF-Transform stays out of the page's first load. */
async function readHere(files: SourceFile[]): Promise<ReadMeshFile> {
  const { readMeshFile } = await import('./read-mesh-file');
  return readMeshFile(files);
}

export function readInWorker(files: SourceFile[]): Promise<ReadMeshFile> {
  let worker: Worker;
  try {
    worker = new Worker(new URL('./read-worker.ts', import.meta.url), { type: 'module' });
  } catch {
    return readHere(files);
  }
  return new Promise<ReadMeshFile>((resolve, reject) => {
    worker.addEventListener('message', (event: MessageEvent<ReadWorkerResponse>) => {
      worker.terminate();
      const reply = event.data;
      if (reply.type === 'done') resolve(reply.read);
      else reject(reply.importError ? new ImportError(reply.message) : new Error(reply.message));
    });
    worker.addEventListener('error', () => {
      worker.terminate();
      // A worker that cannot start (a restrictive policy): read here instead.
      readHere(files).then(resolve, reject);
    });
    // The file bytes are kept by the page (they are stored and exported), so they are copied.
    worker.postMessage({ files });
  });
}
