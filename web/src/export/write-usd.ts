import { assignDefaults } from './assign-defaults.js';
import { capsuleMesh } from './capsule-mesh.js';
import { UsdaWriter, usdIdentifier, usdString } from './usda-writer.js';
import { ExportCancelledError, ExportInputError } from './types.js';
import type { Bake, ProgressCallback } from './types.js';

/** Options of {@link writeUsd}. */
interface WriteUsdOptions {
  /** Add the mannequin (the body capsules) as a second, static Mesh prim. */
  avatar: boolean;
  /** Time-sample the normals too (without them, importers compute their own from the points). */
  normals: boolean;
  onProgress?: ProgressCallback;
  signal?: AbortSignal;
}

const WRITE_USD_DEFAULTS: WriteUsdOptions = { avatar: false, normals: true };

/** The cape's colour when the file brings no material of its own (the glb's cape material). */
const CAPE_COLOUR: [number, number, number] = [0.55, 0.06, 0.09];
const AVATAR_COLOUR: [number, number, number] = [0.62, 0.64, 0.68];

/** What {@link writeUsd} wrote. */
export interface UsdOutput {
  bytes: Uint8Array;
  /** The cape's prim path, e.g. `/Billow/Cape`. */
  capePath: string;
  /** Time samples per animated attribute: the frames, plus the closing one of a loop. */
  samples: number;
}

/**
 * A USD stage as text (usda): a root Xform `Billow` (the default prim) holding the cape as a Mesh
 * whose `points`, `normals` and `extent` are time-sampled, one sample per frame at time code j =
 * frame j (timeCodesPerSecond = framesPerSecond = the fps), with the material coordinates as
 * `primvars:st` (one per vertex, as the core's vertices are split at UV seams) and the triangles as
 * faces. Billow's triangles are counter-clockwise seen from their normals' side, which is USD's
 * `rightHanded` orientation. Floats are written in their shortest text that reads back as the same
 * float32, so the file holds the core's positions exactly. With `bake.loop` one more sample at time
 * code F repeats frame 0 (endTimeCode = F), as the glb's closing key does, and `billow.loop` in the
 * prim's and the layer's customData marks it. The layer's customData also holds the recipe.
 *
 * The user's cape comes back in its file's terms: its node's name as the prim's name (made a valid
 * identifier), positions in the node's space with the node's world matrix as `xformOp:transform`,
 * the file's texture coordinates (glTF's v down turned into USD's t up) and triangles, the core's
 * vertices (for a glTF cape, the file's, one for one), and its material's base colour as
 * `displayColor`.
 */
export function writeUsd(bake: Bake, options: Partial<WriteUsdOptions> = {}): UsdOutput {
  const o = assignDefaults(WRITE_USD_DEFAULTS, options);
  const n = bake.vertexCount;
  const n3 = n * 3;
  const F = bake.frameCount;
  if (!Number.isInteger(F) || F < 1 || bake.positions.length < F * n3) {
    throw new ExportInputError(`a USD export needs at least one baked frame of ${n} vertices (got ${F} frames)`);
  }
  const samples = F + (bake.loop ? 1 : 0);
  const triangles = bake.indices.length / 3;
  const source = bake.source;
  // About 13 bytes per coordinate as written (sign, 8–9 digits, point, separators; estimate-export-size.ts).
  const w = new UsdaWriter(samples * n3 * (o.normals ? 2 : 1) * 13 + n * 26 + triangles * 21 + 4096);

  const capeName = usdIdentifier(source?.name ?? '', 'Cape');
  const avatarName = capeName === 'Avatar' ? 'Avatar_1' : 'Avatar';
  const capePath = `/Billow/${capeName}`;
  // The glb's extras: the timing on the animated prim, the timing and the recipe on the layer.
  const timing = (indent: string) =>
    [`double fps = ${num(bake.fps)}`, `int frameCount = ${F}`, `bool loop = ${bake.loop ? 1 : 0}`, `int startFrame = ${bake.startFrame}`]
      .map((line) => `${indent}${line}\n`)
      .join('');

  w.ascii('#usda 1.0\n(\n    customLayerData = {\n        dictionary billow = {\n');
  w.ascii(`            string format = "usd"\n${timing('            ')}            string params = `);
  w.utf8(usdString(JSON.stringify(bake.params ?? null)));
  w.ascii('\n        }\n    }\n    defaultPrim = "Billow"\n');
  w.ascii(
    `    doc = ${usdString(`Billow cape animation: ${F} frames at ${num(bake.fps)} fps${bake.loop ? ', looping (the last time code repeats the first)' : ''}`)}\n`,
  );
  w.ascii(`    endTimeCode = ${samples - 1}\n    framesPerSecond = ${num(bake.fps)}\n    metersPerUnit = 1\n`);
  w.ascii(`    startTimeCode = 0\n    timeCodesPerSecond = ${num(bake.fps)}\n    upAxis = "Y"\n)\n\n`);
  w.ascii('def Xform "Billow" (\n    kind = "component"\n)\n{\n');

  w.ascii(`    def Mesh "${capeName}" (\n        customData = {\n            dictionary billow = {\n`);
  w.ascii(timing('                '));
  if (source) {
    w.ascii('                string sourceName = ');
    w.utf8(usdString(source.name));
    w.ascii('\n');
  }
  w.ascii('            }\n        }\n    )\n    {\n');
  w.ascii('        uniform bool doubleSided = 1\n');

  // extent: the float32 box of each sample's points (exact: min and max of the written values).
  w.ascii('        float3[] extent.timeSamples = {\n');
  for (let s = 0; s < samples; s++) {
    const frame = bake.positions.subarray((s % F) * n3, ((s % F) + 1) * n3);
    const lo = [Infinity, Infinity, Infinity];
    const hi = [-Infinity, -Infinity, -Infinity];
    for (let i = 0; i < n3; i += 3) {
      for (let c = 0; c < 3; c++) {
        const x = frame[i + c];
        if (x < lo[c]) lo[c] = x;
        if (x > hi[c]) hi[c] = x;
      }
    }
    w.ascii('            ').int(s).ascii(': [');
    tuple(w, lo[0], lo[1], lo[2]).ascii(', ');
    tuple(w, hi[0], hi[1], hi[2]).ascii('],\n');
  }
  w.ascii('        }\n');

  faces(w, bake.indices);

  if (o.normals) {
    w.ascii('        normal3f[] normals (\n            interpolation = "vertex"\n        )\n');
    timeSampledVec3(w, 'normal3f[] normals', bake.normals, n3, samples, F, o, 0, 2);
  }
  w.ascii('        uniform token orientation = "rightHanded"\n');
  timeSampledVec3(w, 'point3f[] points', bake.positions, n3, samples, F, o, o.normals ? 1 : 0, o.normals ? 2 : 1);

  const colour = source?.material ? (source.material.baseColorFactor.slice(0, 3) as [number, number, number]) : CAPE_COLOUR;
  displayColor(w, colour);
  w.ascii('        texCoord2f[] primvars:st = [');
  // A glTF's v runs down the texture, USD's t up (the bake holds the user's cape's as a glTF would);
  // Billow's own material coordinates (metres) are written as they are, as the OBJ does.
  const uv = bake.uvs;
  for (let v = 0; v < n; v++) {
    if (v > 0) w.ascii(', ');
    w.ascii('(')
      .f32(uv[v * 2])
      .ascii(', ')
      .f32(source ? 1 - uv[v * 2 + 1] : uv[v * 2 + 1])
      .ascii(')');
  }
  w.ascii('] (\n            interpolation = "vertex"\n        )\n');
  w.ascii('        uniform token subdivisionScheme = "none"\n');
  if (source) {
    // USD multiplies row vectors by the matrix (translation in the last row): the transpose of
    // glTF's column-vector matrix, i.e. glTF's column-major array read row by row.
    const m = source.worldMatrix;
    w.ascii('        matrix4d xformOp:transform = (');
    for (let r = 0; r < 4; r++) {
      w.ascii(r > 0 ? ', (' : '(');
      for (let c = 0; c < 4; c++) (c > 0 ? w.ascii(', ') : w).f64(m[r * 4 + c]);
      w.ascii(')');
    }
    w.ascii(')\n        uniform token[] xformOpOrder = ["xformOp:transform"]\n');
  }
  w.ascii('    }\n');

  if (o.avatar && bake.bodyCapsules.length >= 7) avatarMesh(w, bake, avatarName, samples, o);
  w.ascii('}\n');
  return { bytes: w.finish(), capePath, samples };
}

/**
 * The mannequin's capsules as one Mesh: static while the character stands; on a moving rig its
 * points, normals and extent time-sampled like the cape's, from the posed body at every frame (the
 * same capsules in the same order, so the same topology each frame).
 */
function avatarMesh(w: UsdaWriter, bake: Bake, name: string, samples: number, o: WriteUsdOptions): void {
  const F = bake.frameCount;
  const rig = bake.rig;
  const capsules = bake.bodyCapsules.length;
  const body = capsuleMesh(rig ? rig.posedCapsules.subarray(0, capsules) : bake.bodyCapsules);
  const m3 = body.positions.length;
  w.ascii(`\n    def Mesh "${name}"\n    {\n        uniform bool doubleSided = 0\n`);
  if (!rig) {
    w.ascii('        float3[] extent = ');
    extent(w, body.positions, 0, m3);
    w.ascii('\n');
    faces(w, body.indices);
    w.ascii('        normal3f[] normals = ');
    vec3Array(w, body.normals, 0, m3);
    w.ascii(' (\n            interpolation = "vertex"\n        )\n');
    w.ascii('        uniform token orientation = "rightHanded"\n        point3f[] points = ');
    vec3Array(w, body.positions, 0, m3);
    w.ascii('\n');
  } else {
    const points = new Float32Array(F * m3);
    const normals = new Float32Array(F * m3);
    for (let j = 0; j < F; j++) {
      const posed = j === 0 ? body : capsuleMesh(rig.posedCapsules.subarray(j * capsules, (j + 1) * capsules));
      if (posed.indices.some((x, i) => x !== body.indices[i])) {
        throw new ExportInputError(`the posed body at frame ${j} does not keep the capsules' topology`);
      }
      points.set(posed.positions, j * m3);
      normals.set(posed.normals, j * m3);
    }
    w.ascii('        float3[] extent.timeSamples = {\n');
    for (let s = 0; s < samples; s++) {
      w.ascii('            ').int(s).ascii(': ');
      extent(w, points, (s % F) * m3, ((s % F) + 1) * m3);
      w.ascii(',\n');
    }
    w.ascii('        }\n');
    faces(w, body.indices);
    const quiet = { ...o, onProgress: undefined };
    w.ascii('        normal3f[] normals (\n            interpolation = "vertex"\n        )\n');
    timeSampledVec3(w, 'normal3f[] normals', normals, m3, samples, F, quiet, 0, 1);
    w.ascii('        uniform token orientation = "rightHanded"\n');
    timeSampledVec3(w, 'point3f[] points', points, m3, samples, F, quiet, 0, 1);
  }
  displayColor(w, AVATAR_COLOUR);
  w.ascii('        uniform token subdivisionScheme = "none"\n    }\n');
}

/** The float32 box of points from..to of `values`, as `[(lo), (hi)]`. */
function extent(w: UsdaWriter, values: Float32Array, from: number, to: number): void {
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-Infinity, -Infinity, -Infinity];
  for (let i = from; i < to; i++) {
    const c = (i - from) % 3;
    lo[c] = Math.min(lo[c], Math.fround(values[i]));
    hi[c] = Math.max(hi[c], Math.fround(values[i]));
  }
  w.ascii('[');
  tuple(w, lo[0], lo[1], lo[2]).ascii(', ');
  tuple(w, hi[0], hi[1], hi[2]).ascii(']');
}

/** Triangles as faces of three corners. */
function faces(w: UsdaWriter, indices: Uint32Array): void {
  w.ascii('        int[] faceVertexCounts = [');
  for (let t = 0; t < indices.length / 3; t++) w.ascii(t > 0 ? ', 3' : '3');
  w.ascii(']\n        int[] faceVertexIndices = [');
  for (let i = 0; i < indices.length; i++) (i > 0 ? w.ascii(', ') : w).int(indices[i]);
  w.ascii(']\n');
}

/**
 * One attribute's time samples, sample s = frame s mod F (a loop's closing sample is frame 0).
 * Progress runs over `parts` attributes, this one being number `part`.
 */
function timeSampledVec3(
  w: UsdaWriter,
  declaration: string,
  frames: Float32Array,
  n3: number,
  samples: number,
  F: number,
  o: WriteUsdOptions,
  part: number,
  parts: number,
): void {
  w.ascii(`        ${declaration}.timeSamples = {\n`);
  for (let s = 0; s < samples; s++) {
    if (o.signal?.aborted) throw new ExportCancelledError();
    const j = s % F;
    w.ascii('            ').int(s).ascii(': ');
    vec3Array(w, frames, j * n3, (j + 1) * n3);
    w.ascii(',\n');
    o.onProgress?.({ phase: 'encode', done: part * samples + s + 1, total: parts * samples });
  }
  w.ascii('        }\n');
}

function vec3Array(w: UsdaWriter, values: Float32Array, from: number, to: number): void {
  w.ascii('[');
  for (let i = from; i < to; i += 3) {
    if (i > from) w.ascii(', ');
    tuple(w, values[i], values[i + 1], values[i + 2]);
  }
  w.ascii(']');
}

function tuple(w: UsdaWriter, x: number, y: number, z: number): UsdaWriter {
  return w.ascii('(').f32(x).ascii(', ').f32(y).ascii(', ').f32(z).ascii(')');
}

function displayColor(w: UsdaWriter, [r, g, b]: [number, number, number]): void {
  w.ascii('        color3f[] primvars:displayColor = [');
  tuple(w, r, g, b).ascii('] (\n            interpolation = "constant"\n        )\n');
}

/** A frame rate or other double in the header: JavaScript's shortest round-trip text. */
function num(x: number): string {
  return String(x);
}
