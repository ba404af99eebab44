// Serves a page and the files it loads over local HTTP and screenshots its canvas in headless
// Chromium (WebGL on SwiftShader), one page load per variant. The harness of
// tools/threejs_render.js and tools/babylon_render.js; playwright-core through NODE_PATH,
// Chromium at $CHROMIUM or /usr/bin/chromium.
//
// The page reads its query (glb, exposure, camera, variant) and sets `window.done` to the
// canvas as a PNG data URL, or `window.failed` to why it could not.
const http = require('http');
const fs = require('fs');
const path = require('path');
const os = require('os');
const { chromium } = require('playwright-core');

const types = { '.js': 'text/javascript', '.mjs': 'text/javascript', '.html': 'text/html', '.glb': 'model/gltf-binary', '.png': 'image/png' };

// `roots`: URL prefix → folder; `query`: what every load of the page is told; `variants`:
// VARIANT=OUT.png each.
async function render({ page, roots, width, height, query, variants }) {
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
      const q = new URLSearchParams({ ...query, variant });
      await p.goto(`http://127.0.0.1:${port}/?${q}`);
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
  return failed;
}

// The command line every harness takes: GLB WxH EXPOSURE CAMERA VARIANT=OUT.png...; exits
// with a usage line naming `script` when it is wrong.
function args(script) {
  const [glb, size, exposure, camera, ...variants] = process.argv.slice(2);
  if (!glb || !/^\d+x\d+$/.test(size || '') || !(Number(exposure) > 0) || !/^\d+$/.test(camera || '') || !variants.length) {
    console.error(`usage: ${script} GLB WxH EXPOSURE CAMERA VARIANT=OUT.png ...`);
    process.exit(2);
  }
  const [width, height] = size.split('x').map(Number);
  return { glb, exposure, camera, variants, width, height };
}

// Renders the harness's `page` for the command line's file (served under /scene/) and
// exits with the result.
function main(options, { glb, exposure, camera, variants, width, height }) {
  const roots = { ...options.roots, '/scene/': path.dirname(path.resolve(glb)) };
  const query = { glb: path.basename(glb), exposure, camera };
  render({ ...options, roots, width, height, query, variants })
    .then((failed) => process.exit(failed ? 1 : 0))
    .catch((e) => { console.error(e); process.exit(1); });
}

module.exports = { args, render, main };
