// Validates JSON files with a JSON Schema through ajv, set up as `ajv compile --strict=true
// --spec=draft2020` sets it up (the ajv of the npm package ajv-cli).
//   node validate_schema.js <ajv-cli module folder> <schema.json> <folder>
// Prints one line per *.json file of <folder>, in name order: "valid NAME" or "invalid NAME:
// <ajv's errors>" (a file that is not JSON is invalid). Exits 0 when every file was judged, 2 when
// ajv or the schema could not be loaded.
'use strict';
const fs = require('fs');
const path = require('path');

if (process.argv.length !== 5) {
  console.error('usage: node validate_schema.js <ajv-cli module folder> <schema.json> <folder>');
  process.exit(2);
}
const ajvCli = path.resolve(process.argv[2]);
const schemaFile = process.argv[3];
const folder = process.argv[4];

let Ajv2020;
try {
  // ajv-cli's own ajv, wherever npm placed it.
  Ajv2020 = require(require.resolve('ajv/dist/2020', {paths: [ajvCli]}));
} catch (e) {
  console.error(`ajv-cli's ajv was not found from ${ajvCli}: ${e.message}`);
  process.exit(2);
}
const ajv = new (Ajv2020.default || Ajv2020)({strict: true, allErrors: true});
let validate;
try {
  validate = ajv.compile(JSON.parse(fs.readFileSync(schemaFile, 'utf8')));
} catch (e) {
  console.error(`${schemaFile}: ${e.message}`);
  process.exit(2);
}

for (const name of fs.readdirSync(folder).filter((n) => n.endsWith('.json')).sort()) {
  let data;
  try {
    data = JSON.parse(fs.readFileSync(path.join(folder, name), 'utf8'));
  } catch (e) {
    console.log(`invalid ${name}: not JSON: ${e.message}`);
    continue;
  }
  if (validate(data)) {
    console.log(`valid ${name}`);
  } else {
    console.log(`invalid ${name}: ${ajv.errorsText(validate.errors)}`);
  }
}
