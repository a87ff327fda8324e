import { WebIO } from '@gltf-transform/core';
import type { Document } from '@gltf-transform/core';
import { KHRMeshQuantization } from '@gltf-transform/extensions';

/**
 * Serialises a document to glb bytes. WebIO's writer does no I/O, so the same call works in Node,
 * in a worker and on the main thread.
 */
export async function encodeGlb(document: Document): Promise<Uint8Array> {
  const io = new WebIO().registerExtensions([KHRMeshQuantization]);
  return io.writeBinary(document);
}
