// tnav ins: GNSS/INS post-processing with the unit's estimator (math/ins), and `tnav ins score` against a
// truth. Inputs stream line by line (memory does not grow with the files); every bad line stops the run with
// the file and line named. This file holds the command line and the score; loading is tnav_ins_io.hpp (and
// tnav_ins_tnr.hpp for a recording), running tnav_ins_engine.hpp, writing tnav_ins_write.hpp.
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <map>
#include <string>
#include <type_traits>
#include <vector>

#include "host_sim/flightlog/flight_import.hpp"
#include "host_sim/host_io.hpp"
#include "host_sim/tools/csv_util.hpp"
#include "host_sim/tools/tnav_command.hpp"
#include "host_sim/tools/tnav_ins_engine.hpp"
#include "host_sim/tools/tnav_ins_input.hpp"
#include "host_sim/tools/tnav_ins_io.hpp"
#include "host_sim/tools/tnav_ins_smooth.hpp"
#include "host_sim/tools/tnav_ins_tnr.hpp"
#include "math/geodesy.hpp"
#include "math/ins/ins_filter.hpp"
#include "math/numeric.hpp"
#include "math/rotation.hpp"
#include "math/units.hpp"

// The attitude-only path on the BROAD trials lives in tnav_ins_broad.{hpp,cpp} (written separately); until
// that file exists `--imu-format broad` and `ins score --broad` are reported as unsupported.
#if __has_include("tnav_ins_broad.hpp")
#include "tnav_ins_broad.hpp"
#include "tnav_ins_broad_cv.hpp"
#define TNAV_INS_HAVE_BROAD 1
#endif

namespace {

namespace ins = tn::math::ins;
using tn::host::tools::InsRow;
using tn::math::kRadPerDeg;
using tn::math::kStandardGravity_mps2;
namespace input = tn::host::tools::ins_input;

void Usage(std::FILE* out) {
  std::fprintf(
      out,
      "usage: tnav ins --imu FILE [--gnss FILE] [--mag FILE] [--baro FILE] --out FILE.nav\n"
      "                [--imu-format i2nav|broad] [--imu-frame frd|flu] [--imu-rate-hz HZ]\n"
      "                [--arw-deg-rt-h A] [--vrw-mps-rt-h V] [--gyro-bias-std-deg-h G] "
      "[--accel-bias-std-mgal B]\n"
      "                [--bias-corr-time-s T] [--gyro-bias-init-deg-h X,Y,Z] [--gyro-bias-init-std-deg-h S]\n"
      "                [--accel-bias-init-mps2 X,Y,Z] [--accel-bias-init-std-mgal S] [--lever-arm-m X,Y,Z]\n"
      "                [--init-lla-deg-m LAT,LON,H --init-vel-ned-mps VN,VE,VD --init-att-deg "
      "ROLL,PITCH,YAW]\n"
      "                [--start-s T0] [--end-s T1] [--gnss-outages FILE] [--nhc] [--no-still] [--float]\n"
      "                [--scale-factors [--gyro-scale-init-std-ppm S] [--accel-scale-init-std-ppm S]]\n"
      "                [--smooth] [--params unit|consumer [--array-aiding on|off]] [--airspeed FILE "
      "[--airspeed-scale-state] [--sideslip]]\n"
      "                [--date YYYY-MM-DD] [--declination-deg D] [--gnss-latency-s S|auto]\n"
      "                [--adapt-noise on|off] [--noise-scale-max X] [--adapt-after N]\n"
      "                [--bias-hold off|on|SIGMAS]\n"
      "                [--config FILE.json] [--json]\n"
      "       tnav ins --log FLIGHT --out FILE.nav [--no-mag] [options above but --imu/--gnss/--mag/--baro]\n"
      "       tnav ins score SOLUTION.nav TRUTH.nav [--skip-s S] [--outages FILE] [--json]\n"
      "       tnav ins broad-cv DIR [--grid full|axes] [--json]   (BROAD cross-validation)\n"
      "\n"
      "Inputs (text, blanks or commas, '#' comments; times in s, strictly increasing):\n"
      "  IMU   t dthx dthy dthz dvx dvy dvz   increments (rad, m/s) over the interval ending at t\n"
      "  GNSS  t lat lon h sigN sigE sigD [vN vE vD sigvN sigvE sigvD]   (deg, m, m/s; 7 or 13 columns)\n"
      "  mag   t mx my mz  (uT, body)        baro  t height_m\n"
      "  airspeed  t ias_mps diff_pressure_pa   (tnav log import's airspeed.txt)\n"
      "  or --imu FILE.tnr: a tetranav recording (array + gyros decoded as on the unit, its GPS NMEA,\n"
      "  magnetometer and barometer; no --gnss/--mag/--baro then).\n"
      "Output FILE.nav, one row per IMU sample: week t lat_deg lon_deg h_m vN vE vD roll_deg pitch_deg "
      "yaw_deg\n"
      "(NaN while unknown), FILE.nav.std (1-sigma: N E D m, vN vE vD m/s, roll pitch yaw deg) and "
      "FILE.nav.err\n"
      "(gyro bias deg/h xyz, accel bias mGal xyz, baro bias m; with --scale-factors then gyro scale ppm xyz "
      "and\n"
      "accel scale ppm xyz).\n"
      "--scale-factors: 22 error states, + per-axis gyro and accelerometer scale factors (measured =\n"
      "(1 + k) true + bias; random constants with a prior 1-sigma of 5000 ppm unless given; "
      "docs/estimator.md).\n"
      "--airspeed: 19 error states, + wind north/east and the airspeed scale k; the IAS column taken as CAS "
      "and\n"
      "turned into TAS by the air-data library with the static pressure and temperature of the standard\n"
      "atmosphere at the barometric height (sea level without --baro); TAS = k |v - wind| fused above 5 "
      "m/s,\n"
      "the wind held while GNSS is lost. --airspeed-scale-state learns k (else k = 1), --sideslip adds zero\n"
      "lateral airspeed (fixed wing). FILE.nav.err then ends in wind_n_mps wind_e_mps airspeed_scale; "
      "double\n"
      "only, not with --scale-factors, --smooth or a .tnr (docs/estimator.md, \"Airspeed and wind\").\n"
      "Noise defaults: a consumer MEMS IMU (docs/estimator.md). Without the three --init-* the filter "
      "aligns\n"
      "itself (static levelling + magnetometer heading, or GNSS track once moving). --config takes the same "
      "keys\n"
      "as JSON (flag names without the leading dashes, '-' or '_'); flags win. --float runs the target's "
      "float\n"
      "build of the filter. --imu-format broad: see the attitude-only tool (docs/estimator.md).\n"
      "A still detector on the IMU stream feeds zero-velocity/zero-rate updates; --no-still turns it off.\n"
      "--adapt-noise on|off: the consistency monitor's noise adaptation (default on; its bound\n"
      "--noise-scale-max, default 30, and persistence --adapt-after, default 300 updates); --bias-hold "
      "off|on|K:\n"
      "hold a bias estimate at K sigmas of its stated figures (on = 5; default off; docs/estimator.md).\n"
      "--smooth: forward filter, then a Rauch-Tung-Striebel backward pass over the whole file (double only;\n"
      "scratch files in $TMPDIR or /tmp, about 7 kB per measurement epoch): every row then uses past and "
      "future data.\n"
      "score: rows from --skip-s (default 30) s after the solution's first row, truth interpolated at the\n"
      "solution's times; with --outages the max horizontal error inside each window and their RMS (a window\n"
      "without solution rows is \"no data\", null in --json, and left out of the RMS).\n"
      "--log FLIGHT: an ArduPilot DataFlash log (.bin/.log) imported as `tnav log import` does (IMU, GNSS at "
      "log\n"
      "time, baro; docs/flight_logs.md), run, the onboard solution written to FILE.nav.onboard.nav and the\n"
      "solution scored against it as `ins score` does (with --json: the run's line, then the score's line).\n"
      "--params: the parameter set (docs/estimator.md, \"The front end\"): unit (the default for a .tnr: "
      "the\n"
      "unit's estimator, float, as tetranav-sim --replay) or consumer (text sets; double). Without\n"
      "--imu-rate-hz the IMU rate is taken from the data; a rate the data contradicts is an error.\n"
      "--mag on a text set: the heading is referred to true north by the field model (WMM2025, IGRF-14 "
      "before\n"
      "2025) at the first GNSS fix on the flight's date (--date, else the date or GPS week in the meta.json\n"
      "beside the GNSS file, else the week column of the reference.nav there, else the model's epoch "
      "2025.0);\n"
      "--declination-deg replaces the model's declination. Once aligned, a sample steers the heading only "
      "when\n"
      "its strength is within 10 %% and its dip within 5 deg of the model's (none for 5 s after one that is "
      "not).\n"
      "--gnss-latency-s: the GNSS stamps are late by S s (auto: estimated from the data in a first pass, "
      "the\n"
      "GNSS velocity's changes against the IMU's over lags 0..0.6 s); each fix is fused at its time of\n"
      "validity (docs/estimator.md, \"GNSS latency\"). --log uses the log's magnetometer (--no-mag: not) "
      "and\n"
      "auto. Without --json both are reported on stderr after the run.\n"
      "Exit status: 0 ok, 1 bad input data (file and line named), 2 bad arguments.\n");
}

// Loading, running and writing (tnav_ins_io.hpp, tnav_ins_engine.hpp, tnav_ins_write.hpp).
using namespace tn::host::tools::ins_io;  // NOLINT(google-build-using-namespace): this file is their one user

// ------------------------------------------------------------------------------------------------ arguments
// The options and their kinds: host_sim/tools/tnav_ins_input.hpp (shared with --config and the fuzzer).
bool TakesValue(const input::OptionSpec& f) { return f.kind != input::Kind::kSwitch; }

// --config: strict JSON with typed keys (tnav_ins_input.hpp); switches set to false are left out.
bool ReadConfig(const std::string& path, Options* opts, std::string* err) {
  std::vector<input::ConfigEntry> entries;
  if (!input::ReadConfigFile(path, &entries, err)) return false;
  for (const input::ConfigEntry& e : entries) {
    if (TakesValue(*input::FindOption(e.flag))) {
      (*opts)[e.flag] = e.value;
    } else if (e.value == "true") {
      (*opts)[e.flag] = "1";
    }
  }
  return true;
}

// ------------------------------------------------------------------------------------------------ score
struct NavRow {
  double t = 0, lat = 0, lon = 0, h = 0, v[3] = {}, att[3] = {};
  bool has_pos = true, has_vel = true, has_att = true;  // the column groups that are finite
};

// A .nav reader. A solution's rows with NaN (before alignment) are skipped; a truth's row is kept when any
// of its column groups (position, velocity, attitude) is finite, and says which (a truth of GNSS fixes has
// no attitude).
class NavReader {
 public:
  bool Open(const std::string& path, const char* what, std::string* err, bool groups = false) {
    groups_ = groups;
    return in_.Open(path, what, err, /*allow_nan=*/true);
  }
  bool Next(NavRow* row, std::string* err) {
    std::vector<double>& v = row_;  // a member: no allocation per row
    while (in_.Next(&v)) {
      if (v.size() != 11) {
        *err = in_.Where() + "expected 11 columns (week t lat lon h vN vE vD roll pitch yaw), got " +
               std::to_string(v.size());
        return false;
      }
      if (!(v[1] > last_t_s_)) {
        *err = in_.Where() + "time not increasing";
        return false;
      }
      last_t_s_ = v[1];
      auto finite = [&](int from, int n) {
        for (int k = from; k < from + n; ++k) {
          if (std::isnan(v[static_cast<size_t>(k)])) return false;
        }
        return true;
      };
      row->has_pos = finite(2, 3);
      row->has_vel = finite(5, 3);
      row->has_att = finite(8, 3);
      const bool all = row->has_pos && row->has_vel && row->has_att;
      if (!(groups_ ? row->has_pos || row->has_vel || row->has_att : all)) continue;
      row->t = v[1];
      row->lat = v[2];
      row->lon = v[3];
      row->h = v[4];
      for (int k = 0; k < 3; ++k) {
        row->v[k] = v[5 + k];
        row->att[k] = v[8 + k];
      }
      return true;
    }
    *err = in_.error();
    return false;
  }

 private:
  TableReader in_;
  std::vector<double> row_;
  double last_t_s_ = -1e300;
  bool groups_ = false;
};

using tn::math::Wrap180Deg;

int Score(const std::string& sol_path, const std::string& truth_path, double skip_s,
          const std::string& outages_path, bool json);

int RunScore(int argc, char** argv) {
  std::vector<std::string> pos;
  double skip_s = 30.0;
  bool json = false;
  std::string outages_path;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      Usage(stdout);
      return 0;
    } else if (a == "--json") {
      json = true;
    } else if (a == "--skip-s" && i + 1 < argc) {
      if (!ParseDouble(argv[++i], &skip_s) || skip_s < 0) return ArgError("--skip-s needs a number >= 0");
    } else if (a == "--outages" && i + 1 < argc) {
      outages_path = argv[++i];
    } else if (a.rfind("--", 0) == 0) {
      return ArgError("unknown or incomplete option '" + a + "' for ins score");
    } else {
      pos.push_back(a);
    }
  }
  if (pos.size() != 2) return ArgError("ins score needs SOLUTION.nav TRUTH.nav");
  return Score(pos[0], pos[1], skip_s, outages_path, json);
}

// The score of `sol_path` against `truth_path` (ins score, and tnav ins --log against the onboard solution).
// The sums of one score: squared errors per figure and column group, and each outage window's maxima.
struct ScoreSums {
  double sum_h2 = 0, max_h = 0, sum_v2 = 0, sum_vel2[3] = {}, sum_att2[3] = {};
  long n = 0, n_pos = 0, n_vel = 0, n_att = 0;  // rows scored, and per column group
  std::vector<double> win_max_h, win_max_v;
  std::vector<long> win_n;
};

// One solution row s against the truth interpolated between rows a and b (weight w). False: not scored.
bool ScoreRow(const NavRow& s, const NavRow& a, const NavRow& b, double w, const Outages& outages,
              ScoreSums* z) {
  auto lerp = [&](double x, double y) { return x + w * (y - x); };
  // A column group is scored where both truth rows around the solution's time have it.
  const bool use_pos = a.has_pos && (w == 0 || b.has_pos), use_vel = a.has_vel && (w == 0 || b.has_vel),
             use_att = a.has_att && (w == 0 || b.has_att);
  if (!use_pos && !use_vel && !use_att) return false;
  ++z->n;
  for (int k = 0; k < 3 && use_vel; ++k) {
    const double dv = s.v[k] - lerp(a.v[k], b.v[k]);
    z->sum_vel2[k] += dv * dv;
  }
  for (int k = 0; k < 3 && use_att; ++k) {
    const double at = a.att[k] + w * Wrap180Deg(b.att[k] - a.att[k]);
    const double da = Wrap180Deg(s.att[k] - at);
    z->sum_att2[k] += da * da;
  }
  z->n_vel += use_vel ? 1 : 0;
  z->n_att += use_att ? 1 : 0;
  if (!use_pos) return true;
  ++z->n_pos;
  const double lat = lerp(a.lat, b.lat), lon = lerp(a.lon, b.lon), h = lerp(a.h, b.h);
  const double sl = std::sin(lat * kRadPerDeg);
  const double rm = tn::math::MeridianRadiusFromSin_m<double>(sl) + h;
  const double rn = tn::math::PrimeVerticalRadiusFromSin_m<double>(sl) + h;
  const double dn = (s.lat - lat) * kRadPerDeg * rm,
               de = Wrap180Deg(s.lon - lon) * kRadPerDeg * rn * std::cos(lat * kRadPerDeg);
  const double dh = s.h - h;
  const double eh = std::sqrt(dn * dn + de * de);
  z->sum_h2 += eh * eh;
  z->max_h = std::max(z->max_h, eh);
  z->sum_v2 += dh * dh;
  for (size_t k = 0; k < outages.windows.size(); ++k) {
    if (s.t >= outages.windows[k].first && s.t <= outages.windows[k].second) {
      z->win_max_h[k] = std::max(z->win_max_h[k], eh);
      z->win_max_v[k] = std::max(z->win_max_v[k], std::fabs(dh));
      ++z->win_n[k];
    }
  }
  return true;
}

// The figures of a score, in the order of their names.
struct ScoreFigures {
  static constexpr const char* kNames[9] = {"pos_h_rms_m",   "pos_h_max_m",   "pos_v_rms_m",
                                            "vel_n_rms_mps", "vel_e_rms_mps", "vel_d_rms_mps",
                                            "roll_rms_deg",  "pitch_rms_deg", "yaw_rms_deg"};
  static constexpr const char* kGroup[9] = {"position", "position", "position", "velocity", "velocity",
                                            "velocity", "attitude", "attitude", "attitude"};
  double vals[9] = {};
  long group_rows[9] = {};  // a figure whose columns the truth does not have is not scored
  bool all_scored = false;
  double rms_max_h = 0, rms_max_v = 0;  // over the outage windows with data
  long nw = 0;
};

ScoreFigures FiguresOf(const ScoreSums& z, const Outages& outages) {
  const auto rms = [](double sum2, long rows) {
    return rows > 0 ? std::sqrt(sum2 / static_cast<double>(rows)) : 0.0;
  };
  ScoreFigures f;
  const double vals[] = {rms(z.sum_h2, z.n_pos),      z.max_h,
                         rms(z.sum_v2, z.n_pos),      rms(z.sum_vel2[0], z.n_vel),
                         rms(z.sum_vel2[1], z.n_vel), rms(z.sum_vel2[2], z.n_vel),
                         rms(z.sum_att2[0], z.n_att), rms(z.sum_att2[1], z.n_att),
                         rms(z.sum_att2[2], z.n_att)};
  const long group_rows[] = {z.n_pos, z.n_pos, z.n_pos, z.n_vel, z.n_vel, z.n_vel, z.n_att, z.n_att, z.n_att};
  for (int k = 0; k < 9; ++k) {
    f.vals[k] = vals[k];
    f.group_rows[k] = group_rows[k];
  }
  f.all_scored = z.n_pos == z.n && z.n_vel == z.n && z.n_att == z.n;
  for (size_t k = 0; k < outages.windows.size(); ++k) {
    if (z.win_n[k] == 0) continue;
    f.rms_max_h += z.win_max_h[k] * z.win_max_h[k];
    f.rms_max_v += z.win_max_v[k] * z.win_max_v[k];
    ++f.nw;
  }
  if (f.nw > 0) {
    f.rms_max_h = std::sqrt(f.rms_max_h / static_cast<double>(f.nw));
    f.rms_max_v = std::sqrt(f.rms_max_v / static_cast<double>(f.nw));
  }
  return f;
}

// A window without a solution row in it has no maximum: "no data" (JSON null), never a perfect 0; the rms of
// the maxima is over the windows with data (null when none has any).
std::string JsonNum(bool have, double v) {
  char num[32];
  std::snprintf(num, sizeof num, "%.4f", v);
  return have ? std::string(num) : std::string("null");
}

void PrintScoreJson(const ScoreSums& z, const ScoreFigures& f, const Outages& outages) {
  std::printf("{\"rows\": %ld", z.n);
  for (int k = 0; k < 9; ++k)
    std::printf(", \"%s\": %s", ScoreFigures::kNames[k], JsonNum(f.group_rows[k] > 0, f.vals[k]).c_str());
  if (!f.all_scored) {
    std::printf(", \"scored_rows\": {\"position\": %ld, \"velocity\": %ld, \"attitude\": %ld}", z.n_pos,
                z.n_vel, z.n_att);
  }
  if (!outages.windows.empty()) {
    std::printf(", \"outage_h_max_m\": [");
    for (size_t k = 0; k < outages.windows.size(); ++k) {
      std::printf("%s%s", k ? ", " : "", JsonNum(z.win_n[k] > 0, z.win_max_h[k]).c_str());
    }
    std::printf("], \"outage_rows\": [");
    for (size_t k = 0; k < outages.windows.size(); ++k) std::printf("%s%ld", k ? ", " : "", z.win_n[k]);
    std::printf("], \"outage_h_rms_of_max_m\": %s, \"outage_v_rms_of_max_m\": %s",
                JsonNum(f.nw > 0, f.rms_max_h).c_str(), JsonNum(f.nw > 0, f.rms_max_v).c_str());
  }
  std::printf("}\n");
}

void PrintScoreText(const ScoreSums& z, const ScoreFigures& f, const Outages& outages) {
  std::printf("rows %ld\n", z.n);
  if (!f.all_scored) {
    std::printf("scored rows: position %ld, velocity %ld, attitude %ld (the truth's finite columns)\n",
                z.n_pos, z.n_vel, z.n_att);
  }
  for (int k = 0; k < 9; ++k) {
    if (f.group_rows[k] > 0) {
      std::printf("%-22s %.4f\n", ScoreFigures::kNames[k], f.vals[k]);
    } else {
      std::printf("%-22s not scored (the truth has no %s)\n", ScoreFigures::kNames[k],
                  ScoreFigures::kGroup[k]);
    }
  }
  if (outages.windows.empty()) return;
  for (size_t k = 0; k < outages.windows.size(); ++k) {
    if (z.win_n[k] == 0) {
      std::printf("outage %.1f-%.1f s no data (no solution row in the window)\n", outages.windows[k].first,
                  outages.windows[k].second);
      continue;
    }
    std::printf("outage %.1f-%.1f s h_max_m %.4f v_max_m %.4f\n", outages.windows[k].first,
                outages.windows[k].second, z.win_max_h[k], z.win_max_v[k]);
  }
  if (f.nw > 0) {
    std::printf("%-22s %.4f\n%-22s %.4f\n", "outage_h_rms_of_max_m", f.rms_max_h, "outage_v_rms_of_max_m",
                f.rms_max_v);
  } else {
    std::printf("%-22s no data\n%-22s no data\n", "outage_h_rms_of_max_m", "outage_v_rms_of_max_m");
  }
}

int Score(const std::string& sol_path, const std::string& truth_path, double skip_s,
          const std::string& outages_path, bool json) {
  const std::string pos[2] = {sol_path, truth_path};
  Outages outages;
  std::string err;
  if (!outages_path.empty() && !ReadOutages(outages_path, &outages, &err)) {
    std::fprintf(stderr, "tnav ins: error: %s\n", err.c_str());
    return 1;
  }
  NavReader sol, truth;
  if (!sol.Open(pos[0], "solution", &err) || !truth.Open(pos[1], "truth", &err, /*groups=*/true)) {
    std::fprintf(stderr, "tnav ins: error: %s\n", err.c_str());
    return 1;
  }
  NavRow s, a, b;
  bool have_b = false;
  auto bad = [&](const std::string& m) {
    std::fprintf(stderr, "tnav ins: error: %s\n", m.c_str());
    return 1;
  };
  if (!truth.Next(&a, &err)) return bad(err.empty() ? pos[1] + ": no truth rows" : err);
  if (truth.Next(&b, &err)) {
    have_b = true;
  } else if (!err.empty()) {
    return bad(err);
  }
  ScoreSums z;
  z.win_max_h.assign(outages.windows.size(), 0.0);
  z.win_max_v.assign(outages.windows.size(), 0.0);
  z.win_n.assign(outages.windows.size(), 0);
  bool first = true;
  double t_first = 0;
  while (sol.Next(&s, &err)) {
    if (first) {
      t_first = s.t;
      first = false;
    }
    if (s.t < t_first + skip_s) continue;
    while (have_b && b.t < s.t) {
      a = b;
      NavRow next;
      if (truth.Next(&next, &err)) {
        b = next;
      } else {
        if (!err.empty()) return bad(err);
        have_b = false;
      }
    }
    if (s.t < a.t || (!have_b && s.t > a.t)) continue;  // outside the truth's time span
    double w = 0;
    if (have_b && b.t > a.t) w = (s.t - a.t) / (b.t - a.t);
    if (w < 0) w = 0;
    ScoreRow(s, a, b, w, outages, &z);
  }
  if (!err.empty()) return bad(err);
  if (z.n == 0) return bad("no solution rows overlap the truth after --skip-s");
  const ScoreFigures f = FiguresOf(z, outages);
  if (json) {
    PrintScoreJson(z, f, outages);
  } else {
    PrintScoreText(z, f, outages);
  }
  return 0;
}

// tnav ins --log FLIGHT: the flight log imported into a private directory (tn::flightlog::ImportFlightLog),
// run as its text set, the onboard solution copied beside the output (OUT.onboard.nav) and scored as a truth.
class LogRun {
 public:
  LogRun() = default;
  LogRun(const LogRun&) = delete;
  LogRun& operator=(const LogRun&) = delete;
  ~LogRun() { Remove(); }
  bool active() const { return !dir_.empty(); }

  /// Imports `log` and points --imu/--gnss/--baro at the text set; 0, or the exit code.
  int Import(const std::string& log, Options* o) {
    const char* tmp = std::getenv("TMPDIR");
    std::string tmpl = std::string(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") + "/tnav_ins_log_XXXXXX";
    if (::mkdtemp(&tmpl[0]) == nullptr) {
      std::fprintf(stderr, "tnav ins: error: cannot create a scratch directory %s: %s\n", tmpl.c_str(),
                   std::strerror(errno));
      return 1;
    }
    dir_ = tmpl;
    tn::flightlog::ImportResult res;
    std::string err;
    if (!tn::flightlog::ImportFlightLog(log, dir_, {}, &res, &err)) {
      std::fprintf(stderr, "tnav ins: error: %s\n", err.c_str());
      return 1;
    }
    if (res.gnss_rows == 0) {
      std::fprintf(stderr,
                   "tnav ins: error: '%s' holds no GPS fix (no GPS record with status >= 3 in its %llu "
                   "bytes): nothing "
                   "to navigate against\n",
                   log.c_str(), static_cast<unsigned long long>(res.summary.report.bytes));
      return 1;
    }
    (*o)["imu"] = dir_ + "/imu.txt";
    (*o)["gnss"] = dir_ + "/gnss.txt";
    if (res.baro_rows > 0) (*o)["baro"] = dir_ + "/baro.txt";
    // The magnetometer (with the field model at the first fix on the log's date) unless --no-mag.
    if (res.mag_rows > 0 && !o->count("no-mag")) (*o)["mag"] = dir_ + "/mag.txt";
    log_latency_field_ = LogLatencyField(res.summary.params);
    // The pitot, when the log has one (the air-data filter is double, without scale factors or smoother).
    const bool air_ok = !o->count("float") && !o->count("scale-factors") && !o->count("smooth");
    if (res.airspeed_rows > 0 && air_ok) (*o)["airspeed"] = dir_ + "/airspeed.txt";
    have_reference_ = res.reference_rows > 0;
    const auto& imus = res.imu_from_deltas ? res.summary.imu_delta : res.summary.imu;
    const auto imu = imus.find(res.imu);  // the span of the IMU rows the solution has
    if (imu != imus.end() && std::isfinite(imu->second.t1_s - imu->second.t0_s))
      log_span_s_ = imu->second.t1_s - imu->second.t0_s;
    const std::string skipped = tn::flightlog::SkippedRowsSummary(res);
    if (!skipped.empty()) std::fprintf(stderr, "tnav ins: warning: %s: %s\n", log.c_str(), skipped.c_str());
    std::fprintf(
        stderr,
        "tnav ins: %s: IMU #%d (%llu rows), GNSS %llu fixes, magnetometer %s, baro %llu rows, onboard %s\n",
        log.c_str(), res.imu, static_cast<unsigned long long>(res.imu_rows),
        static_cast<unsigned long long>(res.gnss_rows),
        o->count("mag")
            ? ("#" + std::to_string(res.mag) + " (" + std::to_string(res.mag_rows) + " rows)").c_str()
            : (res.mag_rows > 0 ? "left out (--no-mag)" : "none"),
        static_cast<unsigned long long>(res.baro_rows),
        res.reference_source.empty() ? "none" : res.reference_source.c_str());
    return 0;
  }

  /// Copies the onboard solution to OUT.onboard.nav and scores OUT against it; 0, or the exit code.
  int Finish(const std::string& out, bool json) {
    if (!have_reference_) {
      std::fprintf(stderr, "tnav ins: warning: the log has no onboard solution: nothing to score against\n");
      return 0;
    }
    const std::string ref = dir_ + "/reference.nav", copy = out + ".onboard.nav";
    std::string err;
    std::FILE* in = tn::host::OpenInput(ref, err);
    tn::host::OutputFile file;
    if (in == nullptr || !file.Open(copy, err)) {
      tn::host::CloseInput(in);
      std::fprintf(stderr, "tnav ins: error: %s\n", err.c_str());
      return 1;
    }
    char buf[65536];
    std::size_t n;
    bool ok = true;
    while (ok && (n = std::fread(buf, 1, sizeof buf, in)) > 0) ok = std::fwrite(buf, 1, n, file.get()) == n;
    tn::host::CloseInput(in);
    if (!ok || !file.Commit(err)) {
      std::fprintf(stderr, "tnav ins: error: %s\n",
                   err.empty() ? ("cannot write '" + copy + "'").c_str() : err.c_str());
      return 1;
    }
    if (!json) std::printf("score against the onboard solution (%s):\n", copy.c_str());
    // The first 30 s of the solution settle the filter; in a log shorter than two minutes, its first quarter.
    return Score(out, copy, std::min(30.0, 0.25 * log_span_s_), "", json);
  }

 private:
  void Remove() {
    if (dir_.empty()) return;
    for (const std::string& f : tn::flightlog::ImportOutputs(dir_)) ::unlink(f.c_str());
    ::rmdir(dir_.c_str());
    dir_.clear();
  }
  // The log's own GNSS latency parameter, as text ("EKF_POS_DELAY 200 ms"); "" when the log has none.
  static std::string LogLatencyField(const std::map<std::string, double>& params) {
    // ArduPilot: GPS_DELAY_MS (the receiver's lag; 0 = the driver's default), older EKFs' EKF_POS_DELAY and
    // EK2_GPS_DELAY; PX4: EKF2_GPS_DELAY. All in milliseconds.
    for (const char* k : {"GPS_DELAY_MS", "EK2_GPS_DELAY", "EKF_POS_DELAY", "EKF2_GPS_DELAY"}) {
      const auto it = params.find(k);
      if (it == params.end() || !std::isfinite(it->second)) continue;
      char b[80];
      std::snprintf(b, sizeof b, "%s %.0f ms", k, it->second);
      return b;
    }
    return std::string();
  }
  std::string dir_;
  bool have_reference_ = false;
  double log_span_s_ = 60.0;  // the time span of the log's IMU rows [s]
  std::string log_latency_field_;

 public:
  const std::string& log_latency_field() const { return log_latency_field_; }
};

// Flights (tnav_ins_flight.hpp): the field model for a text set's magnetometer (--date, --declination-deg)
// and the GNSS latency (--gnss-latency-s S|auto; --log: auto unless given). 0, or the exit code.
int PrepareFlight(RunConfig* cfg, bool from_log) {
  const Options& o = cfg->opts;
  if (o.count("date")) {
    FlightDate d;
    if (!ParseIsoDate(o.at("date"), &d))
      return ArgError("--date needs a calendar date YYYY-MM-DD (1900..2100)");
  }
  double decl_deg = 0;
  const bool decl_given = o.count("declination-deg") != 0;
  if (decl_given && (!ParseDouble(o.at("declination-deg"), &decl_deg) || std::fabs(decl_deg) > 180.0)) {
    return ArgError("--declination-deg needs a number in [-180, 180]");
  }
  if (cfg->tnr && (o.count("date") || decl_given || o.count("gnss-latency-s"))) {
    return ArgError(
        "--date, --declination-deg and --gnss-latency-s are for text sets (a recording has its own GPS date "
        "and "
        "time of validity)");
  }
  if (o.count("gnss-latency-s") && !o.count("gnss")) return ArgError("--gnss-latency-s needs --gnss");
  if (o.count("no-mag") && !from_log) return ArgError("--no-mag goes with --log (otherwise leave --mag out)");
  if (!cfg->tnr && o.count("mag")) {
    // The site: the first GNSS fix, else the initial position.
    MagReference& mr = cfg->mag_ref;
    bool have_pos = false;
    double lat = 0, lon = 0, h = 0;
    if (o.count("gnss")) {
      TableReader g;
      std::vector<double> row;
      std::string err;
      if (g.Open(o.at("gnss"), "GNSS", &err) && g.Next(&row) && row.size() >= 7) {
        lat = row[1];
        lon = row[2];
        h = row[3];
        have_pos = true;
      }
    }
    if (!have_pos && cfg->have_init) {
      lat = cfg->init_lla[0];
      lon = cfg->init_lla[1];
      h = cfg->init_lla[2];
      have_pos = true;
    }
    const std::string date_text = o.count("date") ? o.at("date") : std::string();
    if (have_pos) {
      mr = MagReferenceAt(lat, lon, h,
                          ResolveFlightDate(date_text, DirOf(o.count("gnss") ? o.at("gnss") : o.at("mag"))));
    } else {
      mr.note = "no GNSS fix and no --init-lla-deg-m: no site for the field model";
    }
    if (decl_given) {
      mr.decl_rad = decl_deg * kRadPerDeg;
      mr.declination_given = true;
    }
  }
  GnssLatency& l = cfg->latency;
  const std::string lat_opt = o.count("gnss-latency-s") ? o.at("gnss-latency-s") : (from_log ? "auto" : "");
  if (lat_opt.empty()) return 0;
  if (lat_opt != "auto") {
    if (!ParseDouble(lat_opt, &l.applied_s) || l.applied_s < 0 || l.applied_s > 0.6) {
      return ArgError("--gnss-latency-s needs auto or a latency in [0, 0.6] s");
    }
    l.source = "given";
    return 0;
  }
  l.source = "estimated";
  return 0;
}

// The subcommands and modes with their own parsers (score, broad-cv, BROAD input): true and *rc when argv is
// one of them.
bool DispatchOtherMode(int argc, char** argv, int* rc) {
#ifdef TNAV_INS_HAVE_BROAD
  // The runner gets this subcommand's argv (argv[0] "ins"), the scorer its own (argv[0] "score": as
  // RunInsScoreBroad parses from argv[1] and its tests call it).
  if (argc >= 2 && std::strcmp(argv[1], "broad-cv") == 0)
    return *rc = tn::host::RunInsBroadCv(argc - 1, argv + 1), true;
  const bool is_score = argc >= 2 && std::strcmp(argv[1], "score") == 0;
  for (int i = 1; i < argc; ++i) {
    if (is_score && std::strcmp(argv[i], "--broad") == 0)
      return *rc = tn::host::RunInsScoreBroad(argc - 1, argv + 1), true;
    if (!is_score && std::strcmp(argv[i], "--imu-format") == 0 && i + 1 < argc &&
        std::strcmp(argv[i + 1], "broad") == 0) {
      return *rc = tn::host::RunInsBroad(argc, argv), true;
    }
  }
#endif
  if (argc >= 2 && std::strcmp(argv[1], "score") == 0) return *rc = RunScore(argc, argv), true;
  return false;
}

// The command line over --config's options into cfg->opts. -1 to go on, else the exit code (0 after --help).
int ReadCommandLine(int argc, char** argv, RunConfig* cfg) {
  Options cli;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      Usage(stdout);
      return 0;
    }
    if (a.rfind("--", 0) != 0) return ArgError("unexpected argument '" + a + "'");
    const input::OptionSpec* f = input::FindOption(a.substr(2));
    if (f == nullptr) return ArgError("unknown option '" + a + "'");
    if (TakesValue(*f)) {
      if (i + 1 >= argc) return ArgError(a + " needs a value");
      cli[f->name] = argv[++i];
    } else {
      cli[f->name] = "1";
    }
  }
  if (cli.count("config")) {
    std::string err;
    if (!ReadConfig(cli.at("config"), &cfg->opts, &err)) {
      std::fprintf(stderr, "tnav ins: error: %s\n", err.c_str());
      return 1;
    }
  }
  for (const auto& kv : cli) cfg->opts[kv.first] = kv.second;
  return -1;
}

// --log: the flight log's own checks, then its import into the text set the rest reads. 0, or the exit code.
int ImportLog(Options& o, LogRun* log_run) {
  if (!o.count("log")) return 0;
  for (const char* flag : {"imu", "gnss", "mag", "baro", "airspeed", "imu-format", "imu-frame"}) {
    if (o.count(flag))
      return ArgError(std::string("--") + flag +
                      " does not go with --log (the flight log holds the sensors)");
  }
  if (!o.count("out")) return ArgError("--out FILE.nav is required");
  std::string err;
  if (!tn::host::CheckOutputsAreNotInputs(
          {o.at("log")},
          {o.at("out"), o.at("out") + ".std", o.at("out") + ".err", o.at("out") + ".onboard.nav"}, err)) {
    return ArgError(err);
  }
  return log_run->Import(o.at("log"), &o);
}

// --init-lla-deg-m, --init-vel-ned-mps and --init-att-deg (all three or none). 0, or the exit code.
int ReadInitialState(RunConfig& cfg) {
  const Options& o = cfg.opts;
  const int n_init =
      static_cast<int>(o.count("init-lla-deg-m") + o.count("init-vel-ned-mps") + o.count("init-att-deg"));
  if (n_init != 0 && n_init != 3) {
    return ArgError("--init-lla-deg-m, --init-vel-ned-mps and --init-att-deg go together (got " +
                    std::to_string(n_init) + " of 3)");
  }
  if (n_init == 3) {
    if (!ParseList(o.at("init-lla-deg-m"), 3, cfg.init_lla, false) || std::fabs(cfg.init_lla[0]) > 89.9) {
      return ArgError("--init-lla-deg-m needs LAT,LON,H with |LAT| <= 89.9");
    }
    if (!ParseList(o.at("init-vel-ned-mps"), 3, cfg.init_vel, false))
      return ArgError("--init-vel-ned-mps needs VN,VE,VD");
    if (!ParseList(o.at("init-att-deg"), 3, cfg.init_att, false) || std::fabs(cfg.init_att[1]) > 90.0) {
      return ArgError("--init-att-deg needs ROLL,PITCH,YAW with |PITCH| <= 90");
    }
    cfg.have_init = true;
  }
  return 0;
}

// The options of a run into cfg (inputs, outputs, frames, times, initial state, outages, filter choices). 0,
// or the exit code.
int ReadRunOptions(RunConfig& cfg) {
  Options& o = cfg.opts;
  if (!o.count("imu")) return ArgError("--imu FILE is required");
  if (!o.count("out")) return ArgError("--out FILE.nav is required");
  {
    std::vector<std::string> inputs;
    for (const char* flag : {"imu", "gnss", "mag", "baro", "airspeed", "config", "gnss-outages"}) {
      if (o.count(flag)) inputs.push_back(o.at(flag));
    }
    const std::string& out = o.at("out");
    std::string err;
    if (!tn::host::CheckOutputsAreNotInputs(inputs, {out, out + ".std", out + ".err"}, err))
      return ArgError(err);
  }
  if (o.count("imu-format") && o.at("imu-format") != "i2nav") {
    return ArgError("--imu-format '" + o.at("imu-format") + "' not supported by this build (i2nav)");
  }
  if (o.count("imu-frame")) {
    if (o.at("imu-frame") == "flu") {
      cfg.flu = true;
    } else if (o.at("imu-frame") != "frd") {
      return ArgError("--imu-frame must be frd or flu");
    }
  }
  if (o.count("imu-rate-hz") &&
      (!ParseDouble(o.at("imu-rate-hz"), &cfg.rate_hz) || cfg.rate_hz <= 0 || cfg.rate_hz > 10000)) {
    return ArgError("--imu-rate-hz needs a rate in (0, 10000]");
  }
  if (o.count("start-s") && !ParseDouble(o.at("start-s"), &cfg.start_s))
    return ArgError("--start-s needs a number");
  if (o.count("end-s") && !ParseDouble(o.at("end-s"), &cfg.end_s)) return ArgError("--end-s needs a number");
  if (!(cfg.end_s > cfg.start_s)) return ArgError("--end-s must be after --start-s");
  if (const int rc = ReadInitialState(cfg); rc != 0) return rc;
  if (o.count("gnss-outages")) {
    std::string err;
    if (!ReadOutages(o.at("gnss-outages"), &cfg.outages, &err)) {
      std::fprintf(stderr, "tnav ins: error: %s\n", err.c_str());
      return 1;
    }
  }
  cfg.tnr = tn::host::IsTnrFile(o.at("imu"));
  if (cfg.tnr && (o.count("gnss") || o.count("mag") || o.count("baro") || o.count("airspeed"))) {
    return ArgError(
        "--gnss/--mag/--baro do not go with a .tnr input (the recording holds its own GPS, magnetometer and "
        "barometer)");
  }
  cfg.still.enabled = o.count("no-still") == 0;
  cfg.json = o.count("json") != 0;
  if (!o.count("scale-factors") &&
      (o.count("gyro-scale-init-std-ppm") || o.count("accel-scale-init-std-ppm"))) {
    return ArgError("--gyro-scale-init-std-ppm and --accel-scale-init-std-ppm need --scale-factors");
  }
  if (o.count("smooth") && o.count("float")) {
    return ArgError(
        "--smooth runs in double (the post-processing smoother has no float build): drop --float");
  }
  // The parameter set (docs/estimator.md, "The front end"): the unit's for a recording, so that the tool and
  // `tetranav-sim --replay` run the same estimator; the consumer-MEMS set for text sets.
  if (!o.count("airspeed") && (o.count("airspeed-scale-state") || o.count("sideslip"))) {
    return ArgError("--airspeed-scale-state and --sideslip need --airspeed");
  }
  if (o.count("airspeed")) {
    for (const char* flag : {"float", "scale-factors", "smooth"}) {
      if (o.count(flag)) return ArgError(std::string("--airspeed does not go with --") + flag);
    }
  }
  return 0;
}

// --params unit|consumer and --array-aiding. -1 to go on with the consumer set, else the unit's run's exit
// code.
int RunUnitParams(RunConfig& cfg) {
  const Options& o = cfg.opts;
  const std::string params = o.count("params") ? o.at("params") : (cfg.tnr ? "unit" : "consumer");
  if (params != "unit" && params != "consumer") return ArgError("--params takes unit or consumer");
  cfg.unit = params == "unit";
  if (o.count("array-aiding")) {
    const std::string& a = o.at("array-aiding");
    if (a != "on" && a != "off") return ArgError("--array-aiding takes on or off");
    if (!cfg.unit) return ArgError("--array-aiding needs --params unit (the unit's array-rate aiding)");
    cfg.array_aiding = a == "on";
  }
  if (cfg.unit) {
    if (!cfg.tnr) return ArgError("--params unit needs a .tnr recording (the unit's sensors)");
    if (cfg.have_init || o.count("smooth") || o.count("scale-factors") || o.count("nhc")) {
      return ArgError(
          "--init-*, --smooth, --scale-factors and --nhc need --params consumer (the unit has none)");
    }
    // NavSystem's filter: the air-data build always (math::ins::kNumStatesAir), so that the tool and the unit
    // fly the same estimator with the airspeed update on or off.
    return Run<float, ins::kNumStatesAir, tn::app::nav::NavSystem::kEkfBuffer>(cfg);
  }
  return -1;
}

int RunIns(int argc, char** argv) {
  if (int rc = 0; DispatchOtherMode(argc, argv, &rc)) return rc;
  RunConfig cfg;
  if (const int rc = ReadCommandLine(argc, argv, &cfg); rc >= 0) return rc;
  Options& o = cfg.opts;
  LogRun log_run;
  if (const int rc = ImportLog(o, &log_run); rc != 0) return rc;
  if (const int rc = ReadRunOptions(cfg); rc != 0) return rc;
  if (const int rc = PrepareFlight(&cfg, log_run.active()); rc != 0) return rc;
  cfg.latency.log_field = log_run.log_latency_field();
  if (const int rc = RunUnitParams(cfg); rc >= 0) return rc;
  const auto run = [&o](const RunConfig& c) {
    if (o.count("airspeed")) return Run<double, ins::kNumStatesAir>(c);
    if (o.count("scale-factors")) {
      return o.count("float") ? Run<float, ins::kNumStatesScale>(c) : Run<double, ins::kNumStatesScale>(c);
    }
    return o.count("float") ? Run<float>(c) : Run<double>(c);
  };
  if (std::strcmp(cfg.latency.source, "estimated") == 0) {
    // --gnss-latency-s auto: a first pass with the stamps as they are, scanning the lag (no outputs).
    LatencyScan scan;
    RunConfig pre = cfg;
    pre.scan = &scan;
    pre.scan_only = true;
    pre.json = true;  // its warnings come with the second pass
    if (const int prc = run(pre); prc != 0) return prc;
    GnssLatency& l = cfg.latency;
    l.pairs = scan.pairs();
    l.estimated = scan.Estimate(&l.estimate_s, &l.at_edge, &l.rms_at_estimate_mps, &l.rms_at_zero_mps);
    l.applied_s = l.estimated ? std::max(0.0, l.estimate_s) : 0.0;
    if (!l.estimated) l.source = "none (too few GNSS fix pairs with velocity to estimate it)";
  }
  const int rc = run(cfg);
  if (rc != 0 || !log_run.active()) return rc;
  return log_run.Finish(o.at("out"), cfg.json);
}

}  // namespace

TNAV_COMMAND(ins, "GNSS/INS post-processing with the unit's estimator; 'ins score' against a truth", RunIns);
