import { assignDefaults } from './assign-defaults.js';
import { Document } from '@gltf-transform/core';
import type { Mesh, Node, Primitive, TypedArray } from '@gltf-transform/core';
import { addRig, addRigAvatar } from './add-rig.js';
import { capsuleMesh } from './capsule-mesh.js';
import { createMaterial } from './material-snapshot.js';
import type { Bake } from './types.js';

/** Options of {@link createCapeDocument}. */
interface CreateCapeDocumentOptions {
  /** Add the avatar (the body capsules) as a second, static mesh. */
  avatar: boolean;
  /** Which encoder made the file, recorded in extras. */
  format: string;
  /**
   * Skin the cape to the bake's rig when it has one (a scene playing a clip): the joints, the skin,
   * and the avatar's capsules on their joints (add-rig.ts). The morph targets then go in bind space.
   */
  skin: boolean;
}

const CREATE_CAPE_DOCUMENT_DEFAULTS: CreateCapeDocumentOptions = { avatar: false, format: 'glb', skin: false };

/** A document holding the cape at rest, ready for morph targets and an animation. */
interface CapeDocument {
  document: Document;
  cape: Node;
  mesh: Mesh;
  primitive: Primitive;
  /** The rig's joints' nodes, in its order, when the cape is skinned. */
  joints?: Node[];
}

/**
 * The part every glb export shares: a scene with the cape's rest mesh (positions, normals, material
 * coordinates as TEXCOORD_0, double-sided material), optionally the avatar, and `extras.billow` on
 * the scene recording the recipe and the frame range, so a file can be traced back and re-baked. A
 * cape from the user's file keeps the file's vertex order, texture coordinates, node name, transform
 * and material (the bake is already in the node's space).
 */
export function createCapeDocument(bake: Bake, options: Partial<CreateCapeDocumentOptions> = {}): CapeDocument {
  const o = assignDefaults(CREATE_CAPE_DOCUMENT_DEFAULTS, options);
  const document = new Document();
  document.getRoot().getAsset().generator = 'Billow (glTF-Transform)';
  const buffer = document.createBuffer();
  const accessor = (array: Float32Array | Uint16Array | Uint32Array, type: 'SCALAR' | 'VEC2' | 'VEC3') =>
    document
      .createAccessor()
      .setBuffer(buffer)
      .setType(type)
      .setArray(array as TypedArray);
  const indexArray = (indices: Uint32Array, vertexCount: number) => (vertexCount <= 65535 ? Uint16Array.from(indices) : indices);

  const source = bake.source;
  const capeMaterial = source?.material
    ? createMaterial(document, source.material)
    : document
        .createMaterial('Cape')
        .setBaseColorFactor([0.55, 0.06, 0.09, 1])
        .setRoughnessFactor(0.85)
        .setMetallicFactor(0)
        .setDoubleSided(true);
  const primitive = document
    .createPrimitive()
    .setAttribute('POSITION', accessor(bake.restPositions, 'VEC3'))
    .setAttribute('NORMAL', accessor(bake.restNormals, 'VEC3'))
    .setAttribute('TEXCOORD_0', accessor(bake.uvs, 'VEC2'))
    .setIndices(accessor(indexArray(bake.indices, bake.vertexCount), 'SCALAR'))
    .setMaterial(capeMaterial);
  // The user's own cape keeps its name and transform, so the file's cape node can be swapped for it.
  const name = source?.name || 'Cape';
  const mesh = document.createMesh(name).addPrimitive(primitive);
  const cape = document.createNode(name).setMesh(mesh);
  if (source) cape.setMatrix(source.worldMatrix as Parameters<Node['setMatrix']>[0]);
  const scene = document.createScene('Billow').addChild(cape);
  scene.setExtras({
    billow: {
      format: o.format,
      fps: bake.fps,
      startFrame: bake.startFrame,
      frameCount: bake.frameCount,
      loop: bake.loop,
      params: bake.params ?? null,
    },
  });
  document.getRoot().setDefaultScene(scene);

  const rig = o.skin ? bake.rig : undefined;
  const joints = rig ? addRig(document, scene, cape, primitive, bake, rig) : undefined;
  const avatarMaterial = () =>
    document.createMaterial('Avatar').setBaseColorFactor([0.62, 0.64, 0.68, 1]).setRoughnessFactor(0.6).setMetallicFactor(0);
  if (o.avatar && rig && joints) {
    addRigAvatar(document, joints, bake, rig, avatarMaterial());
  } else if (o.avatar && bake.bodyCapsules.length >= 7) {
    const body = capsuleMesh(bake.bodyCapsules);
    const avatarPrimitive = document
      .createPrimitive()
      .setAttribute('POSITION', accessor(body.positions, 'VEC3'))
      .setAttribute('NORMAL', accessor(body.normals, 'VEC3'))
      .setIndices(accessor(indexArray(body.indices, body.positions.length / 3), 'SCALAR'))
      .setMaterial(avatarMaterial());
    scene.addChild(document.createNode('Avatar').setMesh(document.createMesh('Avatar').addPrimitive(avatarPrimitive)));
  }
  return { document, cape, mesh, primitive, ...(joints ? { joints } : {}) };
}
