// A three.js player for Billow's vertex animation textures (docs/export.md, "VAT"). A standalone ES
// module: it imports three.js only, so it can be copied into any three.js project.
//
//   const layout = await (await fetch('billow.json')).json();
//   const gltf = await new GLTFLoader().loadAsync('billow.glb');        // TEXCOORD_1 arrives as uv1
//   const position = vatTextureFromExr(await (await fetch('billow-position.exr')).arrayBuffer());
//   const normal = vatTextureFromExr(await (await fetch('billow-normal.exr')).arrayBuffer());
//   const cape = gltf.scene.getObjectByProperty('type', 'Mesh');
//   const material = createVatMaterial({ baseMaterial: cape.material, positionTexture: position, normalTexture: normal, layout });
//   cape.material = material;
//   // each frame: material.setTime(clock.getElapsedTime());
//
// Browsers decode PNG images to 8 bits per channel, so on the web read the EXR files (float32);
// the 16-bit PNGs are for engines (Unity, Unreal) and DCC tools.
import { DataTexture, FloatType, NearestFilter, NoColorSpace, RGBAFormat, Vector3 } from 'three';
import type { Material, Texture, WebGLProgramParametersWithUniforms } from 'three';
import { EXRLoader } from 'three/examples/jsm/loaders/EXRLoader.js';

/** What the player reads of the sidecar JSON (`billow.json`): its layout and remap. */
export interface VatPlayerLayout {
  width: number;
  height: number;
  frames: number;
  fps: number;
  /** Frame `frames` is frame 0 again: playback wraps from the last row to the first. */
  loop: boolean;
  position: { min: ArrayLike<number>; max: ArrayLike<number> };
  normal?: { min: ArrayLike<number>; max: ArrayLike<number> };
}

/** The two frames shown at a time and how far between them: one per draw, the same for every vertex. */
export interface VatFrameBlend {
  frame0: number;
  frame1: number;
  /** 0 shows frame0, 1 frame1. */
  blend: number;
}

/**
 * Frames at `seconds`: frame position p = seconds × fps; looping, p wraps over `frames` (so between
 * the last frame and the end of the loop it blends into frame 0); otherwise it holds the first and
 * last frames outside the clip.
 */
export function vatFrameAt(seconds: number, layout: Pick<VatPlayerLayout, 'frames' | 'fps' | 'loop'>): VatFrameBlend {
  const F = layout.frames;
  let p = seconds * layout.fps;
  if (!Number.isFinite(p)) p = 0;
  if (layout.loop) p = ((p % F) + F) % F;
  else p = Math.min(Math.max(p, 0), F - 1);
  const frame0 = Math.min(Math.floor(p), F - 1);
  const frame1 = layout.loop ? (frame0 + 1) % F : Math.min(frame0 + 1, F - 1);
  return { frame0, frame1, blend: p - frame0 };
}

/**
 * The texture coordinate of a vertex's texel at a frame, as the shader computes it: the vertex's
 * TEXCOORD_1 (the texel centre of its frame 0) moved down `frame` rows. `rowsFromBottom` for
 * textures whose first row is the image's bottom one (three.js's EXRLoader), where t = 1 − v.
 */
export function vatTexelCoord(uv1: readonly [number, number], frame: number, height: number, rowsFromBottom = false): [number, number] {
  const v = uv1[1] + frame / height;
  return [uv1[0], rowsFromBottom ? 1 - v : v];
}

/** A stored value s (0…1) back to what it stands for: min + s × (max − min), per axis. */
export function vatDecode(s: ArrayLike<number>, min: ArrayLike<number>, max: ArrayLike<number>): [number, number, number] {
  return [min[0] + s[0] * (max[0] - min[0]), min[1] + s[1] * (max[1] - min[1]), min[2] + s[2] * (max[2] - min[2])];
}

/** The player's uniforms; `setTime` keeps the frame ones current. */
export interface VatUniforms {
  vatPosition: { value: Texture };
  vatNormal: { value: Texture | null };
  vatPositionMin: { value: Vector3 };
  vatPositionMax: { value: Vector3 };
  vatNormalMin: { value: Vector3 };
  vatNormalMax: { value: Vector3 };
  vatHeight: { value: number };
  vatRowsFromBottom: { value: boolean };
  vatFrame0: { value: number };
  vatFrame1: { value: number };
  vatBlend: { value: number };
}

/** A material that plays a VAT. */
export type VatMaterial<M extends Material> = M & {
  readonly vatUniforms: VatUniforms;
  /** Shows the animation at `seconds` (frame = seconds × fps, blended between neighbours). */
  setTime(seconds: number): void;
  /** Shows a fractional frame directly. */
  setFrame(frame: number): void;
};

/** Options of {@link createVatMaterial}. */
export interface CreateVatMaterialOptions<M extends Material> {
  /** The mesh's own material; a clone of it plays the VAT (any lit or unlit three.js mesh material). */
  baseMaterial: M;
  positionTexture: Texture;
  /** Optional: without it the rest normals shade the animation. */
  normalTexture?: Texture | null;
  layout: VatPlayerLayout;
  /**
   * Whether the textures' first row is the image's bottom one. false (default) for textures from
   * {@link vatTextureFromExr} and images loaded with flipY = false: their first row is the image's
   * top, as glTF's v is. true for three.js's EXRLoader used directly, which stores the file's top row last.
   */
  rowsFromBottom?: boolean;
}

/**
 * The vertex shader's part, run per vertex. It mirrors {@link vatTexelCoord} and {@link vatDecode}
 * (the frames and the blend come from {@link vatFrameAt} on the CPU, once per draw).
 */
const VAT_GLSL = /* glsl */ `
#ifndef USE_UV1
attribute vec2 uv1;
#endif
uniform sampler2D vatPosition;
uniform sampler2D vatNormal;
uniform vec3 vatPositionMin;
uniform vec3 vatPositionMax;
uniform vec3 vatNormalMin;
uniform vec3 vatNormalMax;
uniform float vatHeight;
uniform bool vatRowsFromBottom;
uniform float vatFrame0;
uniform float vatFrame1;
uniform float vatBlend;
vec2 vatTexelCoord(float frame) {
  float v = uv1.y + frame / vatHeight;
  return vec2(uv1.x, vatRowsFromBottom ? 1.0 - v : v);
}
vec3 vatSample(sampler2D map, vec3 lo, vec3 hi) {
  vec3 a = lo + texture2D(map, vatTexelCoord(vatFrame0)).rgb * (hi - lo);
  vec3 b = lo + texture2D(map, vatTexelCoord(vatFrame1)).rgb * (hi - lo);
  return mix(a, b, vatBlend);
}
`;

/**
 * A clone of `baseMaterial` whose vertex shader (patched in `onBeforeCompile`) adds each vertex's
 * offset from the position texture to the rest position, and takes its normal from the normal
 * texture, blending frames t and t + 1 by the fraction (wrapping when the layout loops). The mesh
 * must have the VAT's TEXCOORD_1 (three.js's `uv1`), as the exported glb does. Prepares the
 * textures for exact reads ({@link prepareVatTexture}).
 */
export function createVatMaterial<M extends Material>(options: CreateVatMaterialOptions<M>): VatMaterial<M> {
  const { layout } = options;
  const material = options.baseMaterial.clone();
  prepareVatTexture(options.positionTexture);
  if (options.normalTexture) prepareVatTexture(options.normalTexture);
  const normal = layout.normal ?? { min: [-1, -1, -1], max: [1, 1, 1] };
  const uniforms: VatUniforms = {
    vatPosition: { value: options.positionTexture },
    vatNormal: { value: options.normalTexture ?? null },
    vatPositionMin: { value: new Vector3().fromArray(Array.from(layout.position.min)) },
    vatPositionMax: { value: new Vector3().fromArray(Array.from(layout.position.max)) },
    vatNormalMin: { value: new Vector3().fromArray(Array.from(normal.min)) },
    vatNormalMax: { value: new Vector3().fromArray(Array.from(normal.max)) },
    vatHeight: { value: layout.height },
    vatRowsFromBottom: { value: options.rowsFromBottom ?? false },
    vatFrame0: { value: 0 },
    vatFrame1: { value: 0 },
    vatBlend: { value: 0 },
  };
  const withNormals = Boolean(options.normalTexture);
  const previous = material.onBeforeCompile.bind(material);
  material.onBeforeCompile = (shader: WebGLProgramParametersWithUniforms, renderer) => {
    previous(shader, renderer);
    Object.assign(shader.uniforms, uniforms);
    shader.vertexShader = shader.vertexShader
      .replace('#include <common>', `#include <common>\n${VAT_GLSL}`)
      .replace(
        '#include <beginnormal_vertex>',
        withNormals
          ? '#include <beginnormal_vertex>\nobjectNormal = normalize(vatSample(vatNormal, vatNormalMin, vatNormalMax));'
          : '#include <beginnormal_vertex>',
      )
      .replace(
        '#include <begin_vertex>',
        '#include <begin_vertex>\ntransformed += vatSample(vatPosition, vatPositionMin, vatPositionMax);',
      );
  };
  const key = material.customProgramCacheKey.bind(material);
  material.customProgramCacheKey = () => `${key()}|billow-vat${withNormals ? '+n' : ''}`;
  const setFrameBlend = (b: VatFrameBlend) => {
    uniforms.vatFrame0.value = b.frame0;
    uniforms.vatFrame1.value = b.frame1;
    uniforms.vatBlend.value = b.blend;
  };
  return Object.assign(material, {
    vatUniforms: uniforms,
    setTime: (seconds: number) => setFrameBlend(vatFrameAt(seconds, layout)),
    setFrame: (frame: number) => setFrameBlend(vatFrameAt(frame / layout.fps, layout)),
  });
}

/**
 * Sets a texture up for exact texel reads: nearest filtering, no mipmaps, no colour-space
 * conversion (the values are data), no flip on upload.
 */
export function prepareVatTexture(texture: Texture): Texture {
  texture.magFilter = NearestFilter;
  texture.minFilter = NearestFilter;
  texture.generateMipmaps = false;
  texture.colorSpace = NoColorSpace;
  texture.flipY = false;
  texture.needsUpdate = true;
  return texture;
}

/**
 * A VAT texture from an EXR file's bytes, as float32 RGBA with its rows in the file's order (the
 * image's top row first, like glTF's v), ready for {@link createVatMaterial} with the default
 * `rowsFromBottom: false`. Parsed by three.js's EXRLoader, which stores the top row last; this
 * puts the rows back.
 */
export function vatTextureFromExr(buffer: ArrayBuffer): DataTexture {
  const loader = new EXRLoader().setDataType(FloatType);
  const parsed = loader.parse(buffer) as unknown as { data: Float32Array; width: number; height: number };
  const { width, height, data } = parsed;
  const rows = new Float32Array(data.length);
  const rowFloats = width * 4;
  for (let y = 0; y < height; y++) rows.set(data.subarray((height - 1 - y) * rowFloats, (height - y) * rowFloats), y * rowFloats);
  const texture = new DataTexture(rows, width, height, RGBAFormat, FloatType);
  return prepareVatTexture(texture) as DataTexture;
}
