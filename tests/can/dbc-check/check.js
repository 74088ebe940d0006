// Decodes the camploc codec's frames with candied (an independent DBC
// decoder) and config/camploc.dbc, and checks, for every frame, that the
// message is found, that every signal the DBC declares was decoded, that the
// DBC and the codec declare the same signals, and that each raw and
// physical value equals the codec's. See ../../../docs/can-protocol.md.
//
//   node check.js CAMPLOC.dbc FRAMES.json      (candied found via NODE_PATH)
'use strict';
const fs = require('fs');
const { Dbc, Can } = require('candied');

function main() {
  const [dbcPath, framesPath] = process.argv.slice(2);
  if (!dbcPath || !framesPath) {
    console.error('usage: node check.js CAMPLOC.dbc FRAMES.json');
    return 2;
  }
  const data = new Dbc().load(fs.readFileSync(dbcPath, 'utf8'));
  const can = new Can();
  can.database = data;
  const { frames } = JSON.parse(fs.readFileSync(framesPath, 'utf8'));
  const failures = [];
  const seen = new Set();
  let signalsChecked = 0;

  for (const f of frames) {
    const where = `${f.case} (${f.message}, id 0x${f.id.toString(16)})`;
    // Extended ids carry bit 31 in a DBC; candied only matches them with it.
    const decoded = can.decode(can.createFrame((f.id | 0x80000000) >>> 0, f.data));
    if (!decoded) {
      failures.push(`${where}: no DBC message matches the frame`);
      continue;
    }
    if (decoded.name !== f.message) {
      failures.push(`${where}: DBC decodes it as ${decoded.name}`);
      continue;
    }
    seen.add(f.message);
    const declared = [...data.messages.get(f.message).signals.keys()];
    const codecNames = Object.keys(f.signals);
    for (const name of declared) {
      if (!(name in f.signals)) {
        failures.push(`${where}: DBC declares ${name}, the codec has no such signal`);
      }
    }
    for (const name of codecNames) {
      if (!declared.includes(name)) {
        failures.push(`${where}: the codec has ${name}, the DBC does not declare it`);
      }
    }
    for (const name of declared) {
      const got = decoded.boundSignals.get(name);
      const want = f.signals[name];
      if (!got) {
        failures.push(`${where}: candied did not decode declared signal ${name}`);
        continue;
      }
      if (!want) {
        continue;
      }
      signalsChecked++;
      if (got.rawValue !== want.raw) {
        failures.push(`${where}: ${name} raw ${got.rawValue}, codec ${want.raw}`);
      }
      if (want.value !== null) {
        const tol = 1e-9 * Math.max(1, Math.abs(want.value));
        if (!(Math.abs(got.value - want.value) <= tol)) {
          failures.push(`${where}: ${name} value ${got.value}, codec ${want.value}`);
        }
      }
    }
  }
  for (const name of data.messages.keys()) {
    if (!seen.has(name)) {
      failures.push(`DBC message ${name} was not exercised by any frame`);
    }
  }
  if (failures.length) {
    console.error(failures.join('\n'));
    console.error(`dbc-check: ${failures.length} failures`);
    return 1;
  }
  console.log(`dbc-check: ${frames.length} frames, ${seen.size} messages, ` +
              `${signalsChecked} signals decoded by candied equal the codec's values`);
  return 0;
}

process.exitCode = main();
