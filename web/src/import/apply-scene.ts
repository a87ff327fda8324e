// A scene's imports put into a core: the one place that decides the order (avatar, then its rig,
// then the cape, so the cape's default pins are where it lies on the avatar) and what an avatar
// without a cape means (the default cape fitted to its shoulders). The bake command, the export
// worker and the app all call it, so an export bakes the scene the app shows. Also `capeSource`:
// what an export needs of an imported cape to write it back in its file's terms.
import { setAvatarRig } from '../core/avatar-rig';
import { Billow, BillowError } from '../core/billow';
import type { AvatarFit, AvatarInfo, CapeImportReport, ClipInfo, Params } from '../core/billow';
import type { CapeSource } from '../export/types';
import { capeProblem } from './check-cape-mesh';
import { type ImportedMesh, ImportError } from './imported-mesh';

/** The imported cape of a scene and the choices made for it. */
export interface SceneCape {
  mesh: ImportedMesh;
  /** Metres per UV unit; null or undefined: the core's median ratio. */
  uvScale?: number | null;
  /** Painted pins (1 = pinned) and response (0–1) per vertex of `mesh`; null or undefined: the core's defaults. */
  paint?: { pins: Uint8Array; response: Float32Array } | null;
}

/** What a scene imports; a kind absent or null keeps Billow's own (default cape, mannequin). */
export interface SceneImports {
  cape?: SceneCape | null;
  avatar?: ImportedMesh | null;
}

/** What became of an imported avatar's rig: the clips it plays, or why it stands. */
export type AvatarRigOutcome = { clips: ClipInfo[] } | { problem: string };

/** What the core made of the imports. */
export interface AppliedScene {
  cape: CapeImportReport | null;
  avatar: AvatarInfo | null;
  /** The avatar's rig; null without an avatar, or for one without a skin. */
  rig: AvatarRigOutcome | null;
}

/**
 * Sets up `billow` (freshly made from the scene's parameters) with the scene's imports. Throws
 * ImportError for a mesh that cannot be a cape, and the core's BillowError for one it refuses,
 * each naming the problem.
 */
export function applyScene(billow: Billow, scene: SceneImports): AppliedScene {
  const cape = scene.cape ?? null;
  if (cape !== null) {
    const problem = capeProblem(cape.mesh);
    if (problem !== null) throw new ImportError(problem);
  }
  const avatar = scene.avatar ? billow.setAvatar(scene.avatar.positions, scene.avatar.indices, scene.avatar.joints) : null;
  const rig = scene.avatar ? applyAvatarRig(billow, scene.avatar) : null;
  if (cape === null) {
    if (avatar !== null) billow.avatarFitDefaultCape();
    return { cape: null, avatar, rig };
  }
  const mesh = cape.mesh;
  const report = billow.setCape({
    positions: mesh.positions,
    normals: mesh.normals,
    uvs: mesh.uvs!,
    indices: mesh.indices,
    uvScale: cape.uvScale ?? undefined,
    pins: cape.paint?.pins,
    response: cape.paint?.response,
  });
  return { cape: report, avatar, rig };
}

/**
 * Gives `billow` (after setAvatar) the avatar mesh's rig, when it has one: the clips it can then
 * play, or why the avatar stands (the reader refused the rig, or the core did: its state stays).
 */
export function applyAvatarRig(billow: Billow, mesh: ImportedMesh): AvatarRigOutcome | null {
  if (mesh.rigProblem !== undefined) return { problem: rigProblemNotice(mesh.rigProblem) };
  if (!mesh.rig) return null;
  try {
    return { clips: setAvatarRig(billow, mesh.rig, mesh.positions, mesh.indices) };
  } catch (error) {
    if (!(error instanceof BillowError)) throw error;
    return { problem: rigRefusedNotice(error.message) };
  }
}

/** The sentence for an avatar whose rig the core refused (its message). */
export function rigRefusedNotice(message: string): string {
  return `The avatar's rig could not be used: ${message}; it stands.`;
}

/** The sentence for an avatar whose rig the reader refused (ImportedMesh.rigProblem). */
export function rigProblemNotice(problem: string): string {
  return `The avatar's rig was not read: ${problem}; it stands.`;
}

/** Why `clip` cannot play among `clips` (the clips of the body there is: the avatar's or the mannequin's); undefined when it can. */
export function clipProblem(clip: string, clips: readonly ClipInfo[], body: 'avatar' | 'mannequin'): string | undefined {
  if (clip === '' || clips.some((c) => c.name === clip)) return undefined;
  const names = clips.length > 0 ? clips.map((c) => c.name).join(', ') : 'none';
  return `“${clip}” is not one of the ${body}'s clips (${names})`;
}

/**
 * A core for `params` with the scene's imports, as the app builds it: opened standing (the clip
 * may be one of the avatar's rig, which the mannequin lacks), the imports applied, then the clip.
 * Throws ImportError or BillowError naming the problem (field `clip` for a clip the body lacks).
 */
export function openScene(params: Params, scene: SceneImports): { billow: Billow; applied: AppliedScene } {
  const billow = new Billow({ ...params, clip: '' });
  try {
    const applied = applyScene(billow, scene);
    const problem = clipProblem(params.clip, billow.clips(), scene.avatar ? 'avatar' : 'mannequin');
    if (problem !== undefined) throw new BillowError(problem, 'clip');
    if (params.clip !== '') billow.setParams(params);
    return { billow, applied };
  } catch (error) {
    billow.dispose();
    throw error;
  }
}

/** A sentence for the user on where the default cape was fitted on an avatar, and from what. */
export function fitNotice(fit: AvatarFit): string {
  if (fit.from === 'skeleton') {
    const [left, right] = fit.bones.shoulders;
    return `The cape is fitted to the avatar's skeleton: its neck (${fit.bones.neck}) and shoulders (${left}, ${right}).`;
  }
  return `The cape is fitted to the avatar's shape, not its skeleton: ${fit.reason}.`;
}

/**
 * The {@link CapeSource} of an imported cape: its name, node transform and material, its texture
 * coordinates as a glTF file stores them (v down: the reader turned them v-up), and its vertex
 * order, so every export writes the cape back in the file's terms.
 */
export function capeSource(mesh: ImportedMesh, report?: Pick<CapeImportReport, 'normalsFlipped'>): CapeSource {
  const n = mesh.positions.length / 3;
  if (mesh.uvs === null) throw new ImportError(`${mesh.name} has no UVs (TEXCOORD_0 or vt): a cape's UVs are its pattern.`);
  const textureUvs = new Float32Array(2 * n);
  for (let i = 0; i < n; i++) {
    textureUvs[2 * i] = mesh.uvs[2 * i];
    textureUvs[2 * i + 1] = 1 - mesh.uvs[2 * i + 1];
  }
  const used = new Uint8Array(mesh.sourceVertexCount);
  for (const s of mesh.sourceVertex) used[s] = 1;
  const everyVertexUsed = used.every((u) => u === 1);
  const filePositions = !everyVertexUsed && mesh.filePositions !== undefined ? mesh.filePositions.slice() : null;
  return {
    name: mesh.name,
    worldMatrix: [...mesh.worldMatrix],
    textureUvs,
    sourceVertex: mesh.sourceVertex.slice(),
    sourceVertexCount: mesh.sourceVertexCount,
    filePositions,
    material: mesh.materialSnapshot ?? (mesh.material !== null ? namedMaterial(mesh.material) : null),
    indices: mesh.indices.slice(),
    normalsFlipped: report?.normalsFlipped ?? false,
  };
}

/**
 * A material known by its name only (an OBJ's `usemtl`): glTF's default factors, double-sided as
 * Billow's own cape material is (a cape is seen from both sides; an OBJ does not say).
 */
function namedMaterial(name: string): NonNullable<CapeSource['material']> {
  return {
    name,
    baseColorFactor: [1, 1, 1, 1],
    metallicFactor: 1,
    roughnessFactor: 1,
    emissiveFactor: [0, 0, 0],
    alphaMode: 'OPAQUE',
    alphaCutoff: 0.5,
    doubleSided: true,
    textures: {},
  };
}
