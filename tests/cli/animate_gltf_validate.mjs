// Runs the Khronos glTF validator (npm package gltf-validator, its validateBytes API) on .glb
// files and prints one line per file: "FILE errors warnings infos hints", followed by every
// error and warning. Exits 1 when any file has an error or a warning (infos and hints, e.g.
// unused objects, are reported but not counted), 0 otherwise.
// Usage: node animate_gltf_validate.mjs WEB_CLIENT_DIR FILE.glb...
import fs from 'fs';
import path from 'path';
import { createRequire } from 'module';

const [webClient, ...files] = process.argv.slice(2);
const require = createRequire(path.join(path.resolve(webClient), 'package.json'));
const validator = require('gltf-validator');

let failed = false;
for (const file of files) {
  const bytes = new Uint8Array(fs.readFileSync(file));
  // maxIssues 0: no limit; a .glb has no external resources, so any URI is an error.
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 0,
    externalResourceFunction: (uri) => Promise.reject(new Error(`unexpected external resource ${uri}`)),
  });
  const i = report.issues;
  console.log(`${file} errors ${i.numErrors} warnings ${i.numWarnings} infos ${i.numInfos} hints ${i.numHints}`);
  for (const m of i.messages)
    if (m.severity <= 1) console.log(`  ${m.severity === 0 ? 'error' : 'warning'} ${m.code} ${m.pointer ?? ''}: ${m.message}`);
  if (i.numErrors > 0 || i.numWarnings > 0) failed = true;
}
process.exit(failed ? 1 : 0);
