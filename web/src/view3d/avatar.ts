import { CapsuleGeometry, Group, Mesh, MeshStandardMaterial, Quaternion, SphereGeometry, Vector3 } from 'three';

/** Capsules closer than this (metres) are spheres. */
const SPHERE_EPSILON = 1e-5;

/**
 * The mannequin: one smooth capsule (or sphere) per capsule of the core's body proxy
 * (bodyCapsules(), stride 7: a, b, radius), so what the user sees is exactly what the cloth is
 * shaped around.
 */
export function buildAvatar(capsules: Float32Array): Group {
  const group = new Group();
  group.name = 'avatar';
  const material = new MeshStandardMaterial({ color: '#c9c4bb', roughness: 0.55, metalness: 0.02 });
  const a = new Vector3();
  const b = new Vector3();
  const axis = new Vector3();
  const up = new Vector3(0, 1, 0);
  for (let i = 0; i + 6 < capsules.length; i += 7) {
    a.set(capsules[i], capsules[i + 1], capsules[i + 2]);
    b.set(capsules[i + 3], capsules[i + 4], capsules[i + 5]);
    const radius = capsules[i + 6];
    const length = a.distanceTo(b);
    const geometry = length < SPHERE_EPSILON ? new SphereGeometry(radius, 32, 20) : new CapsuleGeometry(radius, length, 8, 24);
    const mesh = new Mesh(geometry, material);
    mesh.position.copy(a).add(b).multiplyScalar(0.5);
    if (length >= SPHERE_EPSILON) {
      axis.subVectors(b, a).normalize();
      mesh.quaternion.copy(new Quaternion().setFromUnitVectors(up, axis));
    }
    mesh.castShadow = true;
    mesh.receiveShadow = true;
    group.add(mesh);
  }
  return group;
}

/**
 * Moves the mannequin's capsules to a pose: `capsules` are the same capsules as the ones it was
 * built from, in their order, moved rigidly by the character's skeleton (the core's
 * posedCapsules(), stride 7). A capsule is symmetric about its axis, so its centre and axis place
 * it. An array of another length leaves the mannequin as it is.
 */
export function poseAvatar(avatar: Group, capsules: Float32Array): void {
  if (capsules.length !== 7 * avatar.children.length) return;
  const a = new Vector3();
  const b = new Vector3();
  const axis = new Vector3();
  const up = new Vector3(0, 1, 0);
  avatar.children.forEach((mesh, k) => {
    const i = 7 * k;
    a.set(capsules[i], capsules[i + 1], capsules[i + 2]);
    b.set(capsules[i + 3], capsules[i + 4], capsules[i + 5]);
    mesh.position.copy(a).add(b).multiplyScalar(0.5);
    if (a.distanceTo(b) >= SPHERE_EPSILON) mesh.quaternion.setFromUnitVectors(up, axis.subVectors(b, a).normalize());
  });
}

/** The lowest point of the body proxy (the soles), where the ground goes. */
export function lowestPoint(capsules: Float32Array): number {
  let lowest = Infinity;
  for (let i = 0; i + 6 < capsules.length; i += 7) {
    lowest = Math.min(lowest, capsules[i + 1] - capsules[i + 6], capsules[i + 4] - capsules[i + 6]);
  }
  return Number.isFinite(lowest) ? lowest : 0;
}
