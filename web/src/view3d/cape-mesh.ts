import { Box3, BufferAttribute, BufferGeometry, Color, DoubleSide, DynamicDrawUsage, Mesh, MeshStandardMaterial, Sphere } from 'three';
import type { Material } from 'three';
import type { FrameReadout, TemplateReadout } from '../core/core-readout';

/** Slack around the rest mesh's bounding sphere for the largest offsets (metres). */
const BOUNDS_MARGIN = 0.5;

/**
 * Offset at which the heat map saturates (metres). Fixed rather than per frame so a colour means
 * the same offset in every frame; 6 cm is the tallest default crest.
 */
export const OFFSET_COLOUR_RANGE = 0.06;
const INWARD = new Color('#3b73e0');
const NEUTRAL = new Color('#d4d4d8');
const OUTWARD = new Color('#e4572e');

/**
 * The cape in the 3D view. The geometry is built once per template; each frame the core's
 * positions and normals are copied into the same attribute arrays (no allocation) and flagged for
 * upload.
 */
export class CapeMesh {
  readonly mesh: Mesh<BufferGeometry, Material>;
  private positions!: BufferAttribute;
  private normals!: BufferAttribute;
  private colours!: BufferAttribute;
  private vertexCount = 0;
  private showOffsets = false;
  private readonly heatMaterial = new MeshStandardMaterial({ vertexColors: true, side: DoubleSide, roughness: 0.8 });

  constructor(private readonly clothMaterial: Material) {
    this.mesh = new Mesh(new BufferGeometry(), clothMaterial);
    this.mesh.name = 'cape';
    this.mesh.castShadow = true;
    this.mesh.receiveShadow = true;
  }

  /** (Re)builds the geometry from the core's template (after construction or a resolution change). */
  rebuild(billow: TemplateReadout & FrameReadout): void {
    const old = this.mesh.geometry;
    const geometry = new BufferGeometry();
    const rest = billow.restPositions();
    this.vertexCount = billow.vertexCount;
    this.positions = new BufferAttribute(new Float32Array(rest.length), 3).setUsage(DynamicDrawUsage);
    this.normals = new BufferAttribute(new Float32Array(rest.length), 3).setUsage(DynamicDrawUsage);
    geometry.setAttribute('position', this.positions);
    geometry.setAttribute('normal', this.normals);
    this.colours = new BufferAttribute(new Float32Array(rest.length), 3).setUsage(DynamicDrawUsage);
    geometry.setAttribute('color', this.colours);
    geometry.setAttribute('uv', new BufferAttribute(billow.uvs(), 2));
    geometry.setIndex(new BufferAttribute(billow.indices(), 1));
    // Culling and shadow-camera fitting use this sphere; the deformed cape stays inside it.
    const sphere = new Box3().setFromBufferAttribute(new BufferAttribute(rest, 3)).getBoundingSphere(new Sphere());
    sphere.radius += BOUNDS_MARGIN;
    geometry.boundingSphere = sphere;
    this.mesh.geometry = geometry;
    old.dispose();
    this.update(billow);
  }

  /** Colours the cape by its offset along the template normal (blue in, red out) instead of cloth. */
  setShowOffsets(show: boolean, billow: FrameReadout): void {
    this.showOffsets = show;
    this.mesh.material = show ? this.heatMaterial : this.clothMaterial;
    if (show) this.updateColours(billow);
  }

  /** True when the core's template no longer matches this geometry. */
  isStale(billow: FrameReadout): boolean {
    return billow.vertexCount !== this.vertexCount;
  }

  /** Copies the current frame out of wasm memory into the attributes. */
  update(billow: FrameReadout): void {
    (this.positions.array as Float32Array).set(billow.positions());
    (this.normals.array as Float32Array).set(billow.normals());
    this.positions.needsUpdate = true;
    this.normals.needsUpdate = true;
    if (this.showOffsets) this.updateColours(billow);
  }

  private updateColours(billow: FrameReadout): void {
    const offsets = billow.offsets();
    const colours = this.colours.array as Float32Array;
    for (let i = 0; i < offsets.length; i++) {
      const t = Math.max(-1, Math.min(1, offsets[i] / OFFSET_COLOUR_RANGE));
      const far = t < 0 ? INWARD : OUTWARD;
      const a = Math.abs(t);
      colours[3 * i] = NEUTRAL.r + (far.r - NEUTRAL.r) * a;
      colours[3 * i + 1] = NEUTRAL.g + (far.g - NEUTRAL.g) * a;
      colours[3 * i + 2] = NEUTRAL.b + (far.b - NEUTRAL.b) * a;
    }
    this.colours.needsUpdate = true;
  }

  dispose(): void {
    this.mesh.geometry.dispose();
    this.heatMaterial.dispose();
  }
}
