#!/usr/bin/env python3
"""Bad telemetry clients change nothing (ctest clients.bad_clients, label once).

tetranav-sim replays a 40 s synthetic drive with OUTPUT MAVLINK 50 (the largest byte rate) from t = 18 s and
STATUS at t = 36 s, on each of:
  * a pseudo-terminal whose reader opens it and never reads (the pty fills up),
  * a pseudo-terminal nobody ever opens,
  * a pseudo-terminal whose reader opened it and went away (detached),
  * a UDP port on loopback nobody listens on.
Every run must finish (bounded wall time), answer STATUS, show 0 missed deadlines for every task and the full
number of 200 Hz runs (200 per simulated second), and navigate to the same place as a run without telemetry.
Where the line is blocked the dropped bytes must show in STATUS's telemetry line (the queue is bounded).
"""
import argparse
import os
import re
import shutil
import socket
import subprocess
import sys
import tempfile
import time


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def run_sim(bin_dir, rec, telemetry, on_pty=None, speed=None):
    cmd = [os.path.join(bin_dir, "tetranav-sim"), "--replay", rec, "--line-gap-s", "18"]
    if speed:
        cmd += ["--speed", str(speed)]
    if telemetry:
        cmd += ["--telemetry", telemetry]
    if on_pty is not None:
        cmd += ["--telemetry-wait-s", "10"]
    sim = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    holder = []
    if telemetry == "PTY":
        m = re.match(r"telemetry: pty (\S+)", sim.stderr.readline())
        if not m:
            fail("no pty path printed")
        if on_pty is not None:
            holder.append(on_pty(m.group(1)))
    t0 = time.time()
    try:
        out, err = sim.communicate("OUTPUT MAVLINK 50\nSTATUS\n", timeout=120)
    except subprocess.TimeoutExpired:
        sim.kill()
        fail("%s: tetranav-sim hung" % telemetry)
    wall = time.time() - t0
    for fd in holder:
        if fd is not None:
            os.close(fd)
    if sim.returncode != 0:
        fail("%s: exit %d: %s" % (telemetry, sim.returncode, err))
    return out, wall


def parse_status(name, out):
    if "OUTPUT MAVLINK 50 Hz" not in out:
        fail("%s: OUTPUT not acknowledged:\n%s" % (name, out[-2000:]))
    m = re.search(r"^task\s+rate_hz meas_hz.*?$(.*?)^telemetry (?:OFF|NMEA|MAVLINK)(.*?)$", out, re.S | re.M)
    if not m:
        fail("%s: no STATUS report with a telemetry line:\n%s" % (name, out[-3000:]))
    tasks = {}
    for line in m.group(1).strip().splitlines():
        f = line.split()
        if len(f) >= 6 and f[1].isdigit():
            tasks[f[0]] = {"rate": int(f[1]), "runs": int(f[4]), "misses": int(f[5])}
    tel = dict(re.findall(r"(\w+) (\d+)", m.group(2)))
    return tasks, {k: int(v) for k, v in tel.items()}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    args = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="tn_badcl_")
    rec = os.path.join(tmp, "drive.tnr")
    subprocess.run([os.path.join(args.bin, "tnav"), "log", "synth", rec, "--duration-s", "40"], check=True,
                   stdout=subprocess.DEVNULL)
    ref_out, _ = run_sim(args.bin, rec, None)
    ref_where = re.search(r"^where it was: .*$", ref_out, re.M).group(0)

    def never_reads(path):
        return os.open(path, os.O_RDWR | os.O_NOCTTY)  # held open until the run ends, never read

    def detached(path):
        fd = os.open(path, os.O_RDWR | os.O_NOCTTY)
        time.sleep(0.3)  # the run starts (paced: 40 s in 0.8 s), then the reader goes away mid-stream
        os.close(fd)
        return None

    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        dead_port = s.getsockname()[1]  # closed again: nobody listens there
    cases = [("pty never read", "PTY", never_reads, True, None), ("pty never opened", "PTY", None, None, None),
             ("pty detached", "PTY", detached, None, 50),
             ("udp nobody listens", "udp:127.0.0.1:%d" % dead_port, None, False, None)]
    for name, spec, on_pty, must_drop, speed in cases:
        out, wall = run_sim(args.bin, rec, spec, on_pty, speed)
        tasks, tel = parse_status(name, out)
        where = re.search(r"^where it was: .*$", out, re.M)
        for t, st in tasks.items():
            if st["misses"] != 0:
                fail("%s: task %s missed %d deadlines" % (name, t, st["misses"]))
        for t in ("accel_gyro", "array_decoder", "mechanization"):
            # STATUS runs at t = 36 s (+ up to 20 ms, the 50 Hz console): 200 Hz from t = 0, one run per 5 ms.
            if t not in tasks or abs(tasks[t]["runs"] - 200 * 36) > 10:
                fail("%s: %s ran %s times by t = 36 s, want %d" % (name, t, tasks.get(t), 200 * 36))
        if must_drop is True and tel.get("dropped_bytes", 0) == 0:
            fail("%s: no dropped bytes counted: %s" % (name, tel))
        if must_drop is False and (tel.get("dropped_bytes", 0) != 0 or tel.get("sent_bytes", 0) == 0):
            fail("%s: UDP should send everything: %s" % (name, tel))
        if where is None or where.group(0) != ref_where:
            fail("%s: the navigation differs:\n%s\n%s" % (name, where.group(0) if where else None, ref_where))
        print("%s: %.1f s wall, 0 misses, telemetry %s" % (name, wall, tel))
    shutil.rmtree(tmp, ignore_errors=True)
    print("1 passed, 0 failed")


if __name__ == "__main__":
    main()
