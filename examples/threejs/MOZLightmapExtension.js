// MOZ_lightmap for three.js's GLTFLoader: each material's light map as the extension names it
// (its texture on its texCoord, sRGB-encoded, lightMapIntensity = the extension's intensity),
// so a lumel .glb draws its baked light in three's own materials. Copy this file beside your
// code:
//
//   import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
//   import { MOZLightmapExtension } from './MOZLightmapExtension.js';
//   const loader = new GLTFLoader().register((parser) => new MOZLightmapExtension(parser));
//   const gltf = await loader.loadAsync('out.glb');
//
// Tested with three 0.187.0 (crates/lumel-cli/tests/threejs.rs). `options.channel` overrides the
// UV set, for tests only.
import { SRGBColorSpace } from 'three';

export class MOZLightmapExtension {
  constructor(parser, options = {}) {
    this.name = 'MOZ_lightmap';
    this.parser = parser;
    this.channel = options.channel;
  }

  async extendMaterialParams(materialIndex, params) {
    const def = this.parser.json.materials[materialIndex];
    const ext = def.extensions && def.extensions[this.name];
    if (!ext) return;
    const map = await this.parser.getDependency('texture', ext.index);
    map.channel = this.channel ?? ext.texCoord ?? 1; // TEXCOORD_1 is three's uv1
    map.colorSpace = SRGBColorSpace; // the page is sRGB-encoded E / intensity
    params.lightMap = map;
    params.lightMapIntensity = ext.intensity ?? 1;
  }
}
