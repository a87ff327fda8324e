/// <reference lib="webworker" />
// The readers off the main thread: a large OBJ or glb parses here while the page keeps drawing.
// Protocol (see read-in-worker.ts):
//   in:  { files: SourceFile[] }
//   out: { type: 'done', read: ReadMeshFile } | { type: 'error', message, importError }
import { ImportError } from './imported-mesh';
import { readMeshFile, type ReadMeshFile, type SourceFile } from './read-mesh-file';

export interface ReadWorkerRequest {
  files: SourceFile[];
}

export type ReadWorkerResponse = { type: 'done'; read: ReadMeshFile } | { type: 'error'; message: string; importError: boolean };

declare const self: DedicatedWorkerGlobalScope;

self.addEventListener('message', (event: MessageEvent<ReadWorkerRequest>) => {
  readMeshFile(event.data.files).then(
    (read) => {
      // The meshes' arrays move to the page instead of being copied.
      const transfer = read.meshes.flatMap((m) =>
        [m.positions, m.normals, m.uvs, m.indices, m.sourceVertex].filter((a) => a !== null).map((a) => a.buffer as ArrayBuffer),
      );
      self.postMessage({ type: 'done', read } satisfies ReadWorkerResponse, transfer);
    },
    (error: unknown) => {
      const message = error instanceof Error ? error.message : String(error);
      self.postMessage({ type: 'error', message, importError: error instanceof ImportError } satisfies ReadWorkerResponse);
    },
  );
});
