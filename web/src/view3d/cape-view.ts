import {
  ACESFilmicToneMapping,
  BufferAttribute,
  BufferGeometry,
  CircleGeometry,
  Color,
  DirectionalLight,
  Fog,
  HemisphereLight,
  Mesh,
  MeshStandardMaterial,
  PCFShadowMap,
  PerspectiveCamera,
  Raycaster,
  RingGeometry,
  Scene,
  SRGBColorSpace,
  Vector2,
  WebGLRenderer,
} from 'three';
import type { Group, Material, Object3D } from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import type { FrameReadout, TemplateReadout } from '../core/core-readout';
import { buildAvatar, lowestPoint, poseAvatar } from './avatar';
import { skinAvatar } from './avatar-skin';
import type { AvatarSkinInput } from './avatar-skin';
import { CapeMesh } from './cape-mesh';
import { createClothMaterial } from './cloth-material';

const BACKGROUND = '#16181d';

/** A press that moves less than this (px) before it is released is a click, not an orbit. */
const CLICK_PX = 3;
/** How long a click waits for a second one before it selects (a double click resets the view). */
const DOUBLE_CLICK_MS = 300;

/**
 * The 3D view: the mannequin from the core's body proxy on a ground, the cape, lights with soft
 * shadows and orbit controls. Renders only when something changed (a new frame, the camera moved,
 * a resize), so a paused app costs nothing.
 */
export class CapeView {
  readonly renderer: WebGLRenderer;
  readonly scene = new Scene();
  readonly camera = new PerspectiveCamera(35, 1, 0.05, 60);
  readonly controls: OrbitControls;
  readonly cape: CapeMesh;
  private avatar: Group | undefined;
  /** An imported avatar, shown instead of the mannequin while set. */
  private avatarMesh: Mesh | undefined;
  /** The imported avatar's skin, when the core plays its rig: its mesh is posed with each frame's pose. */
  private avatarSkin: AvatarSkinInput | undefined;
  /** Whether the imported avatar shows a pose (false: at rest). */
  private avatarPosed = false;
  private capsulesKey = '';
  private capsules = new Float32Array(0);
  /** Whether the mannequin shows a pose (false: standing, as built). */
  private posed = false;
  private groundY = 0;
  private dirty = true;
  private keyLight: DirectionalLight | undefined;
  private showAvatar = true;
  private readonly resizeObserver: ResizeObserver;
  private readonly raycaster = new Raycaster();
  private capeClick: ((uv: [number, number]) => (() => void) | undefined) | undefined;

  constructor(
    readonly canvas: HTMLCanvasElement,
    private readonly container: HTMLElement,
  ) {
    this.renderer = new WebGLRenderer({ canvas, antialias: true, powerPreference: 'high-performance' });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    this.renderer.outputColorSpace = SRGBColorSpace;
    this.renderer.toneMapping = ACESFilmicToneMapping;
    this.renderer.toneMappingExposure = 1.05;
    this.renderer.shadowMap.enabled = true;
    this.renderer.shadowMap.type = PCFShadowMap;

    this.scene.background = new Color(BACKGROUND);
    this.scene.fog = new Fog(BACKGROUND, 6, 14);

    this.controls = new OrbitControls(this.camera, canvas);
    this.resetCamera();
    this.controls.enableDamping = true;
    this.controls.dampingFactor = 0.12;
    this.controls.minDistance = 0.6;
    this.controls.maxDistance = 9;
    this.controls.maxPolarAngle = Math.PI * 0.495; // never below the ground
    this.controls.addEventListener('change', () => this.invalidate());
    canvas.addEventListener('dblclick', () => this.resetCamera());
    this.listenForClicks(canvas);

    this.addLights();
    this.cape = new CapeMesh(createClothMaterial());
    this.scene.add(this.cape.mesh);

    this.resizeObserver = new ResizeObserver(() => this.resize());
    this.resizeObserver.observe(container);
    this.resize();
  }

  /**
   * What a click on the cape does: `handler` gets the material-space point clicked (the cape's uv
   * there, on the frame shown at the click) and returns what the click does, which is done once
   * no second click makes it a double click (which resets the view). A press that moves is an
   * orbit, not a click.
   */
  onCapeClick(handler: (uv: [number, number]) => (() => void) | undefined): void {
    this.capeClick = handler;
  }

  private listenForClicks(canvas: HTMLCanvasElement): void {
    let down: { x: number; y: number; id: number } | undefined;
    // A click waits out a double click's interval: a double click resets the view and selects nothing.
    let pending: ReturnType<typeof setTimeout> | undefined;
    let lastClick = -Infinity;
    canvas.addEventListener('pointerdown', (e) => {
      down = e.button === 0 ? { x: e.clientX, y: e.clientY, id: e.pointerId } : undefined;
    });
    canvas.addEventListener('pointerup', (e) => {
      const press = down;
      down = undefined;
      if (!press || press.id !== e.pointerId || Math.hypot(e.clientX - press.x, e.clientY - press.y) >= CLICK_PX) return;
      clearTimeout(pending);
      const second = e.timeStamp - lastClick < DOUBLE_CLICK_MS;
      lastClick = second ? -Infinity : e.timeStamp;
      if (second) return;
      const uv = this.capeUvAt(e.clientX, e.clientY);
      const action = uv ? this.capeClick?.(uv) : undefined;
      if (action) pending = setTimeout(action, DOUBLE_CLICK_MS);
    });
  }

  /** The cape's uv under a point of the page, as drawn (the frame shown); undefined off the cape or behind the body. */
  private capeUvAt(clientX: number, clientY: number): [number, number] | undefined {
    const rect = this.canvas.getBoundingClientRect();
    const ndc = new Vector2(((clientX - rect.left) / rect.width) * 2 - 1, -((clientY - rect.top) / rect.height) * 2 + 1);
    this.raycaster.setFromCamera(ndc, this.camera);
    // The body in front of the cape hides it from the click.
    const shown: Object3D[] = [this.cape.mesh];
    if (this.showAvatar) shown.push(...[this.avatar, this.avatarMesh].filter((o): o is Group | Mesh => o !== undefined && o.visible));
    const first = this.raycaster.intersectObjects(shown, true)[0];
    return first?.object === this.cape.mesh && first.uv ? [first.uv.x, first.uv.y] : undefined;
  }

  /** The default view: from behind and to the side, since the cape hangs behind the avatar (−z). */
  resetCamera(): void {
    this.camera.position.set(-2.45, 1.5, -2.05);
    this.controls.target.set(0, 1.0, 0);
    this.controls.update();
    this.invalidate();
  }

  private addLights(): void {
    this.scene.add(new HemisphereLight('#cfd8ff', '#4a4036', 1.4));

    const key = new DirectionalLight('#fff1e0', 2.6);
    key.position.set(-2.5, 4.5, -2.0);
    key.castShadow = true;
    key.shadow.mapSize.set(2048, 2048);
    key.shadow.camera.left = -1.6;
    key.shadow.camera.right = 1.6;
    key.shadow.camera.top = 2.2;
    key.shadow.camera.bottom = -1.0;
    key.shadow.camera.near = 1;
    key.shadow.camera.far = 12;
    key.shadow.bias = -0.0004;
    key.shadow.normalBias = 0.02;
    key.shadow.radius = 4;
    this.scene.add(key);
    this.keyLight = key;

    const fill = new DirectionalLight('#9fb4ff', 0.7);
    fill.position.set(3, 2, 1.5);
    this.scene.add(fill);

    const rim = new DirectionalLight('#ffffff', 0.9);
    rim.position.set(0.5, 2.5, 4);
    this.scene.add(rim);
  }

  /** Builds the mannequin and ground from the core's body proxy (once, or when the proxy changes). */
  setBody(capsules: Float32Array): void {
    const key = Array.from(capsules).join(',');
    if (key === this.capsulesKey) return;
    this.capsulesKey = key;
    this.capsules = capsules.slice();
    if (this.avatar) {
      this.scene.remove(this.avatar);
      disposeTree(this.avatar);
    }
    this.avatar = buildAvatar(capsules);
    this.posed = false;
    this.avatar.visible = this.showAvatar && this.avatarMesh === undefined;
    this.scene.add(this.avatar);
    if (this.avatarMesh === undefined) this.setGround(lowestPoint(capsules));
    this.invalidate();
  }

  /**
   * Poses the mannequin for the frame shown: `posed` is the core's posedCapsules() while a clip
   * plays (the body's capsules moved by the skeleton), empty while the character stands.
   */
  poseBody(posed: Float32Array): void {
    if (!this.avatar) return;
    if (posed.length === 0 && !this.posed) return;
    poseAvatar(this.avatar, posed.length > 0 ? posed : this.capsules);
    this.posed = posed.length > 0;
    this.invalidate();
  }

  /** The centres of the mannequin's capsules as shown (x, y, z each; empty before setBody). */
  avatarCentres(): number[] {
    return this.avatar?.children.flatMap((mesh) => mesh.position.toArray()) ?? [];
  }

  /**
   * Shows an imported avatar (positions in metres, y up; triangles) instead of the mannequin, or
   * the mannequin again with null. With `skin` (its rig's JOINTS_0 / WEIGHTS_0 in the mesh's vertex
   * order, when the core rides that rig) poseAvatarMesh poses it.
   */
  setAvatarMesh(
    mesh: { positions: Float32Array; indices: Uint32Array } | null,
    skin?: { skinJoints: Uint32Array; skinWeights: Float32Array },
  ): void {
    if (this.avatarMesh) {
      this.scene.remove(this.avatarMesh);
      disposeTree(this.avatarMesh);
      this.avatarMesh = undefined;
    }
    this.avatarSkin = undefined;
    this.avatarPosed = false;
    if (mesh === null) {
      if (this.avatar) this.avatar.visible = this.showAvatar;
      this.setGround(lowestPoint(this.capsules));
      this.invalidate();
      return;
    }
    const geometry = new BufferGeometry();
    geometry.setAttribute('position', new BufferAttribute(mesh.positions.slice(), 3));
    geometry.setIndex(new BufferAttribute(mesh.indices.slice(), 1));
    geometry.computeVertexNormals();
    const material = new MeshStandardMaterial({ color: '#c9c4bb', roughness: 0.55, metalness: 0.02 });
    this.avatarMesh = new Mesh(geometry, material);
    this.avatarMesh.name = 'imported-avatar';
    if (skin) {
      const restNormals = (geometry.getAttribute('normal') as BufferAttribute).array as Float32Array;
      this.avatarSkin = {
        restPositions: mesh.positions.slice(),
        restNormals: restNormals.slice(),
        joints: skin.skinJoints,
        weights: skin.skinWeights,
      };
      // A clip may carry it away from where it stands (root motion): its rest bounds do not hold.
      this.avatarMesh.frustumCulled = false;
    }
    this.avatarMesh.castShadow = true;
    this.avatarMesh.receiveShadow = true;
    this.avatarMesh.visible = this.showAvatar;
    this.scene.add(this.avatarMesh);
    if (this.avatar) this.avatar.visible = false;
    let lowest = Infinity;
    for (let i = 1; i < mesh.positions.length; i += 3) lowest = Math.min(lowest, mesh.positions[i]);
    this.setGround(Number.isFinite(lowest) ? lowest : 0);
    this.invalidate();
  }

  /**
   * Poses the imported avatar for the frame shown: `skinning` is the frame's skinning matrices
   * while a clip plays on its rig (FrameData.skinning), empty while it stands (back to rest).
   */
  poseAvatarMesh(skinning: Float32Array): void {
    const skin = this.avatarSkin;
    const mesh = this.avatarMesh;
    if (!skin || !mesh) return;
    if (skinning.length === 0 && !this.avatarPosed) return;
    const position = mesh.geometry.getAttribute('position') as BufferAttribute;
    const normal = mesh.geometry.getAttribute('normal') as BufferAttribute;
    const positions = position.array as Float32Array;
    const normals = normal.array as Float32Array;
    if (skinning.length > 0 && skinAvatar(skin, skinning, positions, normals)) {
      this.avatarPosed = true;
    } else {
      positions.set(skin.restPositions);
      normals.set(skin.restNormals);
      this.avatarPosed = false;
    }
    position.needsUpdate = true;
    normal.needsUpdate = true;
    this.invalidate();
  }

  /** The imported avatar's positions as drawn (a copy), or null with none. */
  avatarMeshPositions(): number[] | null {
    const position = this.avatarMesh?.geometry.getAttribute('position');
    return position ? Array.from(position.array) : null;
  }

  /** The ground under the avatar's soles. */
  private setGround(groundY: number): void {
    if (groundY === this.groundY && this.scene.getObjectByName('ground')) return;
    this.groundY = groundY;
    const old = this.scene.getObjectByName('ground');
    if (old) {
      this.scene.remove(old);
      disposeTree(old);
    }
    const ground = new Mesh(new CircleGeometry(8, 96), new MeshStandardMaterial({ color: '#2a2d34', roughness: 0.95, metalness: 0 }));
    ground.name = 'ground';
    ground.rotation.x = -Math.PI / 2;
    ground.position.y = groundY;
    ground.receiveShadow = true;
    // A faint turntable ring gives the eye a scale reference without a busy grid.
    const ring = new Mesh(new RingGeometry(0.98, 1.0, 128), new MeshStandardMaterial({ color: '#3a3e47', roughness: 1 }));
    ring.position.z = 0.001; // in the ground's plane (its local xy), just above it
    ring.receiveShadow = true;
    ground.add(ring);
    this.scene.add(ground);
    this.invalidate();
  }

  /** Display options that are not part of the animation. */
  setDisplay(options: { showAvatar?: boolean; shadows?: boolean }): void {
    if (options.showAvatar !== undefined) {
      this.showAvatar = options.showAvatar;
      if (this.avatar) this.avatar.visible = options.showAvatar && this.avatarMesh === undefined;
      if (this.avatarMesh) this.avatarMesh.visible = options.showAvatar;
    }
    if (options.shadows !== undefined && this.keyLight) this.keyLight.castShadow = options.shadows;
    this.invalidate();
  }

  /** Rebuilds the cape geometry when the template changed. */
  setTemplate(billow: TemplateReadout & FrameReadout): void {
    this.cape.rebuild(billow);
    this.invalidate();
  }

  /** Copies the current frame into the cape. */
  updateFrame(billow: TemplateReadout & FrameReadout): void {
    if (this.cape.isStale(billow)) this.cape.rebuild(billow);
    else this.cape.update(billow);
    this.poseBody(billow.posedCapsules());
    this.invalidate();
  }

  invalidate(): void {
    this.dirty = true;
  }

  /** Renders if anything changed; returns whether it did. */
  render(): boolean {
    this.controls.update();
    if (!this.dirty) return false;
    this.dirty = false;
    this.renderer.render(this.scene, this.camera);
    return true;
  }

  private resize(): void {
    const width = Math.max(1, this.container.clientWidth);
    const height = Math.max(1, this.container.clientHeight);
    this.renderer.setSize(width, height, false);
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
    this.invalidate();
  }

  dispose(): void {
    this.resizeObserver.disconnect();
    this.controls.dispose();
    this.cape.dispose();
    this.renderer.dispose();
  }
}

/** Frees the GPU resources of a subtree that is no longer shown. */
function disposeTree(root: Object3D): void {
  root.traverse((object) => {
    if (!(object instanceof Mesh)) return;
    const mesh = object as Mesh<BufferGeometry, Material | Material[]>;
    mesh.geometry.dispose();
    for (const material of Array.isArray(mesh.material) ? mesh.material : [mesh.material]) material.dispose();
  });
}
