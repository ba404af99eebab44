// Runs the Khronos glTF-Validator (npm gltf-validator) on each .glb/.gltf named on the command
// line, external files read beside it; prints the counts and the errors and warnings, exits 1
// on any error. The package is found through NODE_PATH (see .ci/run).
const v = require('gltf-validator'); const fs = require('fs'); const path = require('path');
(async () => { let bad = 0;
 for (const f of process.argv.slice(2)) {
  const data = new Uint8Array(fs.readFileSync(f));
  const r = await v.validateBytes(data, { uri: f, externalResourceFunction: (u) => new Promise((ok, no) => { try { ok(new Uint8Array(fs.readFileSync(path.join(path.dirname(f), decodeURIComponent(u))))) } catch (e) { no(e.toString()) } }) });
  const i = r.issues; console.log(`${f}: ${i.numErrors} errors, ${i.numWarnings} warnings`);
  for (const m of i.messages.filter(m => m.severity <= 1).slice(0, 20)) console.log(`  ${m.severity == 0 ? 'error' : 'warning'} ${m.code} ${m.pointer || ''}: ${m.message}`);
  bad += i.numErrors; }
 process.exit(bad ? 1 : 0); })();
