// node validate.js FILE.glb: the Khronos glTF validator (npm gltf-validator)
// on one binary glTF file. Prints the counts of errors, warnings, infos and
// hints and every message; exits 1 if there is any error.
'use strict';
const fs = require('fs');
const validator = require('gltf-validator');

const file = process.argv[2];
if (!file) {
  console.error('usage: node validate.js FILE.glb');
  process.exit(2);
}
const bytes = new Uint8Array(fs.readFileSync(file));
validator
  .validateBytes(bytes, { maxIssues: 0, writeTimestamp: false })
  .then((report) => {
    const i = report.issues;
    console.log(`errors ${i.numErrors} warnings ${i.numWarnings} infos ${i.numInfos} hints ${i.numHints}`);
    for (const m of i.messages) {
      const severity = ['error', 'warning', 'info', 'hint'][m.severity] || m.severity;
      console.log(`${severity} ${m.code} ${m.pointer || ''} ${m.message}`);
    }
    const info = report.info || {};
    console.log(`version ${info.version} materials ${info.materialCount} draw_calls ${info.drawCallCount} vertices ${info.totalVertexCount} triangles ${info.totalTriangleCount}`);
    process.exit(i.numErrors > 0 ? 1 : 0);
  })
  .catch((e) => {
    console.error(`validator failed: ${e}`);
    process.exit(1);
  });
