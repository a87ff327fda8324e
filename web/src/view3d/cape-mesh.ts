import { Box3, BufferAttribute, BufferGeometry, DynamicDrawUsage, Mesh, Sphere } from 'three';
import type { Material } from 'three';
import type { Billow } from '../core/billow';

/** Slack around the rest mesh's bounding sphere for the largest offsets (metres). */
const BOUNDS_MARGIN = 0.5;

/**
 * The cape in the 3D view. The geometry is built once per template; each frame the core's
 * positions and normals are copied into the same attribute arrays (no allocation) and flagged for
 * upload.
 */
export class CapeMesh {
  readonly mesh: Mesh<BufferGeometry, Material>;
  private positions!: BufferAttribute;
  private normals!: BufferAttribute;
  private vertexCount = 0;

  constructor(material: Material) {
    this.mesh = new Mesh(new BufferGeometry(), material);
    this.mesh.name = 'cape';
    this.mesh.castShadow = true;
    this.mesh.receiveShadow = true;
  }

  /** (Re)builds the geometry from the core's template (after construction or a resolution change). */
  rebuild(billow: Billow): void {
    const old = this.mesh.geometry;
    const geometry = new BufferGeometry();
    const rest = billow.restPositions();
    this.vertexCount = billow.vertexCount;
    this.positions = new BufferAttribute(new Float32Array(rest.length), 3).setUsage(DynamicDrawUsage);
    this.normals = new BufferAttribute(new Float32Array(rest.length), 3).setUsage(DynamicDrawUsage);
    geometry.setAttribute('position', this.positions);
    geometry.setAttribute('normal', this.normals);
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

  /** True when the core's template no longer matches this geometry. */
  isStale(billow: Billow): boolean {
    return billow.vertexCount !== this.vertexCount;
  }

  /** Copies the current frame out of wasm memory into the attributes. */
  update(billow: Billow): void {
    (this.positions.array as Float32Array).set(billow.positions());
    (this.normals.array as Float32Array).set(billow.normals());
    this.positions.needsUpdate = true;
    this.normals.needsUpdate = true;
  }

  dispose(): void {
    this.mesh.geometry.dispose();
  }
}
