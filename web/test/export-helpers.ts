// Shared by the export tests: a synthetic frame source (so the encoders can be tested without the
// wasm), the Khronos validator, a three.js read-back of a glb in Node, and the bake command run as
// its own process.
import { execFile } from 'node:child_process';
import { join, resolve } from 'node:path';
import { promisify } from 'node:util';
import { AnimationMixer, Mesh, Vector3 } from 'three';
import type { AnimationClip, Object3D } from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import validator from 'gltf-validator';
import type { FrameSource } from '../src/export/types.js';

/**
 * A flat cols × rows grid in the xy plane (normals +z) whose offsets are a few travelling cosine
 * bumps: smooth in space and time, so it compresses like the smooth profile's frames
 * (few basis shapes for a small error).
 */
export function syntheticSource(cols = 30, rows = 20): FrameSource {
  const n = cols * rows;
  const rest = new Float32Array(n * 3);
  const restNormals = new Float32Array(n * 3);
  const uvs = new Float32Array(n * 2);
  for (let r = 0; r < rows; r++) {
    for (let c = 0; c < cols; c++) {
      const v = r * cols + c;
      const u = c / (cols - 1);
      const w = r / (rows - 1);
      rest.set([u - 0.5, 1.5 - w, -0.2], v * 3);
      restNormals.set([0, 0, -1], v * 3);
      uvs.set([u, w], v * 2);
    }
  }
  const tris: number[] = [];
  for (let r = 0; r + 1 < rows; r++) {
    for (let c = 0; c + 1 < cols; c++) {
      const a = r * cols + c;
      // Counter-clockwise seen from -z (the normal side).
      tris.push(a, a + cols, a + 1, a + 1, a + cols, a + cols + 1);
    }
  }
  const indices = Uint32Array.from(tris);
  const positions = new Float32Array(n * 3);
  const normals = new Float32Array(n * 3);
  const offsets = new Float32Array(n);
  let frame = 0;
  const evaluate = () => {
    for (let v = 0; v < n; v++) {
      const u = uvs[v * 2];
      const w = uvs[v * 2 + 1];
      const k = Math.min(1, w * 3); // pinned along the top row
      const m = 0.04 * Math.cos(2 * Math.PI * (w * 3 - frame * 0.02)) * (0.6 + 0.4 * Math.cos(2 * Math.PI * u));
      offsets[v] = k * m;
      for (let i = 0; i < 3; i++) positions[v * 3 + i] = rest[v * 3 + i] + offsets[v] * restNormals[v * 3 + i];
    }
    // Normals from the height field's gradient by central differences.
    for (let r = 0; r < rows; r++) {
      for (let c = 0; c < cols; c++) {
        const v = r * cols + c;
        const at = (rr: number, cc: number) => offsets[Math.max(0, Math.min(rows - 1, rr)) * cols + Math.max(0, Math.min(cols - 1, cc))];
        const gx = (at(r, c + 1) - at(r, c - 1)) * (cols - 1) * 0.5;
        const gy = (at(r + 1, c) - at(r - 1, c)) * (rows - 1) * 0.5;
        const len = Math.hypot(gx, gy, 1);
        normals.set([gx / len, -gy / len, -1 / len], v * 3);
      }
    }
  };
  evaluate();
  return {
    vertexCount: n,
    triangleCount: indices.length / 3,
    seek(f: number) {
      frame = f;
      evaluate();
    },
    step() {
      frame++;
      evaluate();
    },
    positions: () => positions,
    normals: () => normals,
    offsets: () => offsets,
    restPositions: () => rest.slice(),
    restNormals: () => restNormals.slice(),
    uvs: () => uvs.slice(),
    indices: () => indices.slice(),
    bodyCapsules: () => Float32Array.from([0, 1.0, 0, 0, 1.5, 0, 0.15, 0, 1.75, 0, 0, 1.75, 0, 0.11]),
  };
}

/** The Khronos glTF-Validator's report of a glb (no external resources: a glb is self-contained). */
export async function validateGlb(bytes: Uint8Array) {
  return validator.validateBytes(bytes, {
    maxIssues: 50,
    externalResourceFunction: () => Promise.reject(new Error('no external resources')),
  });
}

/** What three's GLTFLoader makes of a glb. */
export interface LoadedGlb {
  scene: Object3D;
  animations: AnimationClip[];
  cape: Mesh;
  userData: Record<string, unknown>;
}

/** Parses a glb with three's GLTFLoader in Node (no textures, so no image decoding is needed). */
export function loadGlb(bytes: Uint8Array): Promise<LoadedGlb> {
  const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength) as ArrayBuffer;
  return new Promise((resolve, reject) => {
    new GLTFLoader().parse(
      buffer,
      '',
      (gltf) => {
        let cape: Mesh | undefined;
        gltf.scene.traverse((o) => {
          if (o instanceof Mesh && o.morphTargetInfluences && !cape) cape = o;
        });
        if (!cape) return reject(new Error('no morphing mesh in the glb'));
        resolve({ scene: gltf.scene, animations: gltf.animations, cape, userData: gltf.scene.userData });
      },
      reject,
    );
  });
}

/**
 * The positions three.js shows at `time` seconds: the clip evaluated by an AnimationMixer, then the
 * morph targets blended on the CPU by Mesh.getVertexPosition (the same formula as the GPU path,
 * dequantising normalized attributes).
 */
export function blendedPositions(loaded: LoadedGlb, time: number): Float32Array {
  const mixer = new AnimationMixer(loaded.scene);
  mixer.clipAction(loaded.animations[0]).play();
  mixer.setTime(time);
  const mesh = loaded.cape;
  const count = mesh.geometry.getAttribute('position').count;
  const out = new Float32Array(count * 3);
  const p = new Vector3();
  for (let i = 0; i < count; i++) {
    mesh.getVertexPosition(i, p);
    out.set([p.x, p.y, p.z], i * 3);
  }
  mixer.stopAllAction();
  return out;
}

/** Largest distance between corresponding points of two 3n arrays. */
export function maxDistance(a: ArrayLike<number>, b: ArrayLike<number>): number {
  let max = 0;
  for (let i = 0; i < a.length; i += 3) {
    max = Math.max(max, Math.hypot(a[i] - b[i], a[i + 1] - b[i + 1], a[i + 2] - b[i + 2]));
  }
  return max;
}

/** What one run of the bake command gave: its exit code and output. */
export interface Bake {
  code: number;
  stdout: string;
  stderr: string;
}

const run = promisify(execFile);
const root = resolve(import.meta.dirname, '../..');
const tsx = join(root, 'node_modules', '.bin', 'tsx');

/** Runs `npm run bake`'s script (scripts/bake.ts) with `args` from the repository's root, in a process of its own. */
export async function bake(...args: string[]): Promise<Bake> {
  try {
    const { stdout, stderr } = await run(tsx, ['scripts/bake.ts', ...args], { cwd: root });
    return { code: 0, stdout, stderr };
  } catch (error) {
    const e = error as { code: number; stdout: string; stderr: string };
    return { code: e.code, stdout: e.stdout, stderr: e.stderr };
  }
}
