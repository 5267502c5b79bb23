#!/usr/bin/env node
// node-mavlink (npm, an independent MAVLink 2 implementation with its own tables from the same XML,
// mavlink-mappings) decodes the unit's MAVLink output (ctest clients.node_mavlink, label once).
//
// 1. The build's generated table (firmware/generated/mavlink_messages.json, from gen_mavlink.py) against
//    mavlink-mappings: message id, CRC_EXTRA, payload length with and without extensions, wire field order.
// 2. tnav log synth writes a 120 s drive with a GPS outage (70-100 s); tetranav-sim replays it with
//    OUTPUT MAVLINK 20 on --telemetry udp:127.0.0.1:PORT (this script's socket). Every frame must pass
//    node-mavlink's CRC check (no invalid, no unknown message), and the decoded fields must equal the
//    unit's solution (tetranav-sim --out, every 5 ms row) at the frame's time. The drive has a steady wind
//    (tnav log synth --wind-ned-mps, in the air-data frames) and the unit's airspeed update on (AIR FUSION
//    ON SCALE, stored in a settings file by a first short run): WIND_COV must carry the CSV's wind, and
//    near the end the generator's wind within 1 m/s.
// Skips (exit 77) when the npm packages are missing (toolchain/setup.sh runs `npm ci` here).
'use strict';
const fs = require('fs');
const os = require('os');
const path = require('path');
const dgram = require('dgram');
const { spawn, spawnSync } = require('child_process');

let mav;
try {
  mav = require('node-mavlink');
} catch (e) {
  console.log('SKIP: node-mavlink not installed (cd tests/clients && npm ci; toolchain/setup.sh does it)');
  process.exit(77);
}
const { MavLinkPacketSplitter, MavLinkPacketParser, minimal, common } = mav;
const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };

const OUTAGE = [70.0, 100.0];
const DR_AFTER_S = 2.5;    // firmware/app/telemetry/solution.hpp kDeadReckoningAfter_us
const GEOID_SEP_M = 39.5;  // tnav log synth's GGA geoid separation (host_sim/synth_recording.hpp)
const RATE_HZ = 20;
const WIND_NE = [3.0, -2.0];  // tnav log synth --wind-ned-mps (the air mass velocity north, east, m/s)

function arg(name) {
  const i = process.argv.indexOf(name);
  if (i < 0 || i + 1 >= process.argv.length) throw new Error('missing ' + name);
  return process.argv[i + 1];
}
let failures = 0;
function check(ok, msg) {
  if (!ok) {
    failures++;
    if (failures <= 20) console.log('FAIL: ' + msg);
  }
}
const deg = (r) => (r * 180) / Math.PI;
const wrap180 = (d) => ((((d + 180) % 360) + 360) % 360) - 180;

// ---- 1. generated table vs mavlink-mappings
const table = JSON.parse(fs.readFileSync(arg('--table'), 'utf8'));
for (const [name, t] of Object.entries(table)) {
  const clazz = REGISTRY[t.id];
  check(clazz !== undefined, `${name}: id ${t.id} unknown to mavlink-mappings`);
  if (!clazz) continue;
  check(clazz.MSG_NAME === name, `${name}: id ${t.id} is ${clazz.MSG_NAME} in mavlink-mappings`);
  check(clazz.MAGIC_NUMBER === t.crc_extra, `${name}: CRC_EXTRA ${t.crc_extra} vs ${clazz.MAGIC_NUMBER}`);
  check(clazz.PAYLOAD_LENGTH === t.max_len, `${name}: length ${t.max_len} vs ${clazz.PAYLOAD_LENGTH}`);
  const base = clazz.FIELDS.filter((f) => !f.extension).reduce((a, f) => a + f.size, 0);
  check(base === t.min_len, `${name}: base length ${t.min_len} vs ${base}`);
  const order = [...clazz.FIELDS].sort((a, b) => a.offset - b.offset).map((f) => f.source);
  check(JSON.stringify(order) === JSON.stringify(t.wire_order), `${name}: wire order ${t.wire_order} vs ${order}`);
}
console.log(`table: ${Object.keys(table).length} messages checked against mavlink-mappings`);

// ---- 2. a replay decoded live
const bin = arg('--bin');
const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'tn_mavlink_'));
const rec = path.join(tmp, 'drive.tnr');
const csvPath = path.join(tmp, 'nav.csv');
const settings = path.join(tmp, 'settings.bin');
const synth = spawnSync(path.join(bin, 'tnav'), ['log', 'synth', rec, '--gps-outage-s', String(OUTAGE[0]), String(OUTAGE[1]),
  '--wind-ned-mps', String(WIND_NE[0]), String(WIND_NE[1])]);
if (synth.status !== 0) {
  console.log('FAIL: tnav log synth: ' + synth.stderr);
  process.exit(1);
}
// The airspeed update is a stored setting: a first short run stores it, the replay below starts with it.
const store = spawnSync(path.join(bin, 'tetranav-sim'), ['--replay', rec, '--settings', settings, '--duration-s', '3'],
  { input: 'AIR FUSION ON SCALE\n' });
if (store.status !== 0 || !/AIR fusion ON scale 1 sideslip 0 stored/.test(String(store.stdout))) {
  console.log('FAIL: AIR FUSION ON SCALE not stored: ' + store.stdout + store.stderr);
  process.exit(1);
}

const splitter = new MavLinkPacketSplitter();
const parser = splitter.pipe(new MavLinkPacketParser());
const packets = [];
parser.on('data', (p) => packets.push(p));
const sock = dgram.createSocket('udp4');
sock.on('message', (msg) => splitter.write(msg));
sock.on('listening', () => { try { sock.setRecvBufferSize(1 << 22); } catch (e) { /* capped by the kernel */ } });
sock.bind(0, '127.0.0.1', () => {
  const port = sock.address().port;
  const sim = spawn(path.join(bin, 'tetranav-sim'), ['--replay', rec, '--telemetry', `udp:127.0.0.1:${port}`,
    '--out', csvPath, '--csv-period-s', '0.005', '--speed', '8', '--settings', settings], { stdio: ['pipe', 'pipe', 'inherit'] });
  let simOut = '';
  sim.stdout.on('data', (d) => { simOut += d; });
  sim.stdin.end(`OUTPUT MAVLINK ${RATE_HZ}\n`);
  const timer = setTimeout(() => { console.log('FAIL: tetranav-sim did not finish'); sim.kill(); process.exit(1); }, 240000);
  sim.on('close', (code) => {
    clearTimeout(timer);
    setTimeout(() => { sock.close(); splitter.end(); setImmediate(() => evaluate(code, simOut)); }, 500);
  });
});

function readCsv(file) {
  const lines = fs.readFileSync(file, 'utf8').trim().split('\n');
  const names = lines[0].split(',');
  const rows = new Map();
  for (const l of lines.slice(1)) {
    const v = l.split(',').map(Number);
    const r = {};
    names.forEach((n, i) => { r[n] = v[i]; });
    rows.set(Math.round(r.t_s * 1000), r);
  }
  return rows;
}

function evaluate(code, simOut) {
  check(code === 0, `tetranav-sim exit ${code}`);
  check(/OUTPUT MAVLINK 20 Hz/.test(simOut), 'OUTPUT MAVLINK not acknowledged: ' + simOut.slice(0, 300));
  const rows = readCsv(csvPath);
  check(splitter.invalidPackages === 0, `${splitter.invalidPackages} frames with a bad CRC`);
  check(splitter.unknownPackagesCount === 0, `${splitter.unknownPackagesCount} unknown messages`);
  const counts = {};
  const worst = {};
  const upd = (k, v) => { worst[k] = Math.max(worst[k] || 0, v); };
  let lastGpiMs = null;
  const pendingHud = [];
  let prevSeq = null, seqGaps = 0, prevMsg = null;
  for (const p of packets) {
    const clazz = REGISTRY[p.header.msgid];
    check(clazz !== undefined && table[clazz.MSG_NAME] !== undefined, `unexpected message id ${p.header.msgid}`);
    if (!clazz) continue;
    check(p.header.sysid === 1 && p.header.compid === 1, `${clazz.MSG_NAME}: sysid/compid ${p.header.sysid}/${p.header.compid}`);
    if (prevSeq !== null && p.header.seq !== ((prevSeq + 1) & 255)) seqGaps++;
    prevSeq = p.header.seq;
    const m = p.protocol.data(p.payload, clazz);
    const before = prevMsg;
    prevMsg = m;
    const name = clazz.MSG_NAME;
    counts[name] = (counts[name] || 0) + 1;
    const rowAt = (ms) => {
      const r = rows.get(ms);
      check(r !== undefined, `${name}: no solution row at ${ms} ms`);
      return r;
    };
    if (name === 'HEARTBEAT') {
      check(m.type === minimal.MavType.GENERIC && m.autopilot === minimal.MavAutopilot.GENERIC, 'HEARTBEAT type/autopilot');
      check(m.mavlinkVersion === 3, `HEARTBEAT mavlink_version ${m.mavlinkVersion}`);
      check(m.systemStatus === minimal.MavState.ACTIVE || m.systemStatus === minimal.MavState.CALIBRATING, 'HEARTBEAT state');
    } else if (name === 'SYS_STATUS') {
      check(m.load >= 0 && m.load <= 1000 && m.voltageBattery === 65535 && m.batteryRemaining === -1, 'SYS_STATUS fields');
      check((m.onboardControlSensorsPresent & common.MavSysStatusSensor.SENSOR_3D_GYRO) !== 0, 'SYS_STATUS gyro present');
    } else if (name === 'ATTITUDE') {
      const r = rowAt(m.timeBootMs);
      if (!r) continue;
      const e = Math.max(Math.abs(deg(m.roll) - r.roll_deg), Math.abs(deg(m.pitch) - r.pitch_deg),
        Math.abs(wrap180(deg(m.yaw) - r.yaw_deg)));
      upd('attitude_deg', e);
      check(e < 2e-4, `ATTITUDE at ${m.timeBootMs} ms: ${deg(m.roll)},${deg(m.pitch)},${deg(m.yaw)} vs ${r.roll_deg},${r.pitch_deg},${r.yaw_deg}`);
      check(Math.abs(deg(m.yawspeed) - r.omega_gyro_z_dps) < 2e-4, `ATTITUDE yawspeed at ${m.timeBootMs}`);
    } else if (name === 'ATTITUDE_QUATERNION') {
      const r = rowAt(m.timeBootMs);
      if (!r) continue;
      const [w, x, y, z] = [m.q1, m.q2, m.q3, m.q4];
      // 3-2-1 Euler angles of q_ned_from_body (docs/conventions.md), computed here independently.
      const roll = deg(Math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)));
      const pitch = deg(Math.asin(Math.max(-1, Math.min(1, 2 * (w * y - z * x)))));
      const yaw = deg(Math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)));
      const e = Math.max(Math.abs(roll - r.roll_deg), Math.abs(pitch - r.pitch_deg), Math.abs(wrap180(yaw - r.yaw_deg)));
      upd('quaternion_deg', e);
      check(Math.abs(Math.hypot(w, x, y, z) - 1) < 1e-5, 'ATTITUDE_QUATERNION not unit');
      check(e < 1e-3, `ATTITUDE_QUATERNION at ${m.timeBootMs} ms: ${roll},${pitch},${yaw} vs ${r.roll_deg},${r.pitch_deg},${r.yaw_deg}`);
    } else if (name === 'GLOBAL_POSITION_INT') {
      const r = rowAt(m.timeBootMs);
      if (!r) continue;
      lastGpiMs = m.timeBootMs;
      const e = Math.max(Math.abs(m.lat - r.lat_deg * 1e7), Math.abs(m.lon - r.lon_deg * 1e7));
      upd('position_degE7', e);
      check(e <= 1.01, `GLOBAL_POSITION_INT at ${m.timeBootMs} ms: ${m.lat},${m.lon} vs ${r.lat_deg},${r.lon_deg}`);
      upd('alt_mm', Math.abs(m.alt - (r.alt_m - GEOID_SEP_M) * 1000));
      check(Math.abs(m.alt - (r.alt_m - GEOID_SEP_M) * 1000) <= 1.5, `GLOBAL_POSITION_INT alt ${m.alt} vs ${r.alt_m}`);
      const ve = Math.max(Math.abs(m.vx - r.vn_mps * 100), Math.abs(m.vy - r.ve_mps * 100), Math.abs(m.vz - r.vd_mps * 100));
      check(ve <= 0.52, `GLOBAL_POSITION_INT velocity ${m.vx},${m.vy},${m.vz} vs ${r.vn_mps},${r.ve_mps},${r.vd_mps}`);
      check(Math.abs(wrap180(m.hdg / 100 - r.yaw_deg)) <= 0.006, `GLOBAL_POSITION_INT hdg ${m.hdg} vs ${r.yaw_deg}`);
      for (const h of pendingHud.splice(0).filter((x) => x === before)) {  // VFR_HUD just before: same solution
        const gs = Math.hypot(r.vn_mps, r.ve_mps);
        check(Math.abs(h.groundspeed - gs) < 1e-3, `VFR_HUD groundspeed ${h.groundspeed} vs ${gs}`);
        check(Math.abs(h.climb + r.vd_mps) < 1e-3, `VFR_HUD climb ${h.climb} vs ${-r.vd_mps}`);
        check(Math.abs(h.alt - (r.alt_m - GEOID_SEP_M)) < 2e-3, `VFR_HUD alt ${h.alt} vs ${r.alt_m}`);
        check(Math.abs(h.airspeed - r.cas_mps) < 2e-3, `VFR_HUD airspeed ${h.airspeed} vs CAS ${r.cas_mps}`);
        const hd = Math.abs(wrap180(h.heading - Math.round(((r.yaw_deg % 360) + 360) % 360)));
        check(hd <= 1, `VFR_HUD heading ${h.heading} vs ${r.yaw_deg}`);
        counts.VFR_HUD_checked = (counts.VFR_HUD_checked || 0) + 1;
      }
    } else if (name === 'VFR_HUD') {
      pendingHud.push(m);
    } else if (name === 'GPS_RAW_INT') {
      const tS = Number(m.timeUsec) / 1e6 - 1780308000;  // UTC of the drive (synth start 2026-06-01T10:00:00Z)
      const inOutage = tS > OUTAGE[0] + DR_AFTER_S + 1.2 && tS < OUTAGE[1];
      const clear = tS > 12 && (tS < OUTAGE[0] || tS > OUTAGE[1] + 2);
      if (inOutage) check(m.fixType === common.GpsFixType.NO_FIX, `GPS_RAW_INT at ${tS.toFixed(2)} s: fix ${m.fixType} during the outage`);
      if (clear) check(m.fixType === common.GpsFixType.GPS_FIX_TYPE_3D_FIX, `GPS_RAW_INT at ${tS.toFixed(2)} s: fix ${m.fixType}`);
      if (clear) check(m.satellitesVisible === 8 && m.eph === 90, `GPS_RAW_INT sats ${m.satellitesVisible} eph ${m.eph}`);
    } else if (name === 'SCALED_PRESSURE') {
      const r = rowAt(m.timeBootMs);
      if (!r) continue;
      // ISA (ICAO Doc 7488) troposphere: p = 1013.25 hPa (1 - 0.0065 h / 288.15)^5.25588, independent of the unit.
      const pIsa = 1013.25 * Math.pow(1 - (0.0065 * r.pressure_alt_m) / 288.15, 5.255877);
      upd('press_hpa', Math.abs(m.pressAbs - pIsa));
      check(Math.abs(m.pressAbs - pIsa) < 0.01, `SCALED_PRESSURE ${m.pressAbs} hPa vs ISA(${r.pressure_alt_m} m) ${pIsa}`);
      check(Math.abs(m.temperature - r.oat_c * 100) <= 1, `SCALED_PRESSURE temperature ${m.temperature} vs ${r.oat_c}`);
    } else if (name === 'WIND_COV') {
      const ms = Math.round(Number(m.timeUsec) / 1000);
      const r = rowAt(ms);
      if (!r) continue;
      const e = Math.max(Math.abs(m.windX - r.wind_n_mps), Math.abs(m.windY - r.wind_e_mps));
      upd('wind_mps', e);
      check(e < 1e-3, `WIND_COV at ${ms} ms: ${m.windX},${m.windY} vs ${r.wind_n_mps},${r.wind_e_mps}`);
      check(m.windZ === 0 && Number.isNaN(m.varHoriz) && Number.isNaN(m.varVert) && m.vertAccuracy === 0,
        `WIND_COV z/variability/vertical accuracy ${m.windZ},${m.varHoriz},${m.varVert},${m.vertAccuracy}`);
      const acc = Math.sqrt((r.wind_std_n_mps ** 2 + r.wind_std_e_mps ** 2) / 2);
      check(Math.abs(m.horizAccuracy - acc) < 2e-3, `WIND_COV horiz_accuracy ${m.horizAccuracy} vs ${acc}`);
      check(Math.abs(m.windAlt - (r.alt_m - GEOID_SEP_M)) < 2e-3, `WIND_COV wind_alt ${m.windAlt} vs ${r.alt_m}`);
      if (ms > 110000) {  // after a circle and a half of the turn: the generator's wind
        const w = Math.hypot(m.windX - WIND_NE[0], m.windY - WIND_NE[1]);
        upd('wind_vs_truth_mps', w);
        check(w < 1.0, `WIND_COV at ${ms} ms: ${m.windX},${m.windY} vs the generator's ${WIND_NE}`);
        counts.WIND_COV_late = (counts.WIND_COV_late || 0) + 1;
      }
    } else if (name === 'HIGHRES_IMU') {
      const r = rowAt(Math.round(Number(m.timeUsec) / 1000));
      if (!r) continue;
      check(Math.abs(deg(m.zgyro) - r.omega_gyro_z_dps) < 2e-4, `HIGHRES_IMU zgyro ${deg(m.zgyro)} vs ${r.omega_gyro_z_dps}`);
      check((m.fieldsUpdated & 0x3f) === 0x3f, 'HIGHRES_IMU fields_updated');
      if (m.fieldsUpdated & 0x800) check(Math.abs(m.pressureAlt - r.pressure_alt_m) < 2e-3, `HIGHRES_IMU pressure_alt ${m.pressureAlt}`);
    }
  }
  for (const name of Object.keys(table)) check((counts[name] || 0) > 0, `no ${name} received`);
  const secs = 120;
  check((counts.ATTITUDE || 0) >= 0.9 * RATE_HZ * (secs - 12), `only ${counts.ATTITUDE} ATTITUDE frames`);
  check((counts.HEARTBEAT || 0) >= secs - 2, `only ${counts.HEARTBEAT} HEARTBEAT frames`);
  check((counts.VFR_HUD_checked || 0) > 500, 'VFR_HUD not checked');
  check((counts.WIND_COV || 0) >= 5 * (secs - 15), `only ${counts.WIND_COV} WIND_COV frames`);
  check((counts.WIND_COV_late || 0) >= 40, 'WIND_COV not checked against the generator');
  check(seqGaps === 0, `${seqGaps} sequence gaps (frames dropped)`);
  console.log(`node-mavlink: ${packets.length} frames, valid ${splitter.validPackages}, invalid ${splitter.invalidPackages}, ` +
    `unknown ${splitter.unknownPackagesCount}; ${JSON.stringify(counts)}; worst ${JSON.stringify(worst)}`);
  fs.rmSync(tmp, { recursive: true, force: true });
  if (failures > 0) {
    console.log(`${failures} checks failed`);
    process.exit(1);
  }
  console.log('1 passed, 0 failed');
}
