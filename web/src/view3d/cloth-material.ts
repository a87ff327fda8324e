import { Color, DoubleSide, MeshPhysicalMaterial } from 'three';

interface ClothMaterialOptions {
  /** Colour of the outer face (the side the template normals point to). */
  outside: string;
  /** Colour of the lining (the side facing the wearer). */
  inside: string;
}

const CLOTH_MATERIAL_DEFAULTS: ClothMaterialOptions = {
  outside: '#9b2335',
  inside: '#d8b26a',
};

/**
 * One double-sided cloth material whose back faces take the lining colour. The core's triangles are
 * counter-clockwise seen from the normal side, so front faces are the outside of the cape. Using
 * gl_FrontFacing in the shader keeps a single mesh (one upload, one shadow pass) instead of two.
 */
export function createClothMaterial(options: Partial<ClothMaterialOptions> = {}): MeshPhysicalMaterial {
  const { outside, inside } = { ...CLOTH_MATERIAL_DEFAULTS, ...options };
  const material = new MeshPhysicalMaterial({
    color: outside,
    roughness: 0.78,
    metalness: 0,
    sheen: 0.35,
    sheenRoughness: 0.55,
    sheenColor: new Color('#ffd9d0'),
    side: DoubleSide,
  });
  const insideColor = { value: new Color(inside) };
  material.onBeforeCompile = (shader) => {
    shader.uniforms.insideColor = insideColor;
    shader.fragmentShader = shader.fragmentShader
      .replace('#include <common>', '#include <common>\nuniform vec3 insideColor;')
      .replace('#include <color_fragment>', '#include <color_fragment>\nif (!gl_FrontFacing) diffuseColor.rgb = insideColor;');
  };
  material.customProgramCacheKey = () => 'billow-cloth';
  material.userData.insideColor = insideColor;
  return material;
}
