// Renders a lumel .glb with Babylon.js in headless Chromium as a user loads it: Babylon's own
// glTF loader and the materials it makes (PBRMaterial), the file's own lights, and only the
// MOZ_lightmap loader extension lumel ships (examples/babylonjs/MOZLightmapExtension.js).
// Khronos PBR Neutral tone mapping at the given exposure, exact sRGB output. Used by
// crates/lumel-cli/tests/babylon.rs.
//
//   node tools/babylon_render.js GLB WxH EXPOSURE CAMERA VARIANT=OUT.png [VARIANT=OUT.png ...]
//
// VARIANT: `lightmap` (as above), `channel0` (the extension told to read the lightmap through
// TEXCOORD_0, a wrong setup the test uses as a control) or `none` (no extension). npm packages
// @babylonjs/core, @babylonjs/loaders and playwright-core are found through NODE_PATH.
const path = require('path');
const { args, main } = require('./headless_render.js');

const cli = args('babylon_render.js');
const { width, height } = cli;
const pkg = (name) => path.dirname(require.resolve(`${name}/package.json`));

const page = `<!doctype html><html><body style="margin:0">
<canvas id="c" width="${width}" height="${height}"></canvas>
<script type="importmap">{"imports":{"@babylonjs/core/":"/babylon/core/","@babylonjs/loaders/":"/babylon/loaders/"}}</script>
<script type="module">
import { Engine } from '@babylonjs/core/Engines/engine.js';
import { Scene } from '@babylonjs/core/scene.js';
import { AppendSceneAsync } from '@babylonjs/core/Loading/sceneLoader.js';
import { Color4 } from '@babylonjs/core/Maths/math.color.js';
import { ImageProcessingConfiguration } from '@babylonjs/core/Materials/imageProcessingConfiguration.js';
import '@babylonjs/core/Loading/loadingScreen.js';
import '@babylonjs/loaders/glTF/2.0/index.js';
import { registerMOZLightmap } from '/examples/babylonjs/MOZLightmapExtension.js';
const q = new URLSearchParams(location.search);
try {
  const canvas = document.getElementById('c');
  const engine = new Engine(canvas, false, { preserveDrawingBuffer: true, useExactSrgbConversions: true });
  engine.setHardwareScalingLevel(1);
  const scene = new Scene(engine);
  // lumel's colour where nothing is drawn: a linear display colour, written sRGB-encoded.
  const srgb = (c) => (c <= 0.0031308 ? 12.92 * c : 1.055 * Math.pow(c, 1 / 2.4) - 0.055);
  scene.clearColor = new Color4(srgb(0.18), srgb(0.26), srgb(0.42), 1);
  const ip = scene.imageProcessingConfiguration;
  ip.toneMappingEnabled = true;
  ip.toneMappingType = ImageProcessingConfiguration.TONEMAPPING_KHR_PBR_NEUTRAL;
  ip.exposure = Number(q.get('exposure'));
  const variant = q.get('variant');
  if (variant !== 'none') registerMOZLightmap(variant === 'channel0' ? { channel: 0 } : {});
  await AppendSceneAsync('/scene/' + q.get('glb'), scene);
  const cam = scene.cameras[Number(q.get('camera'))];
  if (!cam) throw new Error('the .glb has no camera ' + q.get('camera'));
  scene.activeCamera = cam;
  await scene.whenReadyAsync();
  scene.render();
  window.done = canvas.toDataURL('image/png');
} catch (e) { window.failed = String(e && e.stack || e); }
</script></body></html>`;

main({
  page,
  roots: {
    '/babylon/core/': pkg('@babylonjs/core'),
    '/babylon/loaders/': pkg('@babylonjs/loaders'),
    '/examples/': path.resolve(__dirname, '..', 'examples'),
  },
}, cli);
