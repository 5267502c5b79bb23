// gpsd reference reader and fix comparison shared by the parser test (tests/drivers/nmea/test_nmea_gpsd.cpp)
// and the `tnav nmea` end-to-end test (tests/host_sim/tools/test_tnav_nmea.cpp). Independent of the code
// under test: it reads gpsd's own decoded output (.chk: the capture's lines interleaved with gpsd's JSON
// reports) and compares.
//
// How gpsd reports (gpsd 3.2x driver_nmea0183.c + libgpsd_core.c): it merges the sentences of a reporting
// cycle into one fix and emits a TPV when it believes the cycle ended; with an unknown cycle end it may emit
// a TPV after several sentences of one cycle, each one a more complete version of the same fix. The
// authoritative gpsd fix of a cycle is therefore the LAST TPV carrying that time of day. TPVs without a time
// (before gpsd knows the date) are checked by position and mode.
#pragma once

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace tn_test {

/// One fix, as gpsd printed it or as the code under test produced it. Missing fields have has_* false.
struct RefFix {
  int line = 0;  ///< line in the .chk (1-based) or index in our output
  bool has_time = false;
  long tod_ms = 0;
  int mode = 0;
  bool has_pos = false;
  double lat = 0, lon = 0;
  bool has_alt = false;
  double alt = 0;
  bool has_speed = false;
  double speed = 0;
  bool has_track = false;
  double track = 0;
};

/// Value of "key": in a flat JSON object line; returns false when absent or null.
inline bool JsonNumber(const std::string& line, const char* key, double& v) {
  const std::string k = std::string("\"") + key + "\":";
  const auto pos = line.find(k);
  if (pos == std::string::npos) return false;
  const char* p = line.c_str() + pos + k.size();
  if (std::strncmp(p, "null", 4) == 0) return false;
  char* end = nullptr;
  v = std::strtod(p, &end);
  return end != p;
}

inline bool JsonString(const std::string& line, const char* key, std::string& v) {
  const std::string k = std::string("\"") + key + "\":\"";
  const auto pos = line.find(k);
  if (pos == std::string::npos) return false;
  const auto end = line.find('"', pos + k.size());
  if (end == std::string::npos) return false;
  v = line.substr(pos + k.size(), end - pos - k.size());
  return true;
}

/// "YYYY-MM-DDThh:mm:ss.sssZ" or "hh:mm:ss.sss" -> ms of day (the date is ignored: gpsd's test harness shifts
/// it).
inline bool TodFromIso(const std::string& s, long& tod_ms) {
  const auto t = s.find('T');
  const std::string hms = t == std::string::npos ? s : s.substr(t + 1);
  int h = 0, m = 0;
  double sec = 0;
  if (std::sscanf(hms.c_str(), "%d:%d:%lf", &h, &m, &sec) != 3) return false;
  tod_ms = (h * 60L + m) * 60000L + std::lround(sec * 1000.0);
  return true;
}

/// Fields common to gpsd's TPV and `tnav nmea --json` are read by the caller-chosen keys.
inline RefFix FixFromJson(const std::string& line, bool gpsd_keys) {
  RefFix f;
  std::string iso;
  if (gpsd_keys) {
    f.has_time = JsonString(line, "time", iso) && TodFromIso(iso, f.tod_ms);
  } else {
    f.has_time = JsonString(line, "tod", iso) && TodFromIso(iso, f.tod_ms);
  }
  double mode = 0;
  if (JsonNumber(line, "mode", mode)) f.mode = static_cast<int>(mode);
  f.has_pos = JsonNumber(line, gpsd_keys ? "lat" : "lat_deg", f.lat) &&
              JsonNumber(line, gpsd_keys ? "lon" : "lon_deg", f.lon);
  if (gpsd_keys) {
    // gpsd >= 3.20 prints altMSL (and alt = altMSL); older ones only alt.
    f.has_alt = JsonNumber(line, "altMSL", f.alt) || JsonNumber(line, "alt", f.alt);
  } else {
    f.has_alt = JsonNumber(line, "alt_msl_m", f.alt);
  }
  f.has_speed = JsonNumber(line, gpsd_keys ? "speed" : "speed_mps", f.speed);
  f.has_track = JsonNumber(line, gpsd_keys ? "track" : "track_deg", f.track);
  return f;
}

/// gpsd's TPV reports in a .chk file, in order.
inline std::vector<RefFix> LoadGpsdTpvs(const std::string& chk_path) {
  std::vector<RefFix> out;
  std::ifstream in(chk_path);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.rfind("{\"class\":\"TPV\"", 0) != 0) continue;
    RefFix f = FixFromJson(line, true);
    f.line = n;
    out.push_back(f);
  }
  return out;
}

/// Time-of-day keys of the sentences in the capture whose cycle had a receiver-reported speed (RMC with a
/// speed field and status A, or a VTG with a speed after a time-stamped sentence). gpsd fills the speed of
/// cycles without one from the position change; the parser deliberately does not (docs/gps.md).
inline std::map<long, bool> CyclesWithReceiverSpeed(const std::string& log_path) {
  std::map<long, bool> out;
  std::ifstream in(log_path);
  std::string line;
  long cur = -1;
  while (std::getline(in, line)) {
    if (line.size() < 7 || line[0] != '$') continue;
    std::vector<std::string> f;
    std::stringstream ss(line.substr(0, line.find('*')));
    std::string item;
    while (std::getline(ss, item, ',')) f.push_back(item);
    const std::string type = f[0].substr(3);
    auto tod = [](const std::string& t, long& ms) {
      if (t.size() < 6) return false;
      ms = (std::stol(t.substr(0, 2)) * 60 + std::stol(t.substr(2, 2))) * 60000L +
           std::lround(std::stod(t.substr(4)) * 1000.0);
      return true;
    };
    long ms = 0;
    if (type == "GGA" && f.size() > 1 && tod(f[1], ms)) cur = ms;
    if (type == "GLL" && f.size() > 5 && tod(f[5], ms)) cur = ms;
    if (type == "RMC" && f.size() > 7 && tod(f[1], ms)) {
      cur = ms;
      if (f[2] == "A" && !f[7].empty()) out[cur] = true;
    }
    if (type == "VTG" && cur >= 0 && f.size() > 5 && (!f[5].empty() || (f.size() > 7 && !f[7].empty()))) {
      out[cur] = true;
    }
  }
  return out;
}

struct Comparison {
  int gpsd_tpvs = 0;
  int gpsd_cycles = 0;     ///< distinct times of day gpsd reported
  int matched_cycles = 0;  ///< of those, cycles whose every field matched
  int timeless_checked = 0;
  int our_fixes = 0;
  int our_unreported = 0;  ///< our cycles gpsd did not report with a time (see docs/gps.md)
  int speed_from_gpsd_model = 0;
  std::vector<std::string> errors;
};

/// Compares our fixes with gpsd's. Tolerances: half a unit in gpsd's last printed digit (lat/lon 9 decimals,
/// alt 4, speed 3, track 4) plus our own print rounding and float resolution.
inline Comparison CompareWithGpsd(const std::vector<RefFix>& gpsd, const std::vector<RefFix>& ours,
                                  const std::map<long, bool>& receiver_speed) {
  Comparison c;
  c.gpsd_tpvs = static_cast<int>(gpsd.size());
  c.our_fixes = static_cast<int>(ours.size());
  std::map<long, RefFix> last;  // time of day -> last gpsd TPV with that time
  for (const RefFix& g : gpsd) {
    if (g.has_time) last[g.tod_ms] = g;
  }
  c.gpsd_cycles = static_cast<int>(last.size());
  std::map<long, const RefFix*> mine;
  for (const RefFix& o : ours) {
    if (!o.has_time) {
      c.errors.push_back("our fix without a time of day");
      continue;
    }
    if (mine.count(o.tod_ms)) c.errors.push_back("two fixes for one time of day " + std::to_string(o.tod_ms));
    mine[o.tod_ms] = &o;
  }
  auto close = [](double a, double b, double tol) { return std::fabs(a - b) <= tol; };
  for (const auto& [tod, g] : last) {
    const std::string where =
        "gpsd TPV at .chk line " + std::to_string(g.line) + " (tod " + std::to_string(tod) + " ms): ";
    auto it = mine.find(tod);
    if (it == mine.end()) {
      c.errors.push_back(where + "no fix with this time");
      continue;
    }
    const RefFix& o = *it->second;
    const std::size_t before = c.errors.size();
    if (o.mode != g.mode) {
      c.errors.push_back(where + "mode " + std::to_string(o.mode) + " vs gpsd " + std::to_string(g.mode));
    }
    auto field = [&](const char* name, bool gh, double gv, bool oh, double ov, double tol) {
      if (gh != oh) {
        c.errors.push_back(where + name + (gh ? " missing" : " present but gpsd has none"));
      } else if (gh && !close(gv, ov, tol)) {
        char buf[128];
        std::snprintf(buf, sizeof buf, "%s %.10g vs gpsd %.10g", name, ov, gv);
        c.errors.push_back(where + buf);
      }
    };
    field("lat", g.has_pos, g.lat, o.has_pos, o.lat, 1.1e-9);
    field("lon", g.has_pos, g.lon, o.has_pos, o.lon, 1.1e-9);
    field("alt", g.has_alt, g.alt, o.has_alt, o.alt, 1.2e-3);
    if (g.has_speed && !o.has_speed && receiver_speed.count(tod) == 0) {
      ++c.speed_from_gpsd_model;  // gpsd's speed from position differences; the receiver sent none
    } else {
      field("speed", g.has_speed, g.speed, o.has_speed, o.speed, 1.2e-3);
    }
    field("track", g.has_track, g.track, o.has_track, o.track, 1.2e-3);
    if (c.errors.size() == before) ++c.matched_cycles;
  }
  // TPVs without a time: gpsd reported the cycle before it knew the date; the same cycle is in our output.
  // A time-less TPV without a position (gpsd's report of a GSA or an invalid GGA before the first dated
  // cycle) carries no fix: there is nothing to reproduce but a mode, and the parser reports no cycle without
  // a time.
  for (const RefFix& g : gpsd) {
    if (g.has_time || !g.has_pos) continue;
    ++c.timeless_checked;
    bool found = false;
    for (const RefFix& o : ours) {
      if (o.mode != g.mode || o.has_pos != g.has_pos) continue;
      if (g.has_pos && !(close(o.lat, g.lat, 1.1e-9) && close(o.lon, g.lon, 1.1e-9))) continue;
      if (g.has_alt && !(o.has_alt && close(o.alt, g.alt, 1.2e-3))) continue;
      found = true;
      break;
    }
    if (!found)
      c.errors.push_back("gpsd time-less TPV at .chk line " + std::to_string(g.line) + " not reproduced");
  }
  for (const auto& [tod, o] : mine) {
    if (last.count(tod) == 0) ++c.our_unreported;
  }
  return c;
}

}  // namespace tn_test
