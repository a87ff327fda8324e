// The export caps: a request over them is refused with one message by every path that starts an
// export — exportAnimation (the library, the bake command), the export worker's request and
// bakeFrames — before anything is baked or allocated; and a bake is allocated once, at its size.
import { describe, expect, it } from 'vitest';
import { bakeFrames, bakeFramesInChunks } from '../src/export/bake-frames.js';
import { exportAnimation } from '../src/export/export-animation.js';
import { exportLimitProblem, frameRangeProblem, MAX_EXPORT_BYTES, MAX_EXPORT_VERTEX_FRAMES } from '../src/export/export-limits.js';
import { runExportRequest } from '../src/export/run-export-request.js';
import type { ExportCore, ExportWorkerResponse } from '../src/export/run-export-request.js';
import { ExportInputError } from '../src/export/types.js';
import { defaultParams, loadCoreSync } from '../src/core/billow.js';
import { readFileSync } from 'node:fs';
import { WASM_PATH } from './load-core.js';
import { syntheticSource } from './export-helpers.js';

/**
 * A core of `vertexCount` vertices that records every call and holds no frame: asking it for one
 * is a failure of the test (the cap must refuse first).
 */
function recordingCore(vertexCount: number): { core: ExportCore; calls: string[] } {
  const calls: string[] = [];
  const frame = (name: string) => () => {
    calls.push(name);
    throw new Error(`${name}() was called: the export was not refused before baking`);
  };
  const core: ExportCore = {
    vertexCount,
    triangleCount: 2 * vertexCount,
    seek: frame('seek'),
    step: frame('step'),
    positions: frame('positions'),
    normals: frame('normals'),
    offsets: frame('offsets'),
    restPositions: frame('restPositions'),
    restNormals: frame('restNormals'),
    uvs: frame('uvs'),
    indices: frame('indices'),
    bodyCapsules: frame('bodyCapsules'),
    dispose: () => calls.push('dispose'),
  };
  return { core, calls };
}

// The reproduction: 1,000 frames of 200,000 vertices allocated 3 GiB in the app before a cancel.
const FRAMES = 1000;
const VERTICES = 200_000;
const REFUSAL = exportLimitProblem({
  format: 'glb',
  vertexCount: VERTICES,
  triangleCount: 2 * VERTICES,
  frameCount: FRAMES,
  loop: false,
  quantize: true,
  normals: true,
  avatar: false,
});

describe('1000 frames × 200k vertices', () => {
  it('is over the vertex-frame cap, with a message saying what to lower', () => {
    expect(FRAMES * VERTICES).toBeGreaterThan(MAX_EXPORT_VERTEX_FRAMES);
    expect(REFUSAL).toBe(
      `1000 frames of 200000 vertices is 200000000 vertex-frames, more than the ${MAX_EXPORT_VERTEX_FRAMES} one export may bake; ` +
        'export at most 100 frames, or lower the resolution',
    );
  });

  it('is refused by exportAnimation before a frame is asked for', async () => {
    const { core, calls } = recordingCore(VERTICES);
    await expect(exportAnimation(core, { format: 'glb', frameCount: FRAMES })).rejects.toThrow(new ExportInputError(REFUSAL!));
    expect(calls).toEqual([]);
  });

  it("is refused by the export worker's request, which posts the same message and frees the core", async () => {
    const { core, calls } = recordingCore(VERTICES);
    const posted: ExportWorkerResponse[] = [];
    await runExportRequest(
      { type: 'export', params: { ...defaultParamsOrEmpty() }, options: { format: 'glb', frameCount: FRAMES } },
      { post: (m) => posted.push(m), signal: new AbortController().signal, createCore: () => Promise.resolve({ core, options: {} }) },
    );
    expect(posted).toEqual([{ type: 'error', message: REFUSAL, cancelled: false }]);
    expect(calls).toEqual(['dispose']);
  });

  it('is refused by bakeFrames (sync and in chunks) before it allocates', async () => {
    const { core, calls } = recordingCore(VERTICES);
    const message = REFUSAL!.replace(/; export at most.*$/, '');
    expect(() => bakeFrames(core, { frameCount: FRAMES })).toThrow(message);
    await expect(bakeFramesInChunks(core, { frameCount: FRAMES })).rejects.toThrow(message);
    expect(calls).toEqual([]);
  });
});

describe('the byte cap', () => {
  it('refuses a USD export whose text could pass 1 GiB, though its frames fit', async () => {
    // 17,000 frames × 1,000 vertices is within the vertex-frame cap; the USD text holds about 39
    // bytes per vertex per sampled attribute (points and normals) and 80 per sample:
    // 17,000 × (1,000 × 2 × 39 + 80) bytes ≈ 1266 MiB.
    const { core, calls } = recordingCore(1000);
    const request = { format: 'usd', vertexCount: 1000, triangleCount: 2000, frameCount: 17_000 } as const;
    const problem = exportLimitProblem({ ...request, loop: false, quantize: true, normals: true, avatar: false });
    expect(problem).toMatch(new RegExp(`^the usd export would be about 126\\d MiB, more than the ${MAX_EXPORT_BYTES / 2 ** 20} MiB`));
    await expect(exportAnimation(core, { ...request, loop: false })).rejects.toThrow(problem);
    expect(calls).toEqual([]);
  });

  it('does not hold a compact export over the cap by weights it cannot have', () => {
    // The compact glb has at most MORPH_TARGET_LIMIT targets, so 17,000 frames weigh 17,000 × 240 × 2
    // bytes (about 8 MiB), not a weight per frame per frame.
    const request = { format: 'compact', vertexCount: 1000, triangleCount: 2000, frameCount: 17_000 } as const;
    expect(exportLimitProblem({ ...request, loop: false, quantize: true, normals: true, avatar: false })).toBeUndefined();
  });
});

describe('frame range bounds', () => {
  it.each([
    [{ startFrame: 0, frameCount: 3, fps: 1e-300 }, 'fps must be a number from 1 to 1000 (got 1e-300)'], // infinite glTF key times
    [{ startFrame: 4294967294, frameCount: 3, fps: 30 }, 'start frame + frames must be at most 2147483647 (got 4294967294 + 3)'], // wrapped u32
    [{ startFrame: 0, frameCount: 2 ** 20 + 1, fps: 30 }, 'frames must be a whole number from 1 to 1048576 (got 1048577)'],
    [{ startFrame: 0.5, frameCount: 3, fps: 30 }, 'start frame must be a whole number of at least 0 (got 0.5)'],
  ])('%o: %s', (range, message) => {
    expect(frameRangeProblem(range)).toBe(message);
    expect(() => bakeFrames(syntheticSource(), range)).toThrow(message);
  });

  it('accepts the ends of the ranges', () => {
    expect(frameRangeProblem({ startFrame: 2 ** 31 - 2, frameCount: 1, fps: 1 })).toBeUndefined();
    expect(frameRangeProblem({ startFrame: 0, frameCount: 2 ** 20, fps: 1000 })).toBeUndefined();
  });
});

describe('bakeFramesInChunks', () => {
  it('yields between chunks and gives the bits bakeFrames gives', async () => {
    let pauses = 0;
    const chunked = await bakeFramesInChunks(syntheticSource(), {
      frameCount: 10,
      chunkFrames: 4,
      pause: () => {
        pauses++;
        return Promise.resolve();
      },
    });
    expect(pauses).toBe(2); // after frames 4 and 8 of 10
    expect(chunked.positions).toEqual(bakeFrames(syntheticSource(), { frameCount: 10 }).positions);
  });
});

/** The core's defaults, for a request's params (the recording core ignores them). */
function defaultParamsOrEmpty(): ReturnType<typeof defaultParams> {
  loadCoreSync(readFileSync(WASM_PATH));
  return defaultParams();
}
