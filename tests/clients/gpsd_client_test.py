#!/usr/bin/env python3
"""gpsd reads the unit's NMEA 0183 output (ctest clients.gpsd_nmea, label once).

tnav log synth writes a 120 s drive with a GPS outage (no receiver sentences from 70 to 100 s);
tetranav-sim replays it with OUTPUT NMEA 10 on a pseudo-terminal (--telemetry PTY), paced at --speed so gpsd
reads a live line. Debian's gpsd (started here, in the foreground on a free loopback port, read-only, stopped at
the end) decodes the pty; gpspipe -w records its JSON reports. Checked against the unit's solution
(tetranav-sim --out, every 5 ms row) at the same times:
  * every TPV with a position: lat/lon within 1e-6 deg, altHAE within 5 mm, speed within 0.01 m/s, track
    within 0.05 deg (when moving);
  * a TPV with a position for at least 99 % of the 10 Hz epochs after alignment, through the outage too,
    where gpsd reports dead reckoning (status 5, from GGA quality 6 / RMC mode E);
  * every ATT heading (from HDT) equals the unit's heading (yaw) of its epoch within 0.01 deg.
Skips (exit 77) when gpsd or gpspipe is missing.
"""
import argparse
import csv
import datetime
import json
import math
import os
import re
import shutil
import socket
import subprocess
import sys
import tempfile
import time

OUTAGE = (70.0, 100.0)
DR_AFTER_S = 2.5  # firmware/app/telemetry/solution.hpp kDeadReckoningAfter_us
START_UNIX = 1780308000  # tnav log synth: the drive starts 2026-06-01T10:00:00Z (host_sim/synth_recording.hpp)


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_port(port, timeout):
    end = time.time() + timeout
    while time.time() < end:
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=0.2):
                return True
        except OSError:
            time.sleep(0.05)
    return False


def num(v):
    """A CSV cell as a number; text and empty cells (sensor_faults, GPS columns before a fix) stay text."""
    try:
        return float(v)
    except ValueError:
        return v


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True, help="build/<preset>/bin with tetranav-sim and tnav")
    ap.add_argument("--speed", type=float, default=10.0)
    args = ap.parse_args()
    gpsd, gpspipe = shutil.which("gpsd") or "/usr/sbin/gpsd", shutil.which("gpspipe")
    if not os.path.exists(gpsd) or gpspipe is None:
        print("SKIP: gpsd/gpspipe not installed (toolchain/setup.sh installs gpsd and gpsd-clients)")
        sys.exit(77)
    tmp = tempfile.mkdtemp(prefix="tn_gpsd_")
    procs = []
    try:
        rec = os.path.join(tmp, "drive.tnr")
        subprocess.run([os.path.join(args.bin, "tnav"), "log", "synth", rec, "--gps-outage-s", str(OUTAGE[0]),
                        str(OUTAGE[1])], check=True, stdout=subprocess.DEVNULL)
        nav_csv = os.path.join(tmp, "nav.csv")
        sim = subprocess.Popen([os.path.join(args.bin, "tetranav-sim"), "--replay", rec, "--telemetry", "PTY",
                                "--telemetry-wait-s", "30", "--speed", str(args.speed), "--out", nav_csv,
                                "--csv-period-s", "0.005"],
                               stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        procs.append(sim)
        sim.stdin.write("OUTPUT NMEA 10\n")
        sim.stdin.close()
        sim.stdin = None
        line = sim.stderr.readline()
        m = re.match(r"telemetry: pty (\S+)", line)
        if not m:
            fail("tetranav-sim did not print its pty: %r" % line)
        pty = m.group(1)
        try:
            os.chmod(pty, 0o666)  # gpsd started as root drops privileges before it opens a device added later
        except OSError:
            pass
        port = free_port()
        ctl = os.path.join(tmp, "gpsd.sock")
        # -N foreground, -n no wait for a client, -b read-only (never writes to the device), -s fixed speed,
        # -S port on loopback (the default listen address), -F control socket to add the pty once we listen.
        gps = subprocess.Popen([gpsd, "-N", "-n", "-b", "-s", "115200", "-S", str(port), "-F", ctl],
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        procs.append(gps)
        if not wait_port(port, 10):
            fail("gpsd did not listen on port %d: %s" % (port, gps.stderr.read() if gps.poll() is not None else ""))
        out_path = os.path.join(tmp, "gpspipe.json")
        out_f = open(out_path, "w")
        pipe = subprocess.Popen([gpspipe, "-w", "127.0.0.1:%d" % port], stdout=out_f, stderr=subprocess.DEVNULL)
        procs.append(pipe)
        end = time.time() + 10
        while time.time() < end and '"class":"WATCH"' not in open(out_path).read():
            time.sleep(0.05)
        with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as c:
            c.settimeout(5)
            c.connect(ctl)
            c.sendall(("+%s\r\n" % pty).encode())
            if not c.recv(16).startswith(b"OK"):
                fail("gpsd refused the device %s" % pty)
        try:
            sim_out, sim_err = sim.communicate(timeout=600)
        except subprocess.TimeoutExpired:
            fail("tetranav-sim did not finish")
        if sim.returncode != 0:
            fail("tetranav-sim exit %d: %s" % (sim.returncode, sim_err))
        # gpsd may lag behind a loaded machine: wait until its reports stop (idle 3 s, at most 120 s).
        end, size, idle_since = time.time() + 120, -1, time.time()
        while time.time() < end and time.time() - idle_since < 3.0:
            time.sleep(0.25)
            now_size = os.path.getsize(out_path)
            if now_size != size:
                size, idle_since = now_size, time.time()
        pipe.terminate()
        pipe.wait(5)
        gps.terminate()
        gps.wait(5)
        out_f.close()

        rows = {}
        with open(nav_csv) as f:
            for r in csv.DictReader(f):
                rows[round(float(r["t_s"]) * 1000)] = {k: num(v) for k, v in r.items()}
        tpv, att, last_ms, epochs, dr, final = 0, 0, None, set(), 0, {}
        worst = {"lat": 0.0, "lon": 0.0, "alt": 0.0, "speed": 0.0, "track": 0.0, "heading": 0.0}
        for text in open(out_path):
            o = json.loads(text)
            if o.get("class") == "TPV" and "time" in o:
                t = datetime.datetime.strptime(o["time"], "%Y-%m-%dT%H:%M:%S.%fZ").replace(
                    tzinfo=datetime.timezone.utc).timestamp()
                ms = round((t - START_UNIX) * 1000)
                last_ms = ms
                if "lat" not in o:
                    continue
                r = rows.get(ms)
                if r is None:
                    fail("TPV at %s: no solution row at t=%.3f s" % (o["time"], ms / 1000))
                tpv += 1
                epochs.add(ms)
                in_dr = OUTAGE[0] + DR_AFTER_S < ms / 1000 < OUTAGE[1]
                if in_dr:
                    if o.get("status") != 5:
                        fail("TPV at %s inside the outage: status %s, want 5 (dead reckoning)" % (o["time"], o.get("status")))
                    dr += 1
                speed = math.hypot(r["vn_mps"], r["ve_mps"])
                # gpsd reports a TPV after each sentence of the epoch: the fields known so far.
                errs = {"lat": abs(o["lat"] - r["lat_deg"]), "lon": abs(o["lon"] - r["lon_deg"])}
                if "altHAE" in o:
                    errs["alt"] = abs(o["altHAE"] - r["alt_m"])
                # Speed and track: from the epoch's last TPV (after RMC/VTG; before them gpsd may fill speed from
                # position differences), kept in `final` and checked below.
                final[ms] = (o, r, speed)
                for k, v in errs.items():
                    worst[k] = max(worst[k], v)
                lim = {"lat": 1e-6, "lon": 1e-6, "alt": 0.005}
                for k, v in errs.items():
                    if v > lim[k]:
                        fail("TPV at %s: %s differs by %g (limit %g): %s vs %s" % (o["time"], k, v, lim[k], o, r))
            elif o.get("class") == "ATT" and "heading" in o:
                if last_ms is None or last_ms not in rows:
                    continue
                r = rows[last_ms]
                d = abs((o["heading"] - r["yaw_deg"] % 360 + 180) % 360 - 180)
                worst["heading"] = max(worst["heading"], d)
                if d > 0.01:
                    fail("ATT after %.3f s: heading %.3f vs the unit's %.4f" % (last_ms / 1000, o["heading"], r["yaw_deg"]))
                att += 1
        for ms, (o, r, speed) in final.items():
            errs = {}
            if "speed" in o and speed > 0.1:
                errs["speed"] = abs(o["speed"] - speed)
            if "track" in o and speed > 1.0:
                trk = math.degrees(math.atan2(r["ve_mps"], r["vn_mps"])) % 360
                errs["track"] = abs((o["track"] - trk + 180) % 360 - 180)
            lim = {"speed": 0.01, "track": 0.05}
            for k, v in errs.items():
                worst[k] = max(worst[k], v)
                if v > lim[k]:
                    fail("TPV at %s: %s differs by %g (limit %g): %s vs %s" % (o["time"], k, v, lim[k], o, r))
        if sum(1 for o, r, sp in final.values() if "speed" in o and sp > 0.1) < 800:
            fail("too few TPVs with speed while moving")
        aligned = [ms for ms, r in rows.items() if r["aligned"] == 1 and ms % 100 == 20]
        want = {ms for ms in range(11020, 119000, 100)}
        covered = len(want & epochs) / len(want)
        print("gpsd: %d TPV with position (%d dead reckoning), %d ATT, epochs covered %.1f %%, worst %s" %
              (tpv, dr, att, 100 * covered, {k: "%.2g" % v for k, v in worst.items()}))
        if covered < 0.99:
            fail("TPVs cover only %.1f %% of the 10 Hz epochs 11..119 s (aligned rows: %d)" % (100 * covered, len(aligned)))
        if dr < 0.95 * 10 * (OUTAGE[1] - OUTAGE[0] - DR_AFTER_S):
            fail("only %d dead-reckoning TPVs during the outage" % dr)
        if att < 0.95 * len(want):
            fail("only %d ATT headings" % att)
        print("1 passed, 0 failed")
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()
                p.wait()
        if not os.environ.get("TN_KEEP"):
            shutil.rmtree(tmp, ignore_errors=True)
        else:
            print("kept " + tmp)


if __name__ == "__main__":
    main()
