// Renders a lumel .glb with three.js in headless Chromium as a user loads it: three's own
// GLTFLoader and the materials it makes (MeshStandardMaterial), the file's own lights, and only
// the MOZ_lightmap loader plugin lumel ships (examples/threejs/MOZLightmapExtension.js).
// NeutralToneMapping (Khronos PBR Neutral, lumel's tone map) at the given exposure, sRGB output.
// Used by crates/lumel-cli/tests/threejs.rs.
//
//   node tools/threejs_render.js GLB WxH EXPOSURE CAMERA VARIANT=OUT.png [VARIANT=OUT.png ...]
//
// VARIANT: `lightmap` (as above), `channel0` (the plugin told to read the lightmap through
// TEXCOORD_0, a wrong setup the test uses as a control) or `none` (no plugin). npm packages three
// and playwright-core are found through NODE_PATH; Chromium at $CHROMIUM or /usr/bin/chromium.
const path = require('path');
const { args, main } = require('./headless_render.js');

const cli = args('threejs_render.js');
const { width, height } = cli;
// three's root (its package exports no package.json): the folder above build/three.cjs.
const three = path.resolve(path.dirname(require.resolve('three')), '..');

const page = `<!doctype html><html><body style="margin:0">
<canvas id="c" width="${width}" height="${height}"></canvas>
<script type="importmap">{"imports":{"three":"/three/build/three.module.js","three/addons/":"/three/examples/jsm/"}}</script>
<script type="module">
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { MOZLightmapExtension } from '/examples/threejs/MOZLightmapExtension.js';
const q = new URLSearchParams(location.search);
const renderer = new THREE.WebGLRenderer({ canvas: document.getElementById('c'), antialias: false, preserveDrawingBuffer: true });
renderer.setPixelRatio(1);
renderer.setSize(${width}, ${height}, false);
renderer.toneMapping = THREE.NeutralToneMapping;
renderer.toneMappingExposure = Number(q.get('exposure'));
renderer.outputColorSpace = THREE.SRGBColorSpace;
// lumel's colour where nothing is drawn (a linear display colour, not tone-mapped).
renderer.setClearColor(new THREE.Color().setRGB(0.18, 0.26, 0.42, THREE.LinearSRGBColorSpace), 1);
try {
  const loader = new GLTFLoader();
  const variant = q.get('variant');
  if (variant !== 'none') {
    const options = variant === 'channel0' ? { channel: 0 } : {};
    loader.register((parser) => new MOZLightmapExtension(parser, options));
  }
  const gltf = await loader.loadAsync('/scene/' + q.get('glb'));
  const cam = gltf.cameras[Number(q.get('camera'))];
  if (!cam) throw new Error('the .glb has no camera ' + q.get('camera'));
  cam.aspect = ${width} / ${height};
  cam.updateProjectionMatrix();
  gltf.scene.updateMatrixWorld(true);
  renderer.render(gltf.scene, cam);
  window.done = document.getElementById('c').toDataURL('image/png');
} catch (e) { window.failed = String(e && e.stack || e); }
</script></body></html>`;

main({
  page,
  roots: {
    '/three/': three,
    '/examples/': path.resolve(__dirname, '..', 'examples'),
  },
}, cli);
