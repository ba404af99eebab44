// MOZ_lightmap for Babylon.js's glTF loader: each material's light map as the extension names
// it (its texture on its texCoord, sRGB-encoded, level = the extension's intensity), drawn as
// the irradiance it is. Babylon's PBR shader adds a light map to the final colour as radiance;
// a MOZ_lightmap page holds irradiance E, so the small material plugin below turns it into
// the Lambertian radiance albedo × E / π first. Copy this file beside your code:
//
//   import '@babylonjs/loaders/glTF/index.js';
//   import { registerMOZLightmap } from './MOZLightmapExtension.js';
//   registerMOZLightmap();
//   const result = await BABYLON.AppendSceneAsync('out.glb', scene);
//
// Tested with @babylonjs/core and @babylonjs/loaders 9.33.1 (crates/lumel-cli/tests/babylon.rs).
// `options.channel` overrides the UV set, for tests only.
import { MaterialPluginBase } from '@babylonjs/core/Materials/materialPluginBase.js';
import { GLTFLoader } from '@babylonjs/loaders/glTF/2.0/glTFLoader.js';
import { registerGLTFExtension } from '@babylonjs/loaders/glTF/2.0/glTFLoaderExtensionRegistry.js';

const NAME = 'MOZ_lightmap';

// Multiplies the light map by the surface albedo and 1/π before the PBR shader adds it.
class IrradianceLightmapPlugin extends MaterialPluginBase {
  constructor(material) {
    super(material, 'IrradianceLightmap', 200, { MOZ_LIGHTMAP_IRRADIANCE: false });
    this._enable(true);
  }

  prepareDefines(defines) {
    defines.MOZ_LIGHTMAP_IRRADIANCE = true;
  }

  getClassName() {
    return 'IrradianceLightmapPlugin';
  }

  getCustomCode(shaderType) {
    if (shaderType !== 'fragment') return null;
    return {
      CUSTOM_FRAGMENT_BEFORE_FINALCOLORCOMPOSITION:
        '#ifdef LIGHTMAP\nlightmapColor.rgb *= surfaceAlbedo * 0.3183098862;\n#endif\n',
    };
  }
}

class MOZLightmapExtension {
  constructor(loader, options = {}) {
    this.name = NAME;
    this.enabled = loader.isExtensionUsed(NAME);
    this.loader = loader;
    this.channel = options.channel;
  }

  dispose() {
    this.loader = null;
  }

  loadMaterialPropertiesAsync(context, material, babylonMaterial) {
    const ext = material.extensions && material.extensions[NAME];
    if (!ext) return null;
    return GLTFLoader.LoadExtensionAsync(context, material, NAME, async (extContext, ext) => {
      await this.loader.loadMaterialPropertiesAsync(context, material, babylonMaterial);
      const info = { index: ext.index, texCoord: this.channel ?? ext.texCoord ?? 1 };
      await this.loader.loadTextureInfoAsync(`${extContext}/index`, info, (texture) => {
        texture.name = `${babylonMaterial.name} (MOZ_lightmap)`;
        texture.gammaSpace = true; // the page is sRGB-encoded E / intensity
        texture.level = ext.intensity ?? 1;
        babylonMaterial.lightmapTexture = texture;
        babylonMaterial.useLightmapAsShadowmap = false; // add the light
      });
      new IrradianceLightmapPlugin(babylonMaterial);
    });
  }
}

// Registers the extension with Babylon's glTF loader (once).
export function registerMOZLightmap(options = {}) {
  registerGLTFExtension(NAME, true, (loader) => new MOZLightmapExtension(loader, options));
}
