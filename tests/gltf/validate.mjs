// Runs the Khronos glTF validator on one .glb or .gltf file and prints one
// line of JSON: the file, the validator's version, the counts of errors,
// warnings, infos and hints, and every message (code, severity, pointer).
// Exit status: 0 without errors, 1 with errors, 2 when the file cannot be
// read or the validator fails.
//
//   node tests/gltf/validate.mjs FILE.glb|FILE.gltf
//
// The validator (npm gltf-validator) is installed beside this script by
// scripts/setup (`npm ci` from the committed package-lock.json).
import { readFile } from 'node:fs/promises';
import path from 'node:path';
import validator from 'gltf-validator';

const file = process.argv[2];
if (!file || process.argv.length > 3) {
  console.error('usage: node validate.mjs FILE.glb|FILE.gltf');
  process.exit(2);
}

let bytes;
try {
  bytes = new Uint8Array(await readFile(file));
} catch (e) {
  console.error(`validate.mjs: cannot read ${file}: ${e.message}`);
  process.exit(2);
}

// fatgraph embeds every buffer, so an external resource is itself a defect:
// the function refuses any, which the validator reports as an error.
const options = {
  uri: path.basename(file),
  maxIssues: 0,
  writeTimestamp: false,
  externalResourceFunction: (uri) => Promise.reject(new Error(`external resource ${uri}`)),
};

let report;
try {
  report = await validator.validateBytes(bytes, options);
} catch (e) {
  console.error(`validate.mjs: the validator failed on ${file}: ${e}`);
  process.exit(2);
}

const issues = report.issues;
const severities = ['error', 'warning', 'info', 'hint'];
console.log(JSON.stringify({
  file,
  validator: report.validatorVersion,
  errors: issues.numErrors,
  warnings: issues.numWarnings,
  infos: issues.numInfos,
  hints: issues.numHints,
  messages: issues.messages.map((m) => ({
    code: m.code,
    severity: severities[m.severity] ?? m.severity,
    pointer: m.pointer,
    message: m.message,
  })),
}));
process.exit(issues.numErrors > 0 ? 1 : 0);
