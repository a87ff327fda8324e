import type { Document, GLTF, Material, Texture, TextureInfo } from '@gltf-transform/core';
import type { MaterialSnapshot, MaterialTextureSlot, TextureSnapshot } from './types.js';

/** Each texture slot's getters and setter on a glTF-Transform Material. */
const SLOTS: Record<
  MaterialTextureSlot,
  { get: (m: Material) => Texture | null; info: (m: Material) => TextureInfo | null; set: (m: Material, t: Texture) => void }
> = {
  baseColor: { get: (m) => m.getBaseColorTexture(), info: (m) => m.getBaseColorTextureInfo(), set: (m, t) => m.setBaseColorTexture(t) },
  metallicRoughness: {
    get: (m) => m.getMetallicRoughnessTexture(),
    info: (m) => m.getMetallicRoughnessTextureInfo(),
    set: (m, t) => m.setMetallicRoughnessTexture(t),
  },
  normal: { get: (m) => m.getNormalTexture(), info: (m) => m.getNormalTextureInfo(), set: (m, t) => m.setNormalTexture(t) },
  occlusion: { get: (m) => m.getOcclusionTexture(), info: (m) => m.getOcclusionTextureInfo(), set: (m, t) => m.setOcclusionTexture(t) },
  emissive: { get: (m) => m.getEmissiveTexture(), info: (m) => m.getEmissiveTextureInfo(), set: (m, t) => m.setEmissiveTexture(t) },
};

/**
 * A material of the user's file as plain data (it crosses to the export worker and into scene
 * files): its metallic-roughness factors and its textures' images and sampling. Extensions of the
 * material (clearcoat, sheen, …) are not kept.
 */
export function snapshotMaterial(material: Material): MaterialSnapshot {
  const textures: MaterialSnapshot['textures'] = {};
  for (const [slot, access] of Object.entries(SLOTS) as [MaterialTextureSlot, (typeof SLOTS)[MaterialTextureSlot]][]) {
    const texture = access.get(material);
    const info = access.info(material);
    const image = texture?.getImage();
    if (!texture || !info || !image) continue;
    textures[slot] = {
      image: image.slice(),
      mimeType: texture.getMimeType(),
      name: texture.getName(),
      texCoord: info.getTexCoord(),
      magFilter: info.getMagFilter(),
      minFilter: info.getMinFilter(),
      wrapS: info.getWrapS(),
      wrapT: info.getWrapT(),
    };
  }
  return {
    name: material.getName(),
    baseColorFactor: material.getBaseColorFactor(),
    metallicFactor: material.getMetallicFactor(),
    roughnessFactor: material.getRoughnessFactor(),
    emissiveFactor: material.getEmissiveFactor(),
    alphaMode: material.getAlphaMode(),
    alphaCutoff: material.getAlphaCutoff(),
    doubleSided: material.getDoubleSided(),
    textures,
  };
}

/** The snapshot as a material of `document`, with its textures. */
export function createMaterial(document: Document, snapshot: MaterialSnapshot): Material {
  const material = document
    .createMaterial(snapshot.name)
    .setBaseColorFactor(snapshot.baseColorFactor)
    .setMetallicFactor(snapshot.metallicFactor)
    .setRoughnessFactor(snapshot.roughnessFactor)
    .setEmissiveFactor(snapshot.emissiveFactor)
    .setAlphaMode(snapshot.alphaMode)
    .setAlphaCutoff(snapshot.alphaCutoff)
    .setDoubleSided(snapshot.doubleSided);
  for (const [slot, t] of Object.entries(snapshot.textures) as [MaterialTextureSlot, TextureSnapshot][]) {
    const texture = document.createTexture(t.name).setImage(t.image).setMimeType(t.mimeType);
    SLOTS[slot].set(material, texture);
    SLOTS[slot]
      .info(material)!
      .setTexCoord(t.texCoord)
      .setMagFilter(t.magFilter as GLTF.TextureMagFilter | null)
      .setMinFilter(t.minFilter as GLTF.TextureMinFilter | null)
      .setWrapS(t.wrapS as GLTF.TextureWrapMode)
      .setWrapT(t.wrapT as GLTF.TextureWrapMode);
  }
  return material;
}
