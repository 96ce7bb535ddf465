// Validates a glTF/GLB file with the Khronos glTF Validator (npm package gltf-validator).
//   node validate_gltf.js <path to node_modules/gltf-validator> <file.glb>
// Prints the report's counts and every issue; exits 1 on any error (2 on a usage problem).
'use strict';
const fs = require('fs');
const path = require('path');

if (process.argv.length !== 4) {
  console.error('usage: node validate_gltf.js <gltf-validator module dir> <file.glb|.gltf>');
  process.exit(2);
}
const validator = require(path.resolve(process.argv[2]));
const file = process.argv[3];
const severities = ['error', 'warning', 'info', 'hint'];

let bytes;
try {
  bytes = new Uint8Array(fs.readFileSync(file));
} catch (e) {
  console.error(`${file}: ${e.message}`);
  process.exit(2);
}

validator.validateBytes(bytes, {
  uri: path.basename(file),
  maxIssues: 0,  // no limit
  externalResourceFunction: (uri) => new Promise((resolve, reject) => {
    fs.readFile(path.resolve(path.dirname(file), decodeURIComponent(uri)), (err, data) => {
      if (err) reject(err.toString()); else resolve(new Uint8Array(data));
    });
  }),
}).then((report) => {
  const issues = report.issues;
  for (const m of issues.messages) {
    console.log(`${severities[m.severity] || m.severity}: ${m.code}: ${m.message}` +
                (m.pointer ? ` (${m.pointer})` : ''));
  }
  console.log(`${file}: ${issues.numErrors} errors, ${issues.numWarnings} warnings, ` +
              `${issues.numInfos} infos, ${issues.numHints} hints (validator ${report.validatorVersion})`);
  process.exit(issues.numErrors > 0 ? 1 : 0);
}, (error) => {
  console.error(`${file}: the validator failed: ${error}`);
  process.exit(1);
});
