// Exports of a cape from the user's own file: written back in the file's terms (its node's name,
// transform and material, its texture coordinates and its vertex order), so the exported cape
// replaces the original in the user's scene. Synthetic frames (no wasm): the frame source stands for
// the core, which works in world space.
import { deflateSync } from 'node:zlib';
import type { Mesh, MeshStandardMaterial } from 'three';
import { Matrix4, Quaternion, Vector3 } from 'three';
import { OBJLoader } from 'three/examples/jsm/loaders/OBJLoader.js';
import { describe, expect, it } from 'vitest';
import { bakeFrames } from '../src/export/bake-frames.js';
import { exportAnimation } from '../src/export/export-animation.js';
import type { CapeSource, MaterialSnapshot } from '../src/export/types.js';
import { blendedPositions, loadGlb, maxDistance, syntheticSource, validateGlb } from './export-helpers.js';

/** A valid 2×2 RGBA PNG (for the validator and the material's texture). */
function tinyPng(): Uint8Array {
  const crcTable = Array.from({ length: 256 }, (_, n) => {
    let c = n;
    for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
    return c >>> 0;
  });
  const crc = (bytes: Uint8Array) => {
    let c = 0xffffffff;
    for (const b of bytes) c = crcTable[(c ^ b) & 0xff] ^ (c >>> 8);
    return (c ^ 0xffffffff) >>> 0;
  };
  const chunk = (type: string, data: Uint8Array) => {
    const out = new Uint8Array(12 + data.length);
    const view = new DataView(out.buffer);
    view.setUint32(0, data.length);
    out.set(new TextEncoder().encode(type), 4);
    out.set(data, 8);
    view.setUint32(8 + data.length, crc(out.subarray(4, 8 + data.length)));
    return out;
  };
  const header = new Uint8Array(13);
  new DataView(header.buffer).setUint32(0, 2);
  new DataView(header.buffer).setUint32(4, 2);
  header.set([8, 6, 0, 0, 0], 8); // 8 bits, RGBA
  const rows = Uint8Array.from([0, 255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 0, 255, 255, 255, 255, 255, 255]);
  const parts = [
    Uint8Array.from([137, 80, 78, 71, 13, 10, 26, 10]),
    chunk('IHDR', header),
    chunk('IDAT', deflateSync(rows)),
    chunk('IEND', new Uint8Array()),
  ];
  const png = new Uint8Array(parts.reduce((s, p) => s + p.length, 0));
  let at = 0;
  for (const p of parts) {
    png.set(p, at);
    at += p.length;
  }
  return png;
}

/** The user's node: in centimetres (scale 0.01), turned 90° about y and moved, as files from DCC tools often are. */
const WORLD = new Matrix4().compose(
  new Vector3(0.1, 0.2, -0.3),
  new Quaternion().setFromAxisAngle(new Vector3(0, 1, 0), Math.PI / 2),
  new Vector3(0.01, 0.01, 0.01),
);

const MATERIAL: MaterialSnapshot = {
  name: 'Velvet',
  baseColorFactor: [0.2, 0.3, 0.9, 1],
  metallicFactor: 0.1,
  roughnessFactor: 0.7,
  emissiveFactor: [0, 0, 0],
  alphaMode: 'OPAQUE',
  alphaCutoff: 0.5,
  doubleSided: true,
  textures: {
    baseColor: {
      image: tinyPng(),
      mimeType: 'image/png',
      name: 'weave',
      texCoord: 0,
      magFilter: 9728,
      minFilter: null,
      wrapS: 10497,
      wrapT: 33648,
    },
  },
};

/** A glTF-like source for the synthetic cape: its vertex order is the file's, its UVs are the file's own. */
function gltfSource(n: number): CapeSource {
  return {
    name: 'HeroCape',
    worldMatrix: WORLD.toArray(),
    textureUvs: Float32Array.from({ length: 2 * n }, (_, i) => (i % 2 ? 0.25 : 0.75) + i * 1e-4),
    sourceVertex: Uint32Array.from({ length: n }, (_, i) => i),
    sourceVertexCount: n,
    filePositions: null,
    material: MATERIAL,
  };
}

/** The world positions of a loaded mesh's vertices at `time`: its local, blended positions under its world matrix. */
function worldPositions(loaded: Awaited<ReturnType<typeof loadGlb>>, time: number): Float32Array {
  const local = blendedPositions(loaded, time);
  loaded.scene.updateMatrixWorld(true);
  const p = new Vector3();
  for (let i = 0; i < local.length; i += 3) p.fromArray(local, i).applyMatrix4(loaded.cape.matrixWorld).toArray(local, i);
  return local;
}

describe("the user's cape in a glb", () => {
  for (const format of ['glb', 'compact'] as const) {
    it(`${format}: keeps the node's name and transform, the file's UVs and vertex order, and plays the core's world positions`, async () => {
      const core = syntheticSource();
      const n = core.vertexCount;
      // three's GLTFLoader decodes textures with browser APIs Node lacks: the material's texture is
      // checked by the next test.
      const source = { ...gltfSource(n), material: { ...MATERIAL, textures: {} } };
      const frames = 24;
      const result = await exportAnimation(syntheticSource(), {
        format,
        frameCount: frames,
        fps: 24,
        loop: false,
        source,
        relativeError: 0.002,
      });
      const bytes = result.files[0].bytes;
      const report = await validateGlb(bytes);
      expect(report.issues.numErrors).toBe(0);

      const loaded = await loadGlb(bytes);
      const mesh = loaded.cape;
      expect(mesh.name).toBe('HeroCape');
      loaded.scene.updateMatrixWorld(true);
      // glTF stores the matrix as TRS in float32: equal to the user's within float32 rounding.
      const got = mesh.matrixWorld.toArray();
      WORLD.toArray().forEach((x, i) => expect(got[i]).toBeCloseTo(x, 6));
      const geometry = mesh.geometry;
      // The file's vertex count and texture coordinates, in its order, bit for bit.
      expect(geometry.getAttribute('position').count).toBe(n);
      const uv = geometry.getAttribute('uv');
      expect(Float32Array.from({ length: 2 * n }, (_, i) => (i % 2 ? uv.getY(i >> 1) : uv.getX(i >> 1)))).toEqual(source.textureUvs);
      const material = mesh.material as MeshStandardMaterial;
      expect(material.name).toBe('Velvet');
      expect(material.roughness).toBeCloseTo(0.7, 6);

      // What three.js shows, under the node's transform, is the core's world positions at every
      // sampled frame: within the 16-bit quantisation of the local deltas (1/65534 of a local unit,
      // a centimetre here: 1.5e-7 m per coordinate), or within the compact glb's own measured error.
      const bake = bakeFrames(core, { frameCount: frames });
      // The reported error is in metres (node units × the node's 0.01).
      const bound = format === 'glb' ? 1e-5 : result.error.max + 1e-6;
      // (Not the last key: at the clip's end three's looping mixer wraps to its start.)
      for (const j of [0, 5, 17, 22]) {
        const world = worldPositions(loaded, j / 24);
        expect(maxDistance(world, bake.positions.subarray(j * 3 * n, (j + 1) * 3 * n))).toBeLessThan(bound);
      }
    });
  }

  it("keeps the file's material with its texture and sampler", async () => {
    const n = syntheticSource().vertexCount;
    const result = await exportAnimation(syntheticSource(), { format: 'glb', frameCount: 2, source: gltfSource(n) });
    const bytes = result.files[0].bytes;
    const report = await validateGlb(bytes);
    expect(report.issues.numErrors).toBe(0);
    const resources = (report.info?.resources ?? []) as { pointer: string }[];
    const image = resources.find((r) => r.pointer.startsWith('/images/'));
    expect(image).toMatchObject({ mimeType: 'image/png', image: { width: 2, height: 2 } });
    const json = glbJson(bytes);
    expect(json.materials).toHaveLength(1);
    expect(json.materials[0]).toMatchObject({
      name: 'Velvet',
      doubleSided: true,
      pbrMetallicRoughness: { baseColorFactor: [0.2, 0.3, 0.9, 1], baseColorTexture: { index: 0 } },
    });
    expect(json.samplers[json.textures[0].sampler]).toMatchObject({ magFilter: 9728, wrapT: 33648 });
  });
});

/** The parts of a glb's JSON these tests read. */
interface GlbJson {
  materials: Record<string, unknown>[];
  textures: { sampler: number }[];
  samplers: Record<string, number>[];
}

function glbJson(bytes: Uint8Array): GlbJson {
  // The glb's JSON chunk starts at byte 20 (12-byte header, 8-byte chunk header).
  const length = new DataView(bytes.buffer, bytes.byteOffset).getUint32(12, true);
  return JSON.parse(new TextDecoder().decode(bytes.subarray(20, 20 + length))) as GlbJson;
}

describe("the user's OBJ cape in a point cache", () => {
  it("writes the file's vertex list in its order, and leaves vertices no triangle uses where the file has them", async () => {
    const core = syntheticSource(6, 5);
    const n = core.vertexCount;
    // The file lists its vertices in reverse, with one extra vertex no face uses at the end.
    const fileCount = n + 1;
    const filePositions = new Float32Array(3 * fileCount);
    filePositions.set([7, 8, 9], 3 * n);
    const source: CapeSource = {
      name: 'ObjCape',
      worldMatrix: new Matrix4().toArray(),
      textureUvs: Float32Array.from({ length: 2 * n }, (_, i) => ((i * 37) % 100) / 100),
      sourceVertex: Uint32Array.from({ length: n }, (_, v) => n - 1 - v),
      sourceVertexCount: fileCount,
      filePositions,
      material: null,
    };
    const frames = 3;
    const result = await exportAnimation(syntheticSource(6, 5), { format: 'pc2', frameCount: frames, loop: false, source });
    const [pc2, obj] = result.files;
    const view = new DataView(pc2.bytes.buffer, pc2.bytes.byteOffset);
    expect(view.getInt32(16, true)).toBe(fileCount);
    const bake = bakeFrames(core, { frameCount: frames });
    for (let j = 0; j < frames; j++) {
      for (let v = 0; v < n; v++) {
        const i = source.sourceVertex[v];
        for (let c = 0; c < 3; c++) {
          expect(view.getFloat32(32 + ((j * fileCount + i) * 3 + c) * 4, true)).toBe(bake.positions[j * 3 * n + v * 3 + c]);
        }
      }
      expect([0, 1, 2].map((c) => view.getFloat32(32 + ((j * fileCount + n) * 3 + c) * 4, true))).toEqual([7, 8, 9]);
    }

    // The OBJ beside it has the file's vertex list: three's OBJLoader rebuilds the same triangles.
    const text = new TextDecoder().decode(obj.bytes);
    expect(text.split('\n').filter((l) => l.startsWith('v ')).length).toBe(fileCount);
    expect(text).toContain('o ObjCape');
    const group = new OBJLoader().parse(text);
    const loaded = group.children[0] as Mesh;
    const position = loaded.geometry.getAttribute('position');
    const rest = core.restPositions();
    const ix = core.indices();
    expect(position.count).toBe(ix.length);
    for (let k = 0; k < ix.length; k++) {
      for (let c = 0; c < 3; c++) expect(position.getComponent(k, c)).toBeCloseTo(rest[ix[k] * 3 + c], 6);
    }
  });
});
