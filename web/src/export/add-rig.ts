import { Matrix4, Vector3 } from 'three';
import type { Accessor, Animation, Document, Material, Node, Primitive, Scene, TypedArray } from '@gltf-transform/core';
import { jointGlobals, LOCAL_STRIDE, parentsFirst, restLocals } from './bake-rig.js';
import { capeInverseBinds } from './cape-skin.js';
import { capsuleMesh } from './capsule-mesh.js';
import type { BakeRig, Bake } from './types.js';

/**
 * Adds the bake's rig to a glb: one node per joint (its name, its rest translation, rotation and
 * scale, under its parent; roots in the scene), a skin over them whose inverse bind matrices are
 * {@link capeInverseBinds}, and the cape skinned to it (JOINTS_0 / WEIGHTS_0 from the cape's
 * skin; the cape node at the scene's root with no transform of its own, as glTF wants of a
 * skinned mesh). Returns the joints' nodes, in the rig's order.
 */
export function addRig(document: Document, scene: Scene, cape: Node, primitive: Primitive, bake: Bake, rig: BakeRig): Node[] {
  const buffer = document.getRoot().listBuffers()[0];
  const nodes = rig.joints.map((joint) =>
    document.createNode(joint.name).setTranslation(joint.translation).setRotation(joint.rotation).setScale(joint.scale),
  );
  rig.joints.forEach((joint, j) => (joint.parent >= 0 ? nodes[joint.parent].addChild(nodes[j]) : scene.addChild(nodes[j])));
  const inverseBinds = document
    .createAccessor()
    .setBuffer(buffer)
    .setType('MAT4')
    .setArray(capeInverseBinds(bake, rig) as TypedArray);
  const skin = document.createSkin('Rig').setInverseBindMatrices(inverseBinds);
  nodes.forEach((node) => skin.addJoint(node));
  const root = rig.joints.findIndex((joint) => joint.parent < 0);
  skin.setSkeleton(nodes[root]);
  // Joint indices fit a byte: a rig has at most 256 joints.
  const joints = Uint8Array.from(rig.skinJoints);
  primitive
    .setAttribute('JOINTS_0', document.createAccessor().setBuffer(buffer).setType('VEC4').setArray(joints))
    .setAttribute('WEIGHTS_0', document.createAccessor().setBuffer(buffer).setType('VEC4').setArray(rig.skinWeights.slice()));
  cape.setMatrix([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]).setSkin(skin);
  return nodes;
}

/**
 * The avatar on the rig: each body capsule rigidly on its joint, as one mesh per joint (the
 * joint's capsules in its own frame: the rest capsule by the inverse of the joint's rest global
 * matrix) on a child node of the joint's node, so the pose moves it as it moves the body.
 */
export function addRigAvatar(document: Document, nodes: Node[], bake: Bake, rig: BakeRig, material: Material): void {
  const buffer = document.getRoot().listBuffers()[0];
  const rest = jointGlobals(rig.joints, parentsFirst(rig.joints), restLocals(rig.joints));
  const capsules = bake.bodyCapsules;
  const p = new Vector3();
  const toLocal = new Matrix4();
  rig.joints.forEach((joint, j) => {
    const mine: number[] = [];
    toLocal.copy(rest[j]).invert();
    rig.capsuleJoints.forEach((owner, c) => {
      if (owner !== j) return;
      const a = p
        .fromArray(capsules, 7 * c)
        .applyMatrix4(toLocal)
        .toArray();
      const b = p
        .fromArray(capsules, 7 * c + 3)
        .applyMatrix4(toLocal)
        .toArray();
      mine.push(...a, ...b, capsules[7 * c + 6]);
    });
    if (mine.length === 0) return;
    const body = capsuleMesh(Float32Array.from(mine));
    const accessor = (array: Float32Array | Uint16Array | Uint32Array, type: 'SCALAR' | 'VEC3') =>
      document
        .createAccessor()
        .setBuffer(buffer)
        .setType(type)
        .setArray(array as TypedArray);
    const vertices = body.positions.length / 3;
    const primitive = document
      .createPrimitive()
      .setAttribute('POSITION', accessor(body.positions, 'VEC3'))
      .setAttribute('NORMAL', accessor(body.normals, 'VEC3'))
      .setIndices(accessor(vertices <= 65535 ? Uint16Array.from(body.indices) : body.indices, 'SCALAR'))
      .setMaterial(material);
    const name = `Avatar_${joint.name}`;
    nodes[j].addChild(document.createNode(name).setMesh(document.createMesh(name).addPrimitive(primitive)));
  });
}

/**
 * The pose as channels of `animation` on `input`'s key times: each joint's translation, rotation
 * and scale at every baked frame (LINEAR), key i showing frame i mod F, so a loop's closing key is
 * frame 0 again, as the cape's weights do.
 */
export function addPoseChannels(
  document: Document,
  animation: Animation,
  input: Accessor,
  nodes: Node[],
  rig: BakeRig,
  frameCount: number,
): void {
  const buffer = document.getRoot().listBuffers()[0];
  const keys = input.getCount();
  const J = rig.joints.length;
  const paths = [
    { path: 'translation', from: 0, size: 3, type: 'VEC3' },
    { path: 'rotation', from: 3, size: 4, type: 'VEC4' },
    { path: 'scale', from: 7, size: 3, type: 'VEC3' },
  ] as const;
  nodes.forEach((node, j) => {
    for (const { path, from, size, type } of paths) {
      const values = new Float32Array(keys * size);
      for (let i = 0; i < keys; i++) {
        const o = ((i % frameCount) * J + j) * LOCAL_STRIDE + from;
        values.set(rig.jointLocals.subarray(o, o + size), i * size);
      }
      const output = document.createAccessor().setBuffer(buffer).setType(type).setArray(values);
      const sampler = document.createAnimationSampler().setInput(input).setOutput(output).setInterpolation('LINEAR');
      animation
        .addSampler(sampler)
        .addChannel(document.createAnimationChannel().setTargetNode(node).setTargetPath(path).setSampler(sampler));
    }
  });
}
