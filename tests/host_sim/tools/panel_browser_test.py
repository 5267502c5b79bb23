#!/usr/bin/python3
"""The instrument panel in a real browser (docs/panel.md): Debian's headless Chromium, driven through
chromium-driver by python3-selenium, opens `tnav panel --replay` on a synthetic drive and reads the displayed
values from the DOM; they must equal the solution `tetranav-sim --replay --out` wrote for the same time.

  replay   the values at a time during the replay and at its end (t = --duration-s) against the CSV rows of
           that time; a screenshot is saved (--screenshot)
  restart  the feed is stopped (page shows "disconnected") and started again on the same port with the same
           token ($TNAV_PANEL_TOKEN): the page reconnects by itself and shows the new replay's values, again
           equal to the CSV
  token    the page is opened at the URL tnav panel prints (http://127.0.0.1:PORT/?token=...); without the
           token it shows "no-token" and receives nothing
  serial   `tnav panel --serial` on a pty whose other end is tetranav-sim's console: the page shows what the
           unit's POS/ATT/AIR/CAL lines say, and "lost" once the unit goes away
  wind     a circuit flown in a known steady wind (tnav log synth --wind-ned-mps 3 -2 --pitot-scale 1.04, the
           generator of host_sim.ReplayWind) with AIR FUSION ON stored: `tnav panel --replay --settings` and
           `tnav panel --serial` on tetranav-sim's console show the wind's speed and the direction it blows from
           (numbers, and the arrow read from the canvas's pixels) within the stated tolerances of the generator's
           wind; a scripted unit on a pty whose AIR wind lines are good, then malformed (counted as bad lines,
           nothing else changes), then good again

Run by ctest (label once): panel_browser_test.py --tnav build/host/bin/tnav --sim build/host/bin/tetranav-sim
"""
import argparse
import csv
import math
import os
import pty
import secrets
import select
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import tty

try:
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
except ImportError:
    sys.exit("panel_browser_test: error: python3-selenium missing (toolchain/setup.sh installs it)")

DURATION_S = 60.0
PERIOD_S = 0.05  # --rate-hz 20: one message per CSV row
FIELDS = {  # DOM id -> (CSV column, tolerance of the data-value, decimals shown in the text)
    "t_s": ("t_s", 5e-4, 3),
    "lat": ("lat_deg", 1e-7, 6),
    "lon": ("lon_deg", 1e-7, 6),
    "alt": ("alt_m", 2e-3, 1),
    "vn": ("vn_mps", 2e-3, 2),
    "ve": ("ve_mps", 2e-3, 2),
    "vd": ("vd_mps", 2e-3, 2),
    "roll": ("roll_deg", 2e-3, 1),
    "pitch": ("pitch_deg", 2e-3, 1),
    "tas": ("tas_mps", 2e-3, 1),
    "cas": ("cas_mps", 2e-3, 1),
    "vs": ("vs_mps", 2e-3, 2),
    "oat": ("oat_c", 1e-2, 1),
    "gps_fix": ("gps_fix", 0, 0),
    "gps_sats": ("gps_sats", 0, 0),
    "gps_corrections": ("gps_corrections", 0, 0),
    "gps_rejected": ("gps_rejected", 0, 0),
    "innovation": ("pos_innovation_m", 2e-3, 2),
}
READ_JS = """
const ids = arguments[0], out = {};
for (const id of ids) { const e = document.getElementById(id);
  out[id] = e ? {text: e.textContent, value: e.dataset.value} : null; }
out.feed = document.getElementById('feed').dataset.state;
out.messages = Number(document.getElementById('messages').dataset.value);
return out;
"""
WIND_IDS = ["wind_from", "wind_speed", "wind_n", "wind_e", "wind_state", "bad_lines"]
IDS = list(FIELDS) + ["yaw", "true_heading", "cal", "aligned", "source", "path", "gs"] + WIND_IDS
# The wind arrow as drawn: the centroid of its colour (#0ff) on the wind canvas, relative to the centre.
ARROW_JS = """
const c = document.getElementById('wind'), w = c.width, h = c.height;
const d = c.getContext('2d').getImageData(0, 0, w, h).data;
let sx = 0, sy = 0, n = 0;
for (let y = 0; y < h; ++y) for (let x = 0; x < w; ++x) { const i = 4 * (y * w + x);
  if (d[i] < 90 && d[i + 1] > 180 && d[i + 2] > 180) { sx += x + 0.5; sy += y + 0.5; ++n; } }
return {n: n, dx: n ? sx / n - w / 2 : 0, dy: n ? sy / n - h / 2 : 0};
"""
# The generator's wind (the air mass velocity north, east) and what it means on the panel.
WIND_N, WIND_E = 3.0, -2.0
WIND_SPEED = math.hypot(WIND_N, WIND_E)  # 3.61 m/s
WIND_FROM_DEG = math.degrees(math.atan2(-WIND_E, -WIND_N)) % 360.0  # 146.3 deg: from the south-east
# Tolerances (host_sim.ReplayWind's bounds): the estimator's wind within 1 m/s per component after three
# circles (measured there: 0.05 m/s), so the speed within 1 m/s and the direction within asin(1/3.6) ~ 16 deg,
# taken as 15; the arrow's pixels (a 3 px line of anti-aliased canvas) within 4 deg of the number shown.
WIND_SPEED_TOL, WIND_DIR_TOL, ARROW_TOL = 1.0, 15.0, 4.0
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what, flush=True)


def run(cmd, **kw):
    r = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if r.returncode != 0:
        sys.exit("panel_browser_test: error: %s failed (%d): %s" % (cmd[0], r.returncode, r.stderr.strip()))
    return r


def start_panel(tnav, args, token=None):
    """Starts tnav panel; returns the process, its port and the URL it printed (the one to open)."""
    env = dict(os.environ)
    env.pop("TNAV_PANEL_TOKEN", None)
    if token:
        env["TNAV_PANEL_TOKEN"] = token
    p = subprocess.Popen([tnav, "panel"] + args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         env=env)
    line = p.stdout.readline()  # "panel: http://127.0.0.1:PORT/?token=T (...)"
    if "http://127.0.0.1:" not in line or "/?token=" not in line:
        p.kill()
        sys.exit("panel_browser_test: error: tnav panel did not start: %s %s" % (line, p.stderr.read()))
    url = line.split()[1]
    port = int(url.split("127.0.0.1:")[1].split("/")[0])
    if token:
        check(url.endswith("/?token=" + token), "printed URL %s carries TNAV_PANEL_TOKEN" % url)
    return p, port, url


def stop(p):
    if p.poll() is None:
        p.send_signal(signal.SIGTERM)
        try:
            p.wait(10)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


def wait_for(driver, cond, timeout_s, what):
    t0 = time.time()
    while time.time() - t0 < timeout_s:
        v = driver.execute_script(READ_JS, IDS)
        if cond(v):
            return v
        time.sleep(0.05)
    sys.exit("panel_browser_test: error: timed out waiting for %s (last: %s)" % (what, v))


def compare(v, rows, label):
    """The DOM values v (one atomic read) against the CSV row of the displayed time."""
    t = float(v["t_s"]["value"])
    row = rows.get(round(t, 3))
    check(row is not None, "%s: no CSV row at displayed t_s=%.3f" % (label, t))
    if row is None:
        return
    for dom_id, (col, tol, dec) in FIELDS.items():
        want = row[col]
        cell = v[dom_id]
        if want == "":
            check(cell["text"] == "--", "%s %s: expected '--', shown %r" % (label, dom_id, cell["text"]))
            continue
        want = float(want)
        if cell["value"] in ("", None) and dom_id in ("tas", "cas") and want == 0.0:
            continue  # airspeed not valid yet (below the pitot's threshold): the CSV writes 0, the page "--"
        if cell["value"] in ("", None):
            check(False, "%s %s: nothing shown, solution %s (t_s=%.3f)" % (label, dom_id, want, t))
            continue
        got = float(cell["value"])
        check(abs(got - want) <= tol + 1e-12,
              "%s %s: data-value %s, solution %s (t_s=%.3f)" % (label, dom_id, got, want, t))
        shown = cell["text"]
        if dom_id == "gps_fix":
            check(shown == {3: "3D", 2: "2D", 1: "no fix", 0: "none"}[int(want)], "%s gps_fix text %r" % (label, shown))
        else:
            # The text is the value rounded to `dec` decimals (one unit of the last decimal for the CSV's rounding).
            check(abs(float(shown) - want) <= 0.5 * 10 ** -dec + tol + 1e-9,
                  "%s %s: shown %r, solution %s" % (label, dom_id, shown, want))
    yaw = float(row["yaw_deg"]) % 360.0
    check(abs((float(v["yaw"]["value"]) - yaw + 180) % 360 - 180) <= 2e-3,
          "%s yaw %s vs %s" % (label, v["yaw"]["value"], yaw))
    th = float(row["true_heading_deg"])
    if th >= 0:
        check(abs(float(v["true_heading"]["value"]) - th) <= 2e-3, "%s compass %s vs %s" % (label, v["true_heading"]["value"], th))
    check(v["cal"]["value"] == "0" and "identity" in v["cal"]["text"], "%s calibration %r" % (label, v["cal"]))
    print("%s: t_s=%.3f lat=%s lon=%s roll=%s pitch=%s yaw=%s tas=%s match the solution" %
          (label, t, v["lat"]["text"], v["lon"]["text"], v["roll"]["text"], v["pitch"]["text"], v["yaw"]["text"],
           v["tas"]["text"]), flush=True)


def browser(profile):
    opts = webdriver.ChromeOptions()
    opts.binary_location = shutil.which("chromium") or "/usr/bin/chromium"
    for a in ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
              "--disable-background-networking", "--disable-component-update", "--disable-sync",
              "--disable-dev-shm-usage", "--window-size=960,640", "--user-data-dir=" + profile]:
        opts.add_argument(a)
    driver_path = shutil.which("chromedriver") or "/usr/bin/chromedriver"
    return webdriver.Chrome(service=Service(driver_path), options=opts)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--tnav", required=True)
    ap.add_argument("--sim", required=True)
    ap.add_argument("--screenshot", help="PNG to save the panel to (docs/images/panel.png for the docs)")
    ap.add_argument("--only", choices=["replay", "serial", "wind"], help="run one part only")
    a = ap.parse_args()
    work = tempfile.mkdtemp(prefix="tetranav_panel_")
    procs = []
    driver = None
    try:
        rec = os.path.join(work, "drive.tnr")
        nav = os.path.join(work, "nav.csv")
        run([a.tnav, "log", "synth", rec, "--duration-s", "70", "--seed", "5"])
        run([a.sim, "--replay", rec, "--out", nav, "--csv-period-s", str(PERIOD_S), "--duration-s", str(DURATION_S)],
            stdin=subprocess.DEVNULL)
        with open(nav) as f:
            rows = {round(float(r["t_s"]), 3): r for r in csv.DictReader(f)}
        driver = browser(os.path.join(work, "profile"))

        if a.only in (None, "replay"):
            token = secrets.token_hex(16)  # one token for both starts: the open page reconnects after a restart
            p, port, url = start_panel(a.tnav, ["--replay", rec, "--speed", "8", "--duration-s", str(DURATION_S),
                                                "--port", "0", "--rate-hz", "20"], token)
            procs.append(p)
            # Without the token the page says so and gets no feed.
            driver.get("http://127.0.0.1:%d/" % port)
            v = wait_for(driver, lambda v: v["feed"] == "no-token", 10, "the page without a token")
            check(v["messages"] == 0 and v["lat"]["text"] in ("", "--"), "no data without the token: %s" % v)
            driver.get(url)
            # During the replay, once the drive is under way (GPS-aided, moving).
            v = wait_for(driver, lambda v: v["feed"] == "live" and v["t_s"]["value"] and float(v["t_s"]["value"]) >= 35,
                         60, "t_s >= 35 s")
            compare(v, rows, "live")
            v = wait_for(driver, lambda v: v["feed"] == "ended", 60, "the end of the replay")
            check(abs(float(v["t_s"]["value"]) - DURATION_S) < 1e-6, "end t_s %s" % v["t_s"]["value"])
            compare(v, rows, "ended")
            check(float(v["path"]["value"]) > 100, "track path length %s m" % v["path"]["value"])
            arrow = driver.execute_script(ARROW_JS)
            check(v["wind_from"]["text"] == "--" and "no estimate" in v["wind_state"]["text"] and arrow["n"] == 0,
                  "without the airspeed update no wind is shown: %s %s" % (v["wind_state"], arrow))
            if a.screenshot:
                os.makedirs(os.path.dirname(os.path.abspath(a.screenshot)), exist_ok=True)
                driver.save_screenshot(a.screenshot)
                print("screenshot:", a.screenshot, os.path.getsize(a.screenshot), "bytes")

            # Feed restarted: stop the server, the page must notice and reconnect to the new one by itself.
            stop(p)
            wait_for(driver, lambda v: v["feed"] == "disconnected", 20, "the page to see the feed drop")
            seen = driver.execute_script(READ_JS, IDS)["messages"]
            p, _, _ = start_panel(a.tnav, ["--replay", rec, "--speed", "8", "--duration-s", str(DURATION_S),
                                           "--port", str(port), "--rate-hz", "20"], token)
            procs.append(p)
            v = wait_for(driver, lambda v: v["feed"] == "live" and v["messages"] > seen + 20 and
                         float(v["t_s"]["value"]) >= 36, 60, "the page to reconnect")
            check(float(v["t_s"]["value"]) < DURATION_S, "after the restart the page shows the new replay")
            compare(v, rows, "reconnected")
            stop(p)

        if a.only in (None, "serial"):
            serial_part(a, driver, rows, procs, rec)
        if a.only in (None, "wind"):
            wind_part(a, driver, procs, work)
    finally:
        if driver is not None:
            driver.quit()
        for p in procs:
            stop(p)
        shutil.rmtree(work, ignore_errors=True)
    if failures:
        print("%d failures" % len(failures))
        return 1
    print("panel_browser_test: all checks passed")
    return 0


def serial_part(a, driver, rows, procs, rec):
    """A unit on a pty: tetranav-sim replaying the drive with its console on the master side (each console
    line advances it 0.25 s), tnav panel --serial on the slave side."""
    master, slave = pty.openpty()
    tty.setraw(slave)
    dev = os.ttyname(slave)
    sim = subprocess.Popen([a.sim, "--replay", rec, "--line-gap-s", "0.25"], stdin=master, stdout=master,
                           stderr=subprocess.DEVNULL)
    procs.append(sim)
    p, _, url = start_panel(a.tnav, ["--serial", dev, "--port", "0", "--rate-hz", "5"])
    procs.append(p)
    driver.get(url)
    # Once the unit drives (ground speed above 3 m/s), with CAL and STATUS answers seen.
    v = wait_for(driver, lambda v: v["feed"] == "live" and v["gs"]["value"] not in ("", None) and
                 float(v["gs"]["value"]) > 3 and v["cal"]["value"] not in ("", None) and
                 v["t_s"]["value"] not in ("", None), 90, "the unit's POS, CAL and STATUS lines while it drives")
    check(v["source"]["text"] == "serial", "source %r" % v["source"]["text"])
    check(v["cal"]["value"] == "0" and "identity" in v["cal"]["text"], "serial calibration %r" % v["cal"])
    check(v["aligned"]["text"] == "yes", "aligned %r" % v["aligned"]["text"])
    check(v["gps_fix"]["text"] == "3D", "gps fix %r" % v["gps_fix"]["text"])
    # The shown position lies on the solution's track (POS prints 6 decimals: 0.1 m; the unit runs on).
    lat, lon = float(v["lat"]["value"]), float(v["lon"]["value"])
    near = min(((float(r["lat_deg"]) - lat) * 111320) ** 2 + ((float(r["lon_deg"]) - lon) * 111320 * 0.61) ** 2
               for r in rows.values() if r["aligned"] == "1")
    check(near ** 0.5 < 1.0, "serial position %.6f %.6f is %.2f m from the solution track" % (lat, lon, near ** 0.5))
    print("serial: t_s=%s lat=%s lon=%s (%.2f m from the track) cal=%r" %
          (v["t_s"]["text"], v["lat"]["text"], v["lon"]["text"], near ** 0.5, v["cal"]["text"]), flush=True)
    stop(sim)
    os.close(master)
    wait_for(driver, lambda v: v["feed"] == "lost", 20, "the page to show the unit lost")
    print("serial: unit gone -> feed lost", flush=True)
    stop(p)
    os.close(slave)


def angle_diff(a, b):
    return abs((a - b + 180.0) % 360.0 - 180.0)


def check_wind(driver, v, label, want_from, want_speed, dir_tol, speed_tol):
    """The wind numbers and arrow on the page against the expected wind."""
    if v["wind_from"]["value"] in ("", None) or v["wind_speed"]["value"] in ("", None):
        check(False, "%s: no wind shown (%s)" % (label, v["wind_state"]))
        return
    shown_from, shown_speed = float(v["wind_from"]["value"]), float(v["wind_speed"]["value"])
    check(angle_diff(shown_from, want_from) <= dir_tol,
          "%s wind from %.1f deg, expected %.1f +- %.1f" % (label, shown_from, want_from, dir_tol))
    check(abs(shown_speed - want_speed) <= speed_tol,
          "%s wind speed %.2f m/s, expected %.2f +- %.2f" % (label, shown_speed, want_speed, speed_tol))
    check(abs(float(v["wind_from"]["text"]) - shown_from) <= 0.5 + 1e-9 and
          abs(float(v["wind_speed"]["text"]) - shown_speed) <= 0.05 + 1e-9, "%s wind text %s" % (label, v))
    arrow = driver.execute_script(ARROW_JS)
    arrow_from = math.degrees(math.atan2(arrow["dx"], -arrow["dy"])) % 360.0  # screen y grows down
    check(arrow["n"] > 30, "%s: no wind arrow drawn (%s)" % (label, arrow))
    check(angle_diff(arrow_from, shown_from) <= ARROW_TOL,
          "%s arrow drawn from %.1f deg, number %.1f" % (label, arrow_from, shown_from))
    check(angle_diff(arrow_from, want_from) <= dir_tol + ARROW_TOL,
          "%s arrow drawn from %.1f deg, expected %.1f" % (label, arrow_from, want_from))
    print("%s: wind from %s deg at %s m/s (arrow from %.1f deg, %d px); expected %.1f deg at %.2f m/s" %
          (label, v["wind_from"]["text"], v["wind_speed"]["text"], arrow_from, arrow["n"], want_from, want_speed),
          flush=True)


def wind_part(a, driver, procs, work):
    """The panel's wind on a circuit in a known wind: replay, the real unit's console, a scripted unit."""
    rec = os.path.join(work, "wind.tnr")
    settings = os.path.join(work, "settings.bin")
    run([a.tnav, "log", "synth", rec, "--duration-s", "240", "--seed", "11", "--wind-ned-mps", str(WIND_N),
         str(WIND_E), "--pitot-scale", "1.04"])
    r = run([a.sim, "--replay", rec, "--settings", settings, "--duration-s", "2"], input="AIR FUSION ON SCALE\n")
    check("AIR fusion ON scale 1 sideslip 0 stored" in r.stdout, "AIR FUSION stored: %r" % r.stdout[-200:])
    p, _, url = start_panel(a.tnav, ["--replay", rec, "--settings", settings, "--speed", "0", "--port", "0"])
    procs.append(p)
    driver.get(url)
    v = wait_for(driver, lambda v: v["feed"] == "ended", 120, "the end of the windy replay")
    check(v["wind_state"]["text"] == "estimated", "replay wind state %r" % v["wind_state"]["text"])
    check_wind(driver, v, "wind replay", WIND_FROM_DEG, WIND_SPEED, WIND_DIR_TOL, WIND_SPEED_TOL)
    if a.screenshot:
        driver.save_screenshot(a.screenshot.replace(".png", "_wind.png"))
    stop(p)

    # The real unit's console (tetranav-sim with the same stored setting): AIR's wind line.
    master, slave = pty.openpty()
    tty.setraw(slave)
    sim = subprocess.Popen([a.sim, "--replay", rec, "--settings", settings, "--line-gap-s", "2"], stdin=master,
                           stdout=master, stderr=subprocess.DEVNULL)
    procs.append(sim)
    p, _, url = start_panel(a.tnav, ["--serial", os.ttyname(slave), "--port", "0", "--rate-hz", "5"])
    procs.append(p)
    driver.get(url)
    v = wait_for(driver, lambda v: v["feed"] == "live" and v["t_s"]["value"] not in ("", None) and
                 float(v["t_s"]["value"]) >= 200 and v["wind_from"]["value"] not in ("", None), 120,
                 "the unit's AIR wind line after three circles")
    check(v["bad_lines"]["value"] == "0", "the unit's own lines all parse: bad lines %s" % v["bad_lines"]["value"])
    check_wind(driver, v, "wind serial (unit)", WIND_FROM_DEG, WIND_SPEED, WIND_DIR_TOL, WIND_SPEED_TOL)
    stop(sim)
    stop(p)
    os.close(master)
    os.close(slave)
    scripted_wind_part(a, driver, procs)


def wind_line(n, e, speed=None, from_deg=None):
    """AIR's wind line as the unit prints it (firmware/app/nav/air_fusion.cpp WriteWind)."""
    speed = math.hypot(n, e) if speed is None else speed
    from_deg = math.degrees(math.atan2(-e, -n)) % 360.0 if from_deg is None else from_deg
    return ("AIR wind_n_mps %.2f wind_e_mps %.2f wind_speed_mps %.2f wind_from_deg %.1f wind_std_mps 0.20 0.21 "
            "airspeed_scale 1.0400 scale_std 0.0060 held 0" % (n, e, speed, from_deg))


def scripted_wind_part(a, driver, procs):
    """A scripted unit on a pty answers the panel's polls; its AIR wind line is good, then malformed (three
    kinds), then good with another wind."""
    master, slave = pty.openpty()
    tty.setraw(slave)
    p, _, url = start_panel(a.tnav, ["--serial", os.ttyname(slave), "--port", "0", "--rate-hz", "5"])
    procs.append(p)
    driver.get(url)
    bad = [wind_line(3, -2, speed=9.99),                        # speed not the length of its components
           wind_line(3, -2, from_deg=400),                      # direction out of range
           wind_line(3, -2).replace(" held 0", " held")]        # truncated
    phases = [(wind_line(3, -2), 0), (bad[0], 1), (bad[1], 2), (bad[2], 3), (wind_line(-4, 0), 3)]
    pending = b""
    for line, want_bad in phases:
        pending = answer_air_poll(master, pending, line)
        if line in bad:  # counted once, and nothing else changes
            v = wait_for(driver, lambda v: v["bad_lines"]["value"] == str(want_bad), 10,
                         "bad lines %d after %r" % (want_bad, line))
            check(v["wind_n"]["value"] == "3" and v["wind_from"]["value"] == "146.3",
                  "a malformed wind line changed the wind: %s" % v)
            continue
        n, e = (3.0, -2.0) if want_bad == 0 else (-4.0, 0.0)
        v = wait_for(driver, lambda v: v["wind_n"]["value"] not in ("", None) and
                     abs(float(v["wind_n"]["value"]) - n) < 1e-6, 10, "the scripted wind %g %g" % (n, e))
        check(v["bad_lines"]["value"] == str(want_bad), "bad lines %s, expected %d" % (v["bad_lines"]["value"], want_bad))
        # The line prints 0.01 m/s and 0.1 deg: the expectation is the wind the line was made from.
        check_wind(driver, v, "wind serial (scripted %g, %g)" % (n, e), math.degrees(math.atan2(-e, -n)) % 360.0,
                   math.hypot(n, e), 0.06, 0.006)
    print("serial: malformed AIR wind lines counted (%s), nothing else changed" % v["bad_lines"]["value"],
          flush=True)
    stop(p)
    os.close(master)
    os.close(slave)


def answer_air_poll(master, pending, line):
    """Waits (up to 10 s) for the panel's next AIR poll on the pty and answers it with AIR's first line and
    `line`; the panel's other polls get no answer. Returns the unread rest of what the panel typed."""
    t0 = time.time()
    while b"AIR\r\n" not in pending:
        if time.time() - t0 > 10:
            sys.exit("panel_browser_test: error: no AIR poll from tnav panel --serial")
        if select.select([master], [], [], 0.05)[0]:
            pending += os.read(master, 4096)
    pending = pending.split(b"AIR\r\n", 1)[1]
    os.write(master, ("AIR valid 1 pressure_alt_m 65.7 baro_alt_m 65.7 qnh_hpa 1013.25 vs_mps 0.50 airspeed_valid 1 "
                      "cas_mps 9.21 tas_mps 9.25 mach 0.027 oat_c 14.6 rh_pct 45.0 imu_temp_c 30.0\r\n" + line +
                      "\r\n").encode())
    return pending


if __name__ == "__main__":
    sys.exit(main())
