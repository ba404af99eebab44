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
const http = require('http');
const fs = require('fs');
const path = require('path');
const os = require('os');
const { chromium } = require('playwright-core');

const [glb, size, exposure, camera, ...variants] = process.argv.slice(2);
if (!glb || !/^\d+x\d+$/.test(size || '') || !(Number(exposure) > 0) || !/^\d+$/.test(camera || '') || !variants.length) {
  console.error('usage: threejs_render.js GLB WxH EXPOSURE CAMERA VARIANT=OUT.png ...');
  process.exit(2);
}
// three's root (its package exports no package.json): the folder above build/three.cjs.
const three = path.resolve(path.dirname(require.resolve('three')), '..');
const [width, height] = size.split('x').map(Number);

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

const types = { '.js': 'text/javascript', '.html': 'text/html', '.glb': 'model/gltf-binary', '.png': 'image/png' };
const roots = {
  '/three/': three,
  '/examples/': path.resolve(__dirname, '..', 'examples'),
  '/scene/': path.dirname(path.resolve(glb)),
};
const server = http.createServer((req, res) => {
  const url = decodeURIComponent(req.url.split('?')[0]);
  if (url === '/favicon.ico') {
    res.writeHead(204);
    return res.end();
  }
  if (url === '/') {
    res.writeHead(200, { 'content-type': 'text/html' });
    return res.end(page);
  }
  for (const [prefix, dir] of Object.entries(roots)) {
    const file = path.resolve(dir, '.' + url.slice(prefix.length - 1));
    if (url.startsWith(prefix) && file.startsWith(dir + path.sep) && fs.existsSync(file)) {
      res.writeHead(200, { 'content-type': types[path.extname(file)] || 'application/octet-stream' });
      return fs.createReadStream(file).pipe(res);
    }
  }
  res.writeHead(404);
  res.end();
});

(async () => {
  await new Promise((ok) => server.listen(0, '127.0.0.1', ok));
  const port = server.address().port;
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'lumel-chromium-'));
  // A fresh profile (--user-data-dir, which playwright passes for a persistent context).
  const browser = await chromium.launchPersistentContext(profile, {
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    headless: true,
    viewport: { width, height },
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync',
      '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
  });
  let failed = 0;
  try {
    for (const v of variants) {
      const [variant, out] = v.split('=');
      const p = await browser.newPage();
      p.on('console', (m) => { if (m.type() === 'error') console.error('page:', m.text()); });
      const query = new URLSearchParams({ glb: path.basename(glb), exposure, camera, variant });
      await p.goto(`http://127.0.0.1:${port}/?${query}`);
      await p.waitForFunction(() => window.done || window.failed, null, { timeout: 120000 });
      const why = await p.evaluate(() => window.failed);
      if (why) {
        console.error(`${variant}: ${why}`);
        failed++;
      } else {
        const url = await p.evaluate(() => window.done);
        fs.writeFileSync(out, Buffer.from(url.split(',')[1], 'base64'));
        console.log(`${variant}: wrote ${out}`);
      }
      await p.close();
    }
  } finally {
    await browser.close();
    server.close();
    fs.rmSync(profile, { recursive: true, force: true });
  }
  process.exit(failed ? 1 : 0);
})().catch((e) => { console.error(e); process.exit(1); });
