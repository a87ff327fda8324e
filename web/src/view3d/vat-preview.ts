import {
  Box3,
  Color,
  FloatType,
  Group,
  Mesh,
  MeshBasicMaterial,
  OrthographicCamera,
  Points,
  RGBAFormat,
  Scene as ThreeScene,
  Vector3,
  WebGLRenderTarget,
} from 'three';
import type { BufferGeometry, Material, Object3D, Scene, Texture, WebGLRenderer } from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import type { ExportFile } from '../export/types';
import { createVatMaterial, vatTextureFromExr } from '../export/vat-player';
import type { VatMaterial, VatPlayerLayout } from '../export/vat-player';

/** Gap between the live cape and the preview beside it, metres. */
const GAP = 0.25;

/** The sidecar fields the preview reads beyond the player's layout. */
interface PreviewSidecar extends VatPlayerLayout {
  startFrame: number;
  mesh: string;
  position: VatPlayerLayout['position'] & { exr: string };
  normal: NonNullable<VatPlayerLayout['normal']> & { exr: string };
}

/**
 * A VAT export played in the 3D view: the export's own files (the rest glb, the float32 EXRs and
 * the sidecar) read back as a user's three.js page would, through the player (vat-player.ts), on a
 * copy of the cape beside the live one. `showFrame` follows the app's frame: the bake's frame j is
 * app frame start + j; past the end it wraps (a loop) or holds the last frame.
 */
export class VatPreview {
  private readonly root = new Group();
  private readonly materials: VatMaterial<Material>[] = [];
  private readonly textures: Texture[];
  private readonly sidecar: PreviewSidecar;
  private readonly model: Object3D;
  private shown = Number.NaN;

  private constructor(sidecar: PreviewSidecar, model: Object3D, textures: Texture[], materials: VatMaterial<Material>[]) {
    this.sidecar = sidecar;
    this.textures = textures;
    this.materials = materials;
    this.model = model;
    this.root.name = 'vat-preview';
    this.root.add(model);
  }

  /** Reads an export's files; rejects with a readable message when one is missing or unreadable. */
  static async fromFiles(files: ExportFile[]): Promise<VatPreview> {
    const file = (name: string) => {
      const found = files.find((f) => f.name === name);
      if (!found) throw new Error(`the export has no ${name}`);
      return found.bytes.buffer.slice(found.bytes.byteOffset, found.bytes.byteOffset + found.bytes.byteLength) as ArrayBuffer;
    };
    const sidecarFile = files.find((f) => f.mimeType === 'application/json' && !f.name.endsWith('-remap_info.json'));
    if (!sidecarFile) throw new Error('the export has no sidecar JSON');
    const sidecar = JSON.parse(new TextDecoder().decode(sidecarFile.bytes)) as PreviewSidecar;
    const gltf = await new GLTFLoader().parseAsync(file(sidecar.mesh), '');
    const position = vatTextureFromExr(file(sidecar.position.exr));
    const normal = vatTextureFromExr(file(sidecar.normal.exr));
    const materials: VatMaterial<Material>[] = [];
    gltf.scene.traverse((o) => {
      if (!(o instanceof Mesh)) return;
      const material = createVatMaterial({
        baseMaterial: o.material as Material,
        positionTexture: position,
        normalTexture: normal,
        layout: sidecar,
      });
      (o.material as Material).dispose();
      o.material = material;
      // The offsets move the vertices outside the rest mesh's bounds.
      o.frustumCulled = false;
      o.castShadow = true;
      materials.push(material);
    });
    return new VatPreview(sidecar, gltf.scene, [position, normal], materials);
  }

  /** Adds the preview to `scene`, beside `beside` (the live cape) along +x. */
  addTo(scene: Scene, beside: Object3D): void {
    const live = new Box3().setFromObject(beside);
    const own = new Box3().setFromObject(this.root);
    const width = live.isEmpty() ? 1 : live.max.x - live.min.x;
    this.root.position.copy(new Vector3(width + GAP, 0, 0));
    if (!own.isEmpty() && !live.isEmpty()) this.root.position.x = live.max.x + GAP - own.min.x;
    scene.add(this.root);
  }

  /** Shows app frame `frame`; returns whether what is shown changed. */
  showFrame(frame: number): boolean {
    const F = this.sidecar.frames;
    let j = frame - this.sidecar.startFrame;
    j = this.sidecar.loop ? ((j % F) + F) % F : Math.min(Math.max(j, 0), F - 1);
    if (j === this.shown) return false;
    this.shown = j;
    for (const m of this.materials) m.setFrame(j);
    return true;
  }

  /**
   * The positions the player's vertex shader computes for the frame shown, read back from the GPU:
   * the cape's vertices drawn as points, vertex i into pixel i of a float32 target, each writing
   * its displaced position (in the mesh's own space) as its colour. The same material patch as the
   * preview's, on an unlit base. For the browser tests.
   */
  readPositions(renderer: WebGLRenderer): Float32Array {
    let mesh: Mesh | undefined;
    this.model.traverse((o) => {
      if (o instanceof Mesh && !mesh) mesh = o;
    });
    if (!mesh) throw new Error('the preview has no mesh');
    const geometry = mesh.geometry;
    const count = geometry.getAttribute('position').count;
    const width = Math.min(count, 1024);
    const height = Math.ceil(count / width);
    const shown = this.materials[0].vatUniforms;
    const probe = createVatMaterial({
      baseMaterial: new MeshBasicMaterial(),
      positionTexture: shown.vatPosition.value,
      layout: this.sidecar,
    });
    probe.vatUniforms.vatFrame0.value = shown.vatFrame0.value;
    probe.vatUniforms.vatFrame1.value = shown.vatFrame1.value;
    probe.vatUniforms.vatBlend.value = shown.vatBlend.value;
    const patch = probe.onBeforeCompile.bind(probe);
    probe.onBeforeCompile = (shader, r) => {
      patch(shader, r);
      shader.vertexShader = shader.vertexShader.replace('#include <common>', '#include <common>\nvarying vec3 vVatPosition;').replace(
        '#include <project_vertex>',
        `#include <project_vertex>
        vVatPosition = transformed;
        float vatIndex = float(gl_VertexID);
        gl_Position = vec4((mod(vatIndex, ${width}.0) + 0.5) / ${width}.0 * 2.0 - 1.0, (floor(vatIndex / ${width}.0) + 0.5) / ${height}.0 * 2.0 - 1.0, 0.0, 1.0);
        gl_PointSize = 1.0;`,
      );
      shader.fragmentShader = `varying vec3 vVatPosition;\n${shader.fragmentShader.replace(/}\s*$/, 'gl_FragColor = vec4(vVatPosition, 1.0);\n}')}`;
    };
    probe.customProgramCacheKey = () => 'billow-vat-probe';
    const target = new WebGLRenderTarget(width, height, { type: FloatType, format: RGBAFormat, depthBuffer: false });
    const scene = new ThreeScene();
    const points = new Points(geometry, probe);
    points.frustumCulled = false;
    scene.add(points);
    const previous = renderer.getRenderTarget();
    const clearColour = renderer.getClearColor(new Color());
    const clearAlpha = renderer.getClearAlpha();
    const pixels = new Float32Array(width * height * 4);
    try {
      renderer.setRenderTarget(target);
      renderer.setClearColor(0x000000, 0);
      renderer.clear();
      renderer.render(scene, new OrthographicCamera());
      renderer.readRenderTargetPixels(target, 0, 0, width, height, pixels);
    } finally {
      renderer.setRenderTarget(previous);
      renderer.setClearColor(clearColour, clearAlpha);
      target.dispose();
      probe.dispose();
    }
    const out = new Float32Array(count * 3);
    for (let i = 0; i < count; i++) out.set(pixels.subarray(i * 4, i * 4 + 3), i * 3);
    return out;
  }

  /** Removes the preview and frees its GPU resources. */
  dispose(): void {
    this.root.removeFromParent();
    this.root.traverse((o) => {
      if (o instanceof Mesh) (o.geometry as BufferGeometry).dispose();
    });
    for (const m of this.materials) m.dispose();
    for (const t of this.textures) t.dispose();
  }
}
