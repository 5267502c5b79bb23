// tnav ins: GNSS/INS post-processing with the unit's estimator (math/ins), and `tnav ins score` against a truth.
// Inputs stream line by line (memory does not grow with the files); every bad line stops the run with the file
// and line named.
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
#include "host_sim/tools/tnav_ins_input.hpp"
#include "host_sim/tools/tnav_ins_smooth.hpp"
#include "host_sim/tools/tnav_ins_tnr.hpp"
#include "math/geodesy.hpp"
#include "math/ins/ins_filter.hpp"
#include "math/rotation.hpp"
#include "math/units.hpp"

// The attitude-only path on the BROAD trials lives in tnav_ins_broad.{hpp,cpp} (written separately); until that
// file exists `--imu-format broad` and `ins score --broad` are reported as unsupported.
#if __has_include("tnav_ins_broad.hpp")
#include "tnav_ins_broad.hpp"
#define TNAV_INS_HAVE_BROAD 1
#endif

namespace {

namespace ins = tn::math::ins;
using tn::math::kRadPerDeg;
using tn::math::kStandardGravity_mps2;
using tn::host::tools::InsRow;
namespace input = tn::host::tools::ins_input;

void Usage(std::FILE* out) {
  std::fprintf(
      out,
      "usage: tnav ins --imu FILE [--gnss FILE] [--mag FILE] [--baro FILE] --out FILE.nav\n"
      "                [--imu-format i2nav|broad] [--imu-frame frd|flu] [--imu-rate-hz HZ]\n"
      "                [--arw-deg-rt-h A] [--vrw-mps-rt-h V] [--gyro-bias-std-deg-h G] [--accel-bias-std-mgal B]\n"
      "                [--bias-corr-time-s T] [--gyro-bias-init-deg-h X,Y,Z] [--gyro-bias-init-std-deg-h S]\n"
      "                [--accel-bias-init-mps2 X,Y,Z] [--accel-bias-init-std-mgal S] [--lever-arm-m X,Y,Z]\n"
      "                [--init-lla-deg-m LAT,LON,H --init-vel-ned-mps VN,VE,VD --init-att-deg ROLL,PITCH,YAW]\n"
      "                [--start-s T0] [--end-s T1] [--gnss-outages FILE] [--nhc] [--no-still] [--float]\n"
      "                [--scale-factors [--gyro-scale-init-std-ppm S] [--accel-scale-init-std-ppm S]]\n"
      "                [--smooth]\n"
      "                [--config FILE.json] [--json]\n"
      "       tnav ins --log FLIGHT --out FILE.nav [options above but --imu/--gnss/--mag/--baro]\n"
      "       tnav ins score SOLUTION.nav TRUTH.nav [--skip-s S] [--outages FILE] [--json]\n"
      "\n"
      "Inputs (text, blanks or commas, '#' comments; times in s, strictly increasing):\n"
      "  IMU   t dthx dthy dthz dvx dvy dvz   increments (rad, m/s) over the interval ending at t\n"
      "  GNSS  t lat lon h sigN sigE sigD [vN vE vD sigvN sigvE sigvD]   (deg, m, m/s; 7 or 13 columns)\n"
      "  mag   t mx my mz  (uT, body)        baro  t height_m\n"
      "  or --imu FILE.tnr: a tetranav recording (array + gyros decoded as on the unit, its GPS NMEA,\n"
      "  magnetometer and barometer; no --gnss/--mag/--baro then).\n"
      "Output FILE.nav, one row per IMU sample: week t lat_deg lon_deg h_m vN vE vD roll_deg pitch_deg yaw_deg\n"
      "(NaN while unknown), FILE.nav.std (1-sigma: N E D m, vN vE vD m/s, roll pitch yaw deg) and FILE.nav.err\n"
      "(gyro bias deg/h xyz, accel bias mGal xyz, baro bias m; with --scale-factors then gyro scale ppm xyz and\n"
      "accel scale ppm xyz).\n"
      "--scale-factors: 22 error states, + per-axis gyro and accelerometer scale factors (measured =\n"
      "(1 + k) true + bias; random constants with a prior 1-sigma of 5000 ppm unless given; docs/estimator.md).\n"
      "Noise defaults: a consumer MEMS IMU (docs/estimator.md). Without the three --init-* the filter aligns\n"
      "itself (static levelling + magnetometer heading, or GNSS track once moving). --config takes the same keys\n"
      "as JSON (flag names without the leading dashes, '-' or '_'); flags win. --float runs the target's float\n"
      "build of the filter. --imu-format broad: see the attitude-only tool (docs/estimator.md).\n"
      "A still detector on the IMU stream feeds zero-velocity/zero-rate updates; --no-still turns it off.\n"
      "--smooth: forward filter, then a Rauch-Tung-Striebel backward pass over the whole file (double only;\n"
      "scratch files in $TMPDIR or /tmp, about 7 kB per measurement epoch): every row then uses past and future data.\n"
      "score: rows from --skip-s (default 30) s after the solution's first row, truth interpolated at the\n"
      "solution's times; with --outages the max horizontal error inside each window and their RMS (a window\n"
      "without solution rows is \"no data\", null in --json, and left out of the RMS).\n"
      "--log FLIGHT: an ArduPilot DataFlash log (.bin/.log) imported as `tnav log import` does (IMU, GNSS at log\n"
      "time, baro; docs/flight_logs.md), run, the onboard solution written to FILE.nav.onboard.nav and the\n"
      "solution scored against it as `ins score` does (with --json: the run's line, then the score's line).\n"
      "Exit status: 0 ok, 1 bad input data (file and line named), 2 bad arguments.\n");
}

// ------------------------------------------------------------------------------------------------ arguments
using Options = std::map<std::string, std::string>;

// The options and their kinds: host_sim/tools/tnav_ins_input.hpp (shared with --config and the fuzzer).
bool TakesValue(const input::OptionSpec& f) { return f.kind != input::Kind::kSwitch; }

int ArgError(const std::string& msg) {
  std::fprintf(stderr, "tnav ins: error: %s\n", msg.c_str());
  return 2;
}

// The one number rule of every tnav option (csv::ParseDecimal: no hex, no inf or nan, no trailing text).
bool ParseDouble(const std::string& s, double* v) {
  return s.find('\0') == std::string::npos && tn::host::tools::csv::ParseDecimal(s.c_str(), v);
}

// "a" or "a,b,c" -> n numbers (a single number is repeated when n == 3 and allow_scalar).
bool ParseList(const std::string& s, int n, double* out, bool allow_scalar) {
  std::vector<double> v;
  size_t pos = 0;
  while (true) {
    const size_t c = s.find(',', pos);
    double x;
    if (!ParseDouble(s.substr(pos, c == std::string::npos ? std::string::npos : c - pos), &x)) return false;
    v.push_back(x);
    if (c == std::string::npos) break;
    pos = c + 1;
  }
  if (static_cast<int>(v.size()) == n) {
    for (int i = 0; i < n; ++i) out[i] = v[static_cast<size_t>(i)];
    return true;
  }
  if (allow_scalar && v.size() == 1) {
    for (int i = 0; i < n; ++i) out[i] = v[0];
    return true;
  }
  return false;
}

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

// ------------------------------------------------------------------------------------------------ text input
// Streams a whitespace/comma separated numeric text file (host_io.hpp's input rules and bounded lines),
// checking column counts and finiteness (input::ParseRow) and each row's time (input::CheckTime).
class TableReader {
 public:
  TableReader() = default;
  TableReader(const TableReader&) = delete;
  TableReader& operator=(const TableReader&) = delete;
  ~TableReader() { tn::host::CloseInput(f_); }
  /// Opens `path`; false with *err ("IMU: cannot open 'x': No such file or directory", "IMU: 'x' is a directory,
  /// not a file").
  bool Open(const std::string& path, const char* what, std::string* err, bool allow_nan = false) {
    path_ = path;
    what_ = what;
    allow_nan_ = allow_nan;
    std::string e;
    f_ = tn::host::OpenInput(path, e);
    if (f_ == nullptr) {
      *err = std::string(what) + ": " + e;
      return false;
    }
    struct stat st {};
    if (::fstat(::fileno(f_), &st) == 0 && S_ISREG(st.st_mode)) size_ = static_cast<double>(st.st_size);
    lines_ = tn::host::LineReader(f_);
    return true;
  }
  // Reads the next data row; false at the end or on error (then error() is non-empty).
  bool Next(std::vector<double>* v) {
    std::string line, why;
    tn::host::LineReader::Status st;
    while ((st = lines_.Next(line)) == tn::host::LineReader::kLine) {
      const input::RowStatus r = input::ParseRow(line, v, &why, allow_nan_);
      if (r == input::RowStatus::kSkip) continue;
      if (r == input::RowStatus::kBad) {
        set_error(why);
        return false;
      }
      if (!v->empty() && !(why = input::CheckTime((*v)[0])).empty()) {
        set_error(why);
        return false;
      }
      return true;
    }
    if (st == tn::host::LineReader::kError) error_ = path_ + ": " + lines_.error();
    return false;
  }
  std::string Where() const { return path_ + ":" + std::to_string(lines_.line_no()) + ": "; }
  const std::string& error() const { return error_; }
  void set_error(const std::string& e) { error_ = Where() + e; }
  double progress() const {
    return size_ > 0 ? static_cast<double>(lines_.bytes()) / size_ : 0.0;
  }
  const char* what() const { return what_; }

 private:
  std::FILE* f_ = nullptr;
  tn::host::LineReader lines_{nullptr};
  std::string path_;
  const char* what_ = "";
  bool allow_nan_ = false;
  std::string error_;
  double size_ = 0;
};

// One auxiliary stream (GNSS, mag, baro) with one row of look-ahead and its checks.
struct AuxStream {
  TableReader reader;
  bool open = false;
  bool have = false;
  std::vector<double> row;
  double last_t = -1e300;
  int cols_a = 0, cols_b = 0;  // accepted column counts
  bool Advance() {
    have = false;
    if (!reader.Next(&row)) return reader.error().empty();
    if (static_cast<int>(row.size()) != cols_a && static_cast<int>(row.size()) != cols_b) {
      reader.set_error("expected " + std::to_string(cols_a) +
                       (cols_b != cols_a ? " or " + std::to_string(cols_b) : std::string()) + " columns, got " +
                       std::to_string(row.size()));
      return false;
    }
    if (!(row[0] > last_t)) {
      reader.set_error(row[0] == last_t ? "repeated time " : "time goes backwards ");
      return false;
    }
    last_t = row[0];
    have = true;
    return true;
  }
};

struct Outages {
  std::vector<std::pair<double, double>> windows;  // a few lines: the list is small by nature
  bool Inside(double t) const {
    for (const auto& w : windows) {
      if (t >= w.first && t <= w.second) return true;
    }
    return false;
  }
};

bool ReadOutages(const std::string& path, Outages* o, std::string* err) {
  TableReader r;
  if (!r.Open(path, "outages", err)) return false;
  std::vector<double> v;
  while (r.Next(&v)) {
    if (v.size() != 2 || !(v[1] > v[0])) {
      *err = r.Where() + "expected 'start_s end_s' with end > start";
      return false;
    }
    o->windows.emplace_back(v[0], v[1]);
  }
  if (!r.error().empty()) {
    *err = r.error();
    return false;
  }
  return true;
}

// Appends v with `decimals` fixed decimals (as %.Nf, ties aside) or "nan": printf's exact binary-to-decimal
// conversion was half of the run time.
void AppendFixed(std::string* out, double v, int decimals) {
  if (!std::isfinite(v)) {
    out->append(" nan");
    return;
  }
  static const double kPow10[] = {1, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12};
  const double scaled = std::fabs(v) * kPow10[decimals];
  char buf[48];
  if (scaled >= 9e18) {
    const int n = std::snprintf(buf, sizeof buf, " %.*f", decimals, v);
    out->append(buf, static_cast<size_t>(n));
    return;
  }
  uint64_t u = static_cast<uint64_t>(std::llround(scaled));
  char* p = buf + sizeof buf;
  for (int d = 0; d < decimals; ++d) {
    *--p = static_cast<char>('0' + u % 10);
    u /= 10;
  }
  if (decimals > 0) *--p = '.';
  do {
    *--p = static_cast<char>('0' + u % 10);
    u /= 10;
  } while (u != 0);
  if (v < 0 && std::llround(scaled) != 0) *--p = '-';
  *--p = ' ';
  out->append(p, static_cast<size_t>(buf + sizeof buf - p));
}

uint64_t Us(double t_s, double t0_s) { return static_cast<uint64_t>(std::llround((t_s - t0_s) * 1e6)) + 1000000u; }

// ------------------------------------------------------------------------------------------------ still hint
// Still detector on the IMU stream (bias-corrected rates and specific force) for the filter's zero-velocity
// and zero-rate updates (AddStill). Over a sliding window ending at each sample: the specific force's
// magnitude within accel_tol of g, its per-axis standard deviation below accel_std, the mean rate below
// rate_tol and the rate's per-axis standard deviation below rate_std, and the filter's own speed below
// max_speed: a vehicle cruising on a smooth road looks still to the IMU alone, and in a GNSS outage the
// filter's velocity variance has grown enough for the gate to accept a false zero-velocity update (on the
// NaveGo set's outages the IMU-only rule stopped the car: 334 m instead of 74 m with ARW 4 deg/sqrt(h)).
// While still, every `every`-th sample is handed to the filter, which gates it like any other measurement.
// Bounded: the window is at most kMaxWindow samples.
struct StillParams {
  bool enabled = true;
  double window_s = 0.5;
  double accel_tol_mps2 = 0.3;   // ||f| - g|, as the unit's NavParams::still_accel_tol_mps2
  double accel_std_mps2 = 0.2;
  double rate_tol_radps = 0.05;  // |mean omega|, as NavParams::still_rate_tol_radps
  double rate_std_radps = 0.02;
  double max_speed_mps = 0.5;    // NaveGo's zupt_th
  double accel_change_mps2 = 0.02;  // short mean of the specific force off its value when the still period began
  double short_s = 0.1;
  int every = 10;
};

class StillDetector {
 public:
  static constexpr int kMaxWindow = 1024;
  explicit StillDetector(const StillParams& p) : p_(p) {}
  // Returns true when this sample should be handed to the filter as still.
  bool Add(const tn::math::Vec3<double>& w, const tn::math::Vec3<double>& f, double dt, double speed) {
    if (!p_.enabled) return false;
    const int want = std::max(2, std::min(kMaxWindow, static_cast<int>(std::lround(p_.window_s / dt))));
    if (window_ == 0 || std::abs(want - window_) * 5 > window_) {  // first sample or the rate changed by > 20 %
      // (jitter of a real recording's intervals keeps the window)
      window_ = want;
      n_ = head_ = 0;
      sw_.setZero();
      sw2_.setZero();
      sf_.setZero();
      sf2_.setZero();
    }
    if (n_ == window_) {
      const Sample& old = ring_[head_];
      sw_ -= old.w;
      sw2_ -= old.w.cwiseProduct(old.w);
      sf_ -= old.f;
      sf2_ -= old.f.cwiseProduct(old.f);
      head_ = (head_ + 1) % window_;
      --n_;
    }
    ring_[(head_ + n_) % window_] = Sample{w, f};
    ++n_;
    sw_ += w;
    sw2_ += w.cwiseProduct(w);
    sf_ += f;
    sf2_ += f.cwiseProduct(f);
    if (n_ < window_) return false;
    const double n = static_cast<double>(n_);
    const tn::math::Vec3<double> mw = sw_ / n, mf = sf_ / n;
    const tn::math::Vec3<double> vw = (sw2_ / n - mw.cwiseProduct(mw)).cwiseMax(0.0);
    const tn::math::Vec3<double> vf = (sf2_ / n - mf.cwiseProduct(mf)).cwiseMax(0.0);
    bool still = std::fabs(mf.norm() - kStandardGravity_mps2) < p_.accel_tol_mps2 &&
                 vf.maxCoeff() < p_.accel_std_mps2 * p_.accel_std_mps2 && mw.norm() < p_.rate_tol_radps &&
                 vw.maxCoeff() < p_.rate_std_radps * p_.rate_std_radps && speed < p_.max_speed_mps;
    // A smooth start from rest keeps |f| and the variances small for a second or more (a 0.5 s mean lags the
    // onset): the mean specific force of the last short_s must also agree with the window's mean (at the
    // start of a still period) and then stay where that was, within accel_change or 4 sigma of its noise.
    if (still) {
      const int ns = std::max(1, std::min(n_, static_cast<int>(std::lround(p_.short_s / dt))));
      tn::math::Vec3<double> fs = tn::math::Vec3<double>::Zero();
      for (int k = n_ - ns; k < n_; ++k) fs += ring_[(head_ + k) % window_].f;
      fs /= static_cast<double>(ns);
      const double tol = std::max(p_.accel_change_mps2, 4.0 * std::sqrt(vf.maxCoeff() / static_cast<double>(ns)));
      if ((fs - (in_still_ ? f_ref_ : mf)).norm() > tol) still = false;
    }
    if (!still) {
      in_still_ = false;
      count_ = 0;
      return false;
    }
    if (!in_still_) f_ref_ = mf;
    in_still_ = true;
    return (count_++ % p_.every) == 0;
  }

 private:
  struct Sample {
    tn::math::Vec3<double> w, f;
  };
  StillParams p_;
  Sample ring_[kMaxWindow];
  int window_ = 0, n_ = 0, head_ = 0, count_ = 0;
  bool in_still_ = false;
  tn::math::Vec3<double> f_ref_ = tn::math::Vec3<double>::Zero();
  tn::math::Vec3<double> sw_ = tn::math::Vec3<double>::Zero(), sw2_ = tn::math::Vec3<double>::Zero();
  tn::math::Vec3<double> sf_ = tn::math::Vec3<double>::Zero(), sf2_ = tn::math::Vec3<double>::Zero();
};

// ------------------------------------------------------------------------------------------------ run
struct RunConfig {
  Options opts;
  bool json = false;
  bool flu = false;
  double rate_hz = 0;
  double start_s = -1e300, end_s = 1e300;
  bool have_init = false;
  double init_lla[3] = {}, init_vel[3] = {}, init_att[3] = {};
  Outages outages;
  bool tnr = false;  // --imu is a tetranav recording
  StillParams still;
};

template <typename T>
bool FillParams(const Options& o, ins::InsParams<T>* p, std::string* err) {
  double v3[3];
  auto get3 = [&](const char* k, bool scalar_ok) -> int {
    auto it = o.find(k);
    if (it == o.end()) return 0;
    if (!ParseList(it->second, 3, v3, scalar_ok)) {
      *err = std::string("--") + k + " needs " + (scalar_ok ? "1 or " : "") + "3 comma-separated numbers";
      return -1;
    }
    return 1;
  };
  auto max3 = [&] { return std::max(v3[0], std::max(v3[1], v3[2])); };
  int r;
  if ((r = get3("arw-deg-rt-h", true)) < 0) return false;
  if (r) p->arw_rad_rt_s = static_cast<T>(ins::ArwFromDegRtH(max3()));
  if ((r = get3("vrw-mps-rt-h", true)) < 0) return false;
  if (r) p->vrw_mps_rt_s = static_cast<T>(ins::VrwFromMpsRtH(max3()));
  if ((r = get3("gyro-bias-std-deg-h", true)) < 0) return false;
  if (r) p->gyro_bias_std_radps = static_cast<T>(ins::RadpsFromDegH(max3()));
  if ((r = get3("accel-bias-std-mgal", true)) < 0) return false;
  if (r) p->accel_bias_std_mps2 = static_cast<T>(ins::Mps2FromMgal(max3()));
  if ((r = get3("bias-corr-time-s", true)) < 0) return false;
  if (r) p->gyro_bias_tau_s = p->accel_bias_tau_s = static_cast<T>(max3());
  if ((r = get3("gyro-bias-init-deg-h", false)) < 0) return false;
  if (r) p->init_gyro_bias_radps = tn::math::Vec3<double>(v3[0], v3[1], v3[2]).cast<T>() * static_cast<T>(ins::RadpsFromDegH(1.0));
  if ((r = get3("gyro-bias-init-std-deg-h", true)) < 0) return false;
  if (r) p->init_gyro_bias_std_radps = static_cast<T>(ins::RadpsFromDegH(max3()));
  if ((r = get3("accel-bias-init-mps2", false)) < 0) return false;
  if (r) p->init_accel_bias_mps2 = tn::math::Vec3<double>(v3[0], v3[1], v3[2]).cast<T>();
  if ((r = get3("accel-bias-init-std-mgal", true)) < 0) return false;
  if (r) p->init_accel_bias_std_mps2 = static_cast<T>(ins::Mps2FromMgal(max3()));
  if ((r = get3("lever-arm-m", false)) < 0) return false;
  if (r) p->lever_arm_body_m = tn::math::Vec3<double>(v3[0], v3[1], v3[2]).cast<T>();
  if (o.count("nhc")) p->use_nhc = true;
  if (!(p->arw_rad_rt_s > T(0)) || !(p->vrw_mps_rt_s > T(0)) || !(p->gyro_bias_std_radps > T(0)) ||
      !(p->accel_bias_std_mps2 > T(0)) || !(p->init_gyro_bias_std_radps > T(0)) ||
      !(p->init_accel_bias_std_mps2 > T(0))) {
    *err = "noise figures must be > 0";
    return false;
  }
  return true;
}

// --scale-factors: the scale states' prior (random constants: tnav ins has no datasheet figure for their
// instability; a run of minutes cannot tell a slow drift from a constant).
template <typename T>
bool FillScaleParams(const Options& o, ins::InsScaleParams<T>* p, std::string* err) {
  p->gyro_scale_std = T(0);
  p->accel_scale_std = T(0);
  const char* keys[2] = {"gyro-scale-init-std-ppm", "accel-scale-init-std-ppm"};
  T* dst[2] = {&p->init_gyro_scale_std, &p->init_accel_scale_std};
  for (int k = 0; k < 2; ++k) {
    auto it = o.find(keys[k]);
    if (it == o.end()) continue;
    double v;
    if (!ParseDouble(it->second, &v) || !(v > 0) || v > 1e5) {
      *err = std::string("--") + keys[k] + " needs a 1-sigma in (0, 100000] ppm";
      return false;
    }
    *dst[k] = static_cast<T>(v * 1e-6);
  }
  return true;
}

template <typename T, int S = ins::kNumStates>
int Run(const RunConfig& cfg) {
  const Options& o = cfg.opts;
  ins::InsParams<T> params;
  ins::InsScaleParams<T> scale_params;
  std::string err;
  if (!FillParams<T>(o, &params, &err)) return ArgError(err);
  if (!FillScaleParams<T>(o, &scale_params, &err)) return ArgError(err);
  if (cfg.have_init) {
    // A reference start: the initial state is known to about its rounding.
    params.init_pos_std_m = T(0.1);
    params.init_vel_std_mps = T(0.05);
    params.init_tilt_std_rad = static_cast<T>(0.5 * kRadPerDeg);
    params.init_yaw_std_rad = static_cast<T>(1.0 * kRadPerDeg);
  }
  TableReader imu;
  tn::host::TnrInsSource tnr;
  if (cfg.tnr) {
    std::string terr;
    if (!tnr.Open(o.at("imu"), terr)) {
      std::fprintf(stderr, "tnav ins: error: %s\n", terr.c_str());
      return 1;
    }
    // The recording's own magnetometer reads magnetic north: the WMM2025 declination at its first fix.
    if (tnr.has_declination()) params.mag_declination_rad = static_cast<T>(tnr.declination_rad());
  } else if (std::string ierr; !imu.Open(o.at("imu"), "IMU", &ierr)) {
    std::fprintf(stderr, "tnav ins: error: %s\n", ierr.c_str());
    return 1;
  }
  ins::InsFilter<T, ins::kImuBufferSize, S> filter(params, scale_params);
  constexpr bool kScale = S > ins::kNumStates;
  AuxStream gnss, mag, baro;
  gnss.cols_a = 7;
  gnss.cols_b = 13;
  mag.cols_a = mag.cols_b = 4;
  baro.cols_a = baro.cols_b = 2;
  struct Src {
    AuxStream* s;
    const char* flag;
  } srcs[] = {{&gnss, "gnss"}, {&mag, "mag"}, {&baro, "baro"}};
  for (Src& s : srcs) {
    auto it = o.find(s.flag);
    if (it == o.end()) continue;
    if (std::string oerr; !s.s->reader.Open(it->second, s.flag, &oerr)) {
      std::fprintf(stderr, "tnav ins: error: %s\n", oerr.c_str());
      return 1;
    }
    s.s->open = true;
    if (!s.s->Advance()) {
      std::fprintf(stderr, "tnav ins: error: %s\n", s.s->reader.error().c_str());
      return 1;
    }
  }
  const std::string out_path = o.at("out");
  // Written beside the target and renamed into place only when the whole run succeeded: bad input never
  // leaves a partial solution over a good one (host_sim/host_io.hpp OutputFile).
  tn::host::OutputFile out_file, out_std_file, out_err_file;
  {
    std::string oerr;
    if (!out_file.Open(out_path, oerr) || !out_std_file.Open(out_path + ".std", oerr) ||
        !out_err_file.Open(out_path + ".err", oerr)) {
      std::fprintf(stderr, "tnav ins: error: %s\n", oerr.c_str());
      return 1;  // a place that cannot be written, as a failed write (README's exit codes)
    }
  }
  std::FILE* out = out_file.get();
  std::FILE* out_std = out_std_file.get();
  std::FILE* out_err = out_err_file.get();
  auto fail = [&](const std::string& m) {
    std::fprintf(stderr, "tnav ins: error: %s\n", m.c_str());
    return 1;
  };
  std::fprintf(out, "# week t_s lat_deg lon_deg h_m vN_mps vE_mps vD_mps roll_deg pitch_deg yaw_deg\n");
  std::fprintf(out_std, "# week t_s sN_m sE_m sD_m svN_mps svE_mps svD_mps sroll_deg spitch_deg syaw_deg\n");
  std::fprintf(out_err, "# week t_s bgx_deg_h bgy_deg_h bgz_deg_h bax_mgal bay_mgal baz_mgal baro_bias_m%s\n",
               kScale ? " sgx_ppm sgy_ppm sgz_ppm sax_ppm say_ppm saz_ppm" : "");

  const bool tty = isatty(2) != 0 && !cfg.json;
  const auto wall0 = std::chrono::steady_clock::now();
  const std::clock_t cpu0 = std::clock();
  std::vector<double> row;
  std::string line;
  double t_prev = -1e300, t0 = 0;
  bool first = true, inited = false, overlap = false;
  long samples = 0, written = 0;
  uint32_t gnss_fed = 0, gnss_dropped_outage = 0, mag_fed = 0, baro_fed = 0;
  int last_pct = -1;
  const bool pos_source = gnss.open || cfg.have_init || (cfg.tnr && tnr.has_gps());
  // One IMU sample (increments over the interval ending at t, body FRD): the initial state (the first sample
  // with --init-*) or a filter step, the still detector, then the output rows. Returns an error or "".
  StillDetector still(cfg.still);
  bool pos_fixed = cfg.have_init;
  // The three output files' rows (forward rows at once, --smooth ones after the backward pass).
  const double nan = std::nan("");
  auto write_row = [&](const InsRow& r) {
    line.assign("0");
    AppendFixed(&line, r.t_s, 6);
    if (!r.aligned) {
      line.append(" nan nan nan nan nan nan nan nan nan\n");
      std::fputs(line.c_str(), out);
      return;
    }
    AppendFixed(&line, r.pos_ok ? r.lat_rad / kRadPerDeg : nan, 10);
    AppendFixed(&line, r.pos_ok ? r.lon_rad / kRadPerDeg : nan, 10);
    AppendFixed(&line, r.pos_ok ? r.h_m : nan, 4);
    for (int k = 0; k < 3; ++k) AppendFixed(&line, r.vel_ned_mps[k], 5);
    for (int k = 0; k < 3; ++k) AppendFixed(&line, r.euler_rad[k] / kRadPerDeg, 6);
    line.push_back('\n');
    std::fputs(line.c_str(), out);
    line.assign("0");
    AppendFixed(&line, r.t_s, 6);
    for (int k = 0; k < 3; ++k) AppendFixed(&line, r.pos_std_m[k], 4);
    for (int k = 0; k < 3; ++k) AppendFixed(&line, r.vel_std_mps[k], 5);
    for (int k = 0; k < 3; ++k) AppendFixed(&line, r.att_std_rad[k] / kRadPerDeg, 5);
    line.push_back('\n');
    std::fputs(line.c_str(), out_std);
    const double dh = 1.0 / ins::RadpsFromDegH(1.0), mg = 1e5;
    line.assign("0");
    AppendFixed(&line, r.t_s, 6);
    for (int k = 0; k < 3; ++k) AppendFixed(&line, r.gyro_bias_radps[k] * dh, 3);
    for (int k = 0; k < 3; ++k) AppendFixed(&line, r.accel_bias_mps2[k] * mg, 2);
    AppendFixed(&line, r.baro_bias_m, 4);
    if constexpr (kScale) {
      for (int k = 0; k < 3; ++k) AppendFixed(&line, r.gyro_scale[k] * 1e6, 1);
      for (int k = 0; k < 3; ++k) AppendFixed(&line, r.accel_scale[k] * 1e6, 1);
    }
    line.push_back('\n');
    std::fputs(line.c_str(), out_err);
  };
  // --smooth (double only, checked by RunIns): the filter's nodes and rows go to scratch files first.
  const bool smooth = o.count("smooth") != 0;
  tn::host::tools::InsSmoothing<S> smoothing;
  if (smooth) {
    if constexpr (std::is_same<T, double>::value) {
      std::string serr;
      if (!smoothing.Open(&serr)) return fail(serr);
      filter.SetSmootherTap(smoothing.tap());
    }
  }
  uint32_t still_fed = 0;
  auto process_imu = [&](double t, tn::math::Vec3<double> dth, tn::math::Vec3<double> dv, double dt,
                         double progress) -> std::string {
    if (cfg.flu) {
      dth = tn::math::Vec3<double>(dth.x(), -dth.y(), -dth.z());
      dv = tn::math::Vec3<double>(dv.x(), -dv.y(), -dv.z());
    }
    if (cfg.have_init && !inited) {
      tn::math::Geodetic<double> p{cfg.init_lla[0] * kRadPerDeg, cfg.init_lla[1] * kRadPerDeg,
                                   cfg.init_lla[2]};
      tn::math::Euler<T> e;
      e.roll_rad = static_cast<T>(cfg.init_att[0] * kRadPerDeg);
      e.pitch_rad = static_cast<T>(cfg.init_att[1] * kRadPerDeg);
      e.yaw_rad = static_cast<T>(cfg.init_att[2] * kRadPerDeg);
      const ins::InsStatus st = filter.Initialize(Us(t, t0), p, tn::math::Vec3<double>(cfg.init_vel[0], cfg.init_vel[1], cfg.init_vel[2]).cast<T>(),
                                                  tn::math::QuatFromEuler<T>(e));
      if (st != ins::InsStatus::kOk) return "--init-* state rejected by the filter (latitude or height out of range)";
      inited = true;
      // The row at the initial time is the initial state itself.
    } else {
      ins::ImuSample<T> s;
      s.t_us = Us(t, t0);
      s.dtheta_body_rad = dth.cast<T>();
      s.dv_body_mps = dv.cast<T>();
      s.dt_s = static_cast<T>(dt);
      const ins::InsStatus st = filter.AddImu(s);
      // A non-finite or implausible increment (1e308 rad) is dropped and counted (filter.imu_rejected()).
      if (st == ins::InsStatus::kNonFinite || st == ins::InsStatus::kOutOfRange) return "";
      if (st != ins::InsStatus::kOk) return "IMU sample rejected (interval outside (0, 1] s)";
      if (filter.aligned()) {
        const ins::InsOutput<T> x = filter.Output();
        if (still.Add(dth / dt - x.gyro_bias_radps.template cast<double>(),
                      dv / dt - x.accel_bias_mps2.template cast<double>(), dt,
                      x.vel_ned_mps.template cast<double>().norm()) &&
            filter.AddStill(s.t_us) == ins::InsStatus::kOk) {
          ++still_fed;
        }
      }
    }
    ++samples;
    const ins::InsOutput<T> x = filter.Output();
    InsRow r;
    r.t_s = t;
    r.t_us = Us(t, t0);
    r.aligned = filter.aligned();
    if (r.aligned) {
      // Position once a position source was fused (a recording's GPS may start late or be out; no invented
      // latitude before its first fix).
      if (x.flags & ins::kFlagPositionValid) pos_fixed = true;
      r.pos_ok = pos_source && pos_fixed;
      r.lat_rad = x.lat_rad;
      r.lon_rad = x.lon_rad;
      r.h_m = static_cast<double>(x.h_m);
      r.q_wxyz[0] = static_cast<double>(x.q_ned_from_body.w());
      r.q_wxyz[1] = static_cast<double>(x.q_ned_from_body.x());
      r.q_wxyz[2] = static_cast<double>(x.q_ned_from_body.y());
      r.q_wxyz[3] = static_cast<double>(x.q_ned_from_body.z());
      r.euler_rad[0] = static_cast<double>(x.euler.roll_rad);
      r.euler_rad[1] = static_cast<double>(x.euler.pitch_rad);
      r.euler_rad[2] = static_cast<double>(x.euler.yaw_rad);
      for (int k = 0; k < 3; ++k) {
        r.vel_ned_mps[k] = static_cast<double>(x.vel_ned_mps(k));
        r.pos_std_m[k] = static_cast<double>(x.pos_std_ned_m(k));
        r.vel_std_mps[k] = static_cast<double>(x.vel_std_ned_mps(k));
        r.att_std_rad[k] = static_cast<double>(x.att_std_rad(k));
        r.gyro_bias_radps[k] = static_cast<double>(x.gyro_bias_radps(k));
        r.accel_bias_mps2[k] = static_cast<double>(x.accel_bias_mps2(k));
      }
      r.baro_bias_m = static_cast<double>(x.baro_bias_m);
      if constexpr (kScale) {
        const ins::InsScaleOutput<T> so = filter.ScaleOutput();
        for (int k = 0; k < 3; ++k) {
          r.gyro_scale[k] = static_cast<double>(so.gyro_scale(k));
          r.accel_scale[k] = static_cast<double>(so.accel_scale(k));
        }
      }
    }
    if (smooth) {
      if (!smoothing.AddRow(r)) return smoothing.error();
    } else {
      write_row(r);
    }
    ++written;
    if (tty && (samples & 1023) == 0) {
      const int pct = static_cast<int>(100.0 * progress);
      if (pct != last_pct) {
        last_pct = pct;
        std::fprintf(stderr, "\rtnav ins: [%-50.*s] %3d%%", pct / 2, "##################################################", pct);
      }
    }
      return std::string();
  };
  if (!cfg.tnr) {
  while (imu.Next(&row)) {
    if (row.size() != 7) {
      imu.set_error("expected 7 columns (t dthx dthy dthz dvx dvy dvz), got " + std::to_string(row.size()));
      return fail(imu.error());
    }
    const double t = row[0];
    if (!(t > t_prev)) return fail(imu.Where() + (t == t_prev ? "repeated time" : "time goes backwards"));
    // The filter bridges a gap in 0.5 s predictions: a step of years would run practically forever.
    if (const std::string e = first ? std::string() : input::CheckImuStep(t_prev, t); !e.empty()) {
      return fail(imu.Where() + e);
    }
    double dt = t - t_prev;
    if (first) {
      t0 = t;
      dt = cfg.rate_hz > 0 ? 1.0 / cfg.rate_hz : 0.005;
    } else if (cfg.rate_hz > 0 && dt > 1.5 / cfg.rate_hz) {
      dt = 1.0 / cfg.rate_hz;  // a gap: the increments cover one nominal interval, the filter bridges the rest
    } else if (cfg.rate_hz <= 0 && dt > 0.1) {
      dt = 0.005;
    }
    first = false;
    t_prev = t;
    if (t < cfg.start_s) continue;
    if (t > cfg.end_s) break;
    // Feed every auxiliary sample valid up to this IMU time.
    for (Src& s : srcs) {
      AuxStream& a = *s.s;
      while (a.open && a.have && a.row[0] <= t) {
        const std::vector<double>& r = a.row;
        if (r[0] >= cfg.start_s) {
          overlap = true;
          if (&a == &gnss) {
            if (cfg.outages.Inside(r[0])) {
              ++gnss_dropped_outage;
            } else {
              ins::GnssSample<T> g;
              g.t_us = Us(r[0], t0);
              g.lat_rad = r[1] * kRadPerDeg;
              g.lon_rad = r[2] * kRadPerDeg;
              g.h_m = static_cast<T>(r[3]);
              g.pos_std_ned_m = tn::math::Vec3<double>(r[4], r[5], r[6]).cast<T>();
              if (r.size() == 13) {
                g.has_vel = true;
                g.vel_ned_mps = tn::math::Vec3<double>(r[7], r[8], r[9]).cast<T>();
                g.vel_std_ned_mps = tn::math::Vec3<double>(r[10], r[11], r[12]).cast<T>();
              }
              const ins::InsStatus st = filter.AddGnss(g);
              if (st == ins::InsStatus::kOutOfRange || st == ins::InsStatus::kNonFinite) {
                a.reader.set_error("GNSS row out of range (|lat| > 89.9 deg or a sigma <= 0)");
                return fail(a.reader.error());
              }
              ++gnss_fed;
            }
          } else if (&a == &mag) {
            ins::MagSample<T> m;
            m.t_us = Us(r[0], t0);
            tn::math::Vec3<double> mb(r[1], r[2], r[3]);
            if (cfg.flu) mb = tn::math::Vec3<double>(mb.x(), -mb.y(), -mb.z());
            m.mag_body = mb.cast<T>();
            (void)filter.AddMag(m);
            ++mag_fed;
          } else {
            ins::BaroSample<T> b;
            b.t_us = Us(r[0], t0);
            b.height_m = static_cast<T>(r[1]);
            (void)filter.AddBaro(b);
            ++baro_fed;
          }
        }
        if (!a.Advance()) return fail(a.reader.error());
      }
    }
    const std::string e = process_imu(t, tn::math::Vec3<double>(row[1], row[2], row[3]),
                                      tn::math::Vec3<double>(row[4], row[5], row[6]), dt, imu.progress());
    if (!e.empty()) return fail(e.rfind("IMU", 0) == 0 ? imu.Where() + e : e);
  }
  if (!imu.error().empty()) return fail(imu.error());
  } else {
    // The unit's recording: IMU, GPS, magnetometer and barometer from one file (tnav_ins_tnr.hpp).
    tn::host::TnrEvent ev;
    std::string terr;
    t0 = 0.0;
    double t_prev_imu = 0.0;
    bool have_imu = false;
    while (tnr.Next(&ev, &terr)) {
      const double t = static_cast<double>(ev.t_us) * 1e-6;
      if (t < cfg.start_s) continue;
      if (t > cfg.end_s) break;
      overlap = true;
      if (ev.kind == tn::host::TnrEvent::kImu) {
        // As for a text file: a frame whose time is far out would make the filter bridge it forever.
        if (const std::string e = have_imu ? input::CheckImuStep(t_prev_imu, t) : std::string(); !e.empty()) {
          return fail(o.at("imu") + ": " + e);
        }
        t_prev_imu = t;
        have_imu = true;
        const std::string e = process_imu(t, tn::math::Vec3<double>(ev.dtheta_rad[0], ev.dtheta_rad[1], ev.dtheta_rad[2]),
                                          tn::math::Vec3<double>(ev.dv_mps[0], ev.dv_mps[1], ev.dv_mps[2]), ev.dt_s,
                                          tnr.progress());
        if (!e.empty()) return fail(o.at("imu") + ": " + e);
      } else if (ev.kind == tn::host::TnrEvent::kGnss) {
        if (cfg.outages.Inside(t)) {
          ++gnss_dropped_outage;
          continue;
        }
        ins::GnssSample<T> g;
        g.t_us = Us(t, t0);
        g.lat_rad = ev.lat_deg * kRadPerDeg;
        g.lon_rad = ev.lon_deg * kRadPerDeg;
        g.h_m = static_cast<T>(ev.h_m);
        g.pos_std_ned_m = tn::math::Vec3<double>(ev.pos_std_m[0], ev.pos_std_m[1], ev.pos_std_m[2]).cast<T>();
        g.has_vel = ev.has_vel;
        g.vel_ned_mps = tn::math::Vec3<double>(ev.vel_ned_mps[0], ev.vel_ned_mps[1], ev.vel_ned_mps[2]).cast<T>();
        g.vel_std_ned_mps = tn::math::Vec3<double>(ev.vel_std_mps[0], ev.vel_std_mps[1], ev.vel_std_mps[2]).cast<T>();
        if (filter.AddGnss(g) != ins::InsStatus::kNonFinite) ++gnss_fed;
      } else if (ev.kind == tn::host::TnrEvent::kMag) {
        ins::MagSample<T> m;
        m.t_us = Us(t, t0);
        m.mag_body = tn::math::Vec3<double>(ev.mag_ut[0], ev.mag_ut[1], ev.mag_ut[2]).cast<T>();
        (void)filter.AddMag(m);
        ++mag_fed;
      } else {
        ins::BaroSample<T> b;
        b.t_us = Us(t, t0);
        b.height_m = static_cast<T>(ev.baro_h_m);
        (void)filter.AddBaro(b);
        ++baro_fed;
      }
    }
    if (!terr.empty()) return fail(terr);
  }
  if (tty) std::fprintf(stderr, "\r%80s\r", "");
  if (smooth && !smoothing.Finish(write_row)) return fail(smoothing.error());
  if (samples == 0) return fail(o.at("imu") + ": no IMU samples in the selected time range");
  if ((gnss.open || mag.open || baro.open) && !overlap) {
    return fail("the GNSS/mag/baro files do not overlap the IMU file in time");
  }
  {
    std::string oerr;
    if (!out_file.Commit(oerr) || !out_std_file.Commit(oerr) || !out_err_file.Commit(oerr)) return fail(oerr);
  }
  if (filter.imu_rejected() > 0 && !cfg.json) {
    std::fprintf(stderr, "tnav ins: warning: %u IMU samples rejected (non-finite, or beyond %.0f rad/s or %.0f m/s^2)\n",
                 filter.imu_rejected(), ins::kMaxImuRate_radps, ins::kMaxImuSpecificForce_mps2);
  }
  const double cpu_s = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  if (cfg.json) {
    const ins::MeasStats& gp = filter.stats(ins::kMeasGnssPos);
    const ins::MeasStats& gv = filter.stats(ins::kMeasGnssVel);
    const ins::MeasStats& mm = filter.stats(ins::kMeasMag);
    const ins::MeasStats& bb = filter.stats(ins::kMeasBaro);
    const ins::MeasStats& nh = filter.stats(ins::kMeasNhc);
    std::string smooth_json;  // --smooth: the nodes of the backward pass and the cuts in their chain
    if (smooth) {
      smooth_json = ",\n \"smoother\": {\"nodes\": " + std::to_string(smoothing.nodes()) +
                    ", \"cuts\": " + std::to_string(smoothing.cuts()) + "}";
    }
    // Every measurement kind of the filter's table (math::ins::kMeasKindTable): a new kind shows here at once.
    std::string meas_json = ",\n \"meas\": {";
    for (const ins::MeasKindInfo& k : ins::kMeasKindTable) {
      const ins::MeasStats& m = filter.stats(k.kind);
      char b[400];
      std::snprintf(b, sizeof b,
                    "%s\"%s\": {\"dim\": %d, \"ratio\": %.3f, \"used\": %u, \"rejected\": %u, \"resets\": %u,"
                    " \"too_late\": %u, \"buffer_full\": %u, \"nis\": %.3f, \"verdict\": \"%s\","
                    " \"noise_scale\": %.3f}",
                    k.kind == 0 ? "" : ", ", k.name, k.dim, static_cast<double>(m.test_ratio), m.used, m.rejected,
                    m.resets, m.too_late, m.buffer_full, static_cast<double>(m.nis_mean),
                    ins::MeasVerdictName(m.verdict), static_cast<double>(m.noise_scale));
      meas_json += b;
    }
    meas_json += "}";
    std::string scale_json;  // --scale-factors: the final estimates and their 1-sigma
    if constexpr (kScale) {
      const ins::InsScaleOutput<T> so = filter.ScaleOutput();
      char b[320];
      auto d = [](T v) { return static_cast<double>(v) * 1e6; };
      std::snprintf(b, sizeof b,
                    ",\n \"scale_ppm\": {\"gyro\": [%.1f, %.1f, %.1f], \"gyro_std\": [%.1f, %.1f, %.1f],"
                    " \"accel\": [%.1f, %.1f, %.1f], \"accel_std\": [%.1f, %.1f, %.1f]}",
                    d(so.gyro_scale(0)), d(so.gyro_scale(1)), d(so.gyro_scale(2)), d(so.gyro_scale_std(0)),
                    d(so.gyro_scale_std(1)), d(so.gyro_scale_std(2)), d(so.accel_scale(0)), d(so.accel_scale(1)),
                    d(so.accel_scale(2)), d(so.accel_scale_std(0)), d(so.accel_scale_std(1)), d(so.accel_scale_std(2)));
      scale_json = b;
    }
    std::printf(
        "{\"samples\": %ld, \"rows\": %ld, \"precision\": \"%s\", \"aligned\": %s,\n"
        " \"gnss\": {\"fed\": %u, \"outage_dropped\": %u, \"pos_used\": %u, \"pos_rejected\": %u, \"pos_resets\": %u,"
        " \"vel_used\": %u, \"vel_rejected\": %u},\n"
        " \"mag\": {\"fed\": %u, \"used\": %u, \"rejected\": %u, \"yaw_resets\": %u},\n"
        " \"baro\": {\"fed\": %u, \"used\": %u, \"rejected\": %u},\n"
        " \"nhc\": {\"used\": %u, \"rejected\": %u},\n"
        " \"still\": {\"fed\": %u, \"used\": %u, \"rejected\": %u},\n"
        " \"imu_gaps\": %u, \"imu_rejected\": %u, \"covariance_resets\": %u, \"bias_holds\": %u, \"cpu_s\": %.3f, \"wall_s\": %.3f%s%s%s}\n",
        samples, written, sizeof(T) == 4 ? "float" : "double", filter.aligned() ? "true" : "false", gnss_fed,
        gnss_dropped_outage, gp.used, gp.rejected, gp.resets, gv.used, gv.rejected, mag_fed, mm.used, mm.rejected,
        mm.resets, baro_fed, bb.used, bb.rejected, nh.used, nh.rejected, still_fed,
        filter.stats(ins::kMeasStill).used, filter.stats(ins::kMeasStill).rejected, filter.imu_gaps(),
        filter.imu_rejected(), filter.covariance_resets(), filter.bias_holds(), cpu_s, wall_s, meas_json.c_str(), scale_json.c_str(),
        smooth_json.c_str());
  }
  return 0;
}

// ------------------------------------------------------------------------------------------------ score
struct NavRow {
  double t = 0, lat = 0, lon = 0, h = 0, v[3] = {}, att[3] = {};
};

// A solution reader that skips rows with NaN (before alignment).
class NavReader {
 public:
  bool Open(const std::string& path, const char* what, std::string* err) {
    return in_.Open(path, what, err, /*allow_nan=*/true);
  }
  bool Next(NavRow* row, std::string* err) {
    std::vector<double> v;
    while (in_.Next(&v)) {
      if (v.size() != 11) {
        *err = in_.Where() + "expected 11 columns (week t lat lon h vN vE vD roll pitch yaw), got " +
               std::to_string(v.size());
        return false;
      }
      if (!(v[1] > last_t_)) {
        *err = in_.Where() + "time not increasing";
        return false;
      }
      last_t_ = v[1];
      bool has_nan = false;
      for (double x : v) has_nan = has_nan || std::isnan(x);
      if (has_nan) continue;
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
  double last_t_ = -1e300;
};

double WrapDeg(double a) {
  a = std::fmod(a + 180.0, 360.0);
  if (a < 0) a += 360.0;
  return a - 180.0;
}

int Score(const std::string& sol_path, const std::string& truth_path, double skip_s, const std::string& outages_path,
          bool json);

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
int Score(const std::string& sol_path, const std::string& truth_path, double skip_s, const std::string& outages_path,
          bool json) {
  const std::string pos[2] = {sol_path, truth_path};
  Outages outages;
  std::string err;
  if (!outages_path.empty() && !ReadOutages(outages_path, &outages, &err)) {
    std::fprintf(stderr, "tnav ins: error: %s\n", err.c_str());
    return 1;
  }
  NavReader sol, truth;
  if (!sol.Open(pos[0], "solution", &err) || !truth.Open(pos[1], "truth", &err)) {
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
  double sum_h2 = 0, max_h = 0, sum_v2 = 0, sum_vel2[3] = {}, sum_att2[3] = {};
  long n = 0;
  std::vector<double> win_max_h(outages.windows.size(), 0.0), win_max_v(outages.windows.size(), 0.0);
  std::vector<long> win_n(outages.windows.size(), 0);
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
    auto lerp = [&](double x, double y) { return x + w * (y - x); };
    const double lat = lerp(a.lat, b.lat), lon = lerp(a.lon, b.lon), h = lerp(a.h, b.h);
    const double sl = std::sin(lat * kRadPerDeg);
    const double rm = tn::math::MeridianRadiusFromSin_m<double>(sl) + h;
    const double rn = tn::math::PrimeVerticalRadiusFromSin_m<double>(sl) + h;
    const double dn = (s.lat - lat) * kRadPerDeg * rm,
                 de = WrapDeg(s.lon - lon) * kRadPerDeg * rn * std::cos(lat * kRadPerDeg);
    const double dh = s.h - h;
    const double eh = std::sqrt(dn * dn + de * de);
    sum_h2 += eh * eh;
    max_h = std::max(max_h, eh);
    sum_v2 += dh * dh;
    for (int k = 0; k < 3; ++k) {
      const double dv = s.v[k] - lerp(a.v[k], b.v[k]);
      sum_vel2[k] += dv * dv;
      const double at = a.att[k] + w * WrapDeg(b.att[k] - a.att[k]);
      const double da = WrapDeg(s.att[k] - at);
      sum_att2[k] += da * da;
    }
    ++n;
    for (size_t k = 0; k < outages.windows.size(); ++k) {
      if (s.t >= outages.windows[k].first && s.t <= outages.windows[k].second) {
        win_max_h[k] = std::max(win_max_h[k], eh);
        win_max_v[k] = std::max(win_max_v[k], std::fabs(dh));
        ++win_n[k];
      }
    }
  }
  if (!err.empty()) return bad(err);
  if (n == 0) return bad("no solution rows overlap the truth after --skip-s");
  const double dn_ = static_cast<double>(n);
  const char* names[] = {"pos_h_rms_m", "pos_h_max_m", "pos_v_rms_m", "vel_n_rms_mps", "vel_e_rms_mps",
                         "vel_d_rms_mps", "roll_rms_deg", "pitch_rms_deg", "yaw_rms_deg"};
  const double vals[] = {std::sqrt(sum_h2 / dn_), max_h, std::sqrt(sum_v2 / dn_), std::sqrt(sum_vel2[0] / dn_),
                         std::sqrt(sum_vel2[1] / dn_), std::sqrt(sum_vel2[2] / dn_), std::sqrt(sum_att2[0] / dn_),
                         std::sqrt(sum_att2[1] / dn_), std::sqrt(sum_att2[2] / dn_)};
  double rms_max_h = 0, rms_max_v = 0;
  long nw = 0;
  for (size_t k = 0; k < outages.windows.size(); ++k) {
    if (win_n[k] == 0) continue;
    rms_max_h += win_max_h[k] * win_max_h[k];
    rms_max_v += win_max_v[k] * win_max_v[k];
    ++nw;
  }
  if (nw > 0) {
    rms_max_h = std::sqrt(rms_max_h / static_cast<double>(nw));
    rms_max_v = std::sqrt(rms_max_v / static_cast<double>(nw));
  }
  // A window without a solution row in it has no maximum: "no data" (JSON null), never a perfect 0; the
  // rms of the maxima is over the windows with data (null when none has any).
  const auto json_num = [](bool have, double v) {
    char num[32];
    std::snprintf(num, sizeof num, "%.4f", v);
    return have ? std::string(num) : std::string("null");
  };
  if (json) {
    std::printf("{\"rows\": %ld", n);
    for (int k = 0; k < 9; ++k) std::printf(", \"%s\": %.4f", names[k], vals[k]);
    if (!outages.windows.empty()) {
      std::printf(", \"outage_h_max_m\": [");
      for (size_t k = 0; k < outages.windows.size(); ++k) {
        std::printf("%s%s", k ? ", " : "", json_num(win_n[k] > 0, win_max_h[k]).c_str());
      }
      std::printf("], \"outage_rows\": [");
      for (size_t k = 0; k < outages.windows.size(); ++k) std::printf("%s%ld", k ? ", " : "", win_n[k]);
      std::printf("], \"outage_h_rms_of_max_m\": %s, \"outage_v_rms_of_max_m\": %s",
                  json_num(nw > 0, rms_max_h).c_str(), json_num(nw > 0, rms_max_v).c_str());
    }
    std::printf("}\n");
  } else {
    std::printf("rows %ld\n", n);
    for (int k = 0; k < 9; ++k) std::printf("%-22s %.4f\n", names[k], vals[k]);
    if (!outages.windows.empty()) {
      for (size_t k = 0; k < outages.windows.size(); ++k) {
        if (win_n[k] == 0) {
          std::printf("outage %.1f-%.1f s no data (no solution row in the window)\n", outages.windows[k].first,
                      outages.windows[k].second);
          continue;
        }
        std::printf("outage %.1f-%.1f s h_max_m %.4f v_max_m %.4f\n", outages.windows[k].first,
                    outages.windows[k].second, win_max_h[k], win_max_v[k]);
      }
      if (nw > 0) {
        std::printf("%-22s %.4f\n%-22s %.4f\n", "outage_h_rms_of_max_m", rms_max_h, "outage_v_rms_of_max_m", rms_max_v);
      } else {
        std::printf("%-22s no data\n%-22s no data\n", "outage_h_rms_of_max_m", "outage_v_rms_of_max_m");
      }
    }
  }
  return 0;
}

// tnav ins --log FLIGHT: the flight log imported into a private directory (tn::flightlog::ImportFlightLog), run
// as its text set, the onboard solution copied beside the output (OUT.onboard.nav) and scored as a truth.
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
                   "tnav ins: error: '%s' holds no GPS fix (no GPS record with status >= 3 in its %llu bytes): nothing "
                   "to navigate against\n",
                   log.c_str(), static_cast<unsigned long long>(res.summary.report.bytes));
      return 1;
    }
    (*o)["imu"] = dir_ + "/imu.txt";
    (*o)["gnss"] = dir_ + "/gnss.txt";
    if (res.baro_rows > 0) (*o)["baro"] = dir_ + "/baro.txt";
    have_reference_ = res.reference_rows > 0;
    std::fprintf(stderr, "tnav ins: %s: IMU #%d (%llu rows), GNSS %llu fixes, baro %llu rows, onboard %s\n", log.c_str(),
                 res.imu, static_cast<unsigned long long>(res.imu_rows), static_cast<unsigned long long>(res.gnss_rows),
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
      std::fprintf(stderr, "tnav ins: error: %s\n", err.empty() ? ("cannot write '" + copy + "'").c_str() : err.c_str());
      return 1;
    }
    if (!json) std::printf("score against the onboard solution (%s):\n", copy.c_str());
    return Score(out, copy, 30.0, "", json);
  }

 private:
  void Remove() {
    if (dir_.empty()) return;
    for (const std::string& f : tn::flightlog::ImportOutputs(dir_)) ::unlink(f.c_str());
    ::rmdir(dir_.c_str());
    dir_.clear();
  }
  std::string dir_;
  bool have_reference_ = false;
};

int RunIns(int argc, char** argv) {
#ifdef TNAV_INS_HAVE_BROAD
  // The runner gets this subcommand's argv (argv[0] "ins"), the scorer its own (argv[0] "score": as
  // RunInsScoreBroad parses from argv[1] and its tests call it).
  const bool is_score = argc >= 2 && std::strcmp(argv[1], "score") == 0;
  for (int i = 1; i < argc; ++i) {
    if (is_score && std::strcmp(argv[i], "--broad") == 0) return tn::host::RunInsScoreBroad(argc - 1, argv + 1);
    if (!is_score && std::strcmp(argv[i], "--imu-format") == 0 && i + 1 < argc &&
        std::strcmp(argv[i + 1], "broad") == 0) {
      return tn::host::RunInsBroad(argc, argv);
    }
  }
#endif
  if (argc >= 2 && std::strcmp(argv[1], "score") == 0) return RunScore(argc, argv);
  RunConfig cfg;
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
    if (!ReadConfig(cli.at("config"), &cfg.opts, &err)) {
      std::fprintf(stderr, "tnav ins: error: %s\n", err.c_str());
      return 1;
    }
  }
  for (const auto& kv : cli) cfg.opts[kv.first] = kv.second;
  Options& o = cfg.opts;
  LogRun log_run;
  if (o.count("log")) {
    for (const char* flag : {"imu", "gnss", "mag", "baro", "imu-format", "imu-frame"}) {
      if (o.count(flag)) return ArgError(std::string("--") + flag + " does not go with --log (the flight log holds the sensors)");
    }
    if (!o.count("out")) return ArgError("--out FILE.nav is required");
    std::string err;
    if (!tn::host::CheckOutputsAreNotInputs({o.at("log")}, {o.at("out"), o.at("out") + ".std", o.at("out") + ".err",
                                                             o.at("out") + ".onboard.nav"},
                                            err)) {
      return ArgError(err);
    }
    if (const int rc = log_run.Import(o.at("log"), &o); rc != 0) return rc;
  }
  if (!o.count("imu")) return ArgError("--imu FILE is required");
  if (!o.count("out")) return ArgError("--out FILE.nav is required");
  {
    std::vector<std::string> inputs;
    for (const char* flag : {"imu", "gnss", "mag", "baro", "config", "gnss-outages"}) {
      if (o.count(flag)) inputs.push_back(o.at(flag));
    }
    const std::string& out = o.at("out");
    std::string err;
    if (!tn::host::CheckOutputsAreNotInputs(inputs, {out, out + ".std", out + ".err"}, err)) return ArgError(err);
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
  if (o.count("imu-rate-hz") && (!ParseDouble(o.at("imu-rate-hz"), &cfg.rate_hz) || cfg.rate_hz <= 0 || cfg.rate_hz > 10000)) {
    return ArgError("--imu-rate-hz needs a rate in (0, 10000]");
  }
  if (o.count("start-s") && !ParseDouble(o.at("start-s"), &cfg.start_s)) return ArgError("--start-s needs a number");
  if (o.count("end-s") && !ParseDouble(o.at("end-s"), &cfg.end_s)) return ArgError("--end-s needs a number");
  if (!(cfg.end_s > cfg.start_s)) return ArgError("--end-s must be after --start-s");
  const int n_init = static_cast<int>(o.count("init-lla-deg-m") + o.count("init-vel-ned-mps") + o.count("init-att-deg"));
  if (n_init != 0 && n_init != 3) {
    return ArgError("--init-lla-deg-m, --init-vel-ned-mps and --init-att-deg go together (got " + std::to_string(n_init) + " of 3)");
  }
  if (n_init == 3) {
    if (!ParseList(o.at("init-lla-deg-m"), 3, cfg.init_lla, false) || std::fabs(cfg.init_lla[0]) > 89.9) {
      return ArgError("--init-lla-deg-m needs LAT,LON,H with |LAT| <= 89.9");
    }
    if (!ParseList(o.at("init-vel-ned-mps"), 3, cfg.init_vel, false)) return ArgError("--init-vel-ned-mps needs VN,VE,VD");
    if (!ParseList(o.at("init-att-deg"), 3, cfg.init_att, false) || std::fabs(cfg.init_att[1]) > 90.0) {
      return ArgError("--init-att-deg needs ROLL,PITCH,YAW with |PITCH| <= 90");
    }
    cfg.have_init = true;
  }
  if (o.count("gnss-outages")) {
    std::string err;
    if (!ReadOutages(o.at("gnss-outages"), &cfg.outages, &err)) {
      std::fprintf(stderr, "tnav ins: error: %s\n", err.c_str());
      return 1;
    }
  }
  cfg.tnr = tn::host::IsTnrFile(o.at("imu"));
  if (cfg.tnr && (o.count("gnss") || o.count("mag") || o.count("baro"))) {
    return ArgError("--gnss/--mag/--baro do not go with a .tnr input (the recording holds its own GPS, magnetometer and barometer)");
  }
  cfg.still.enabled = o.count("no-still") == 0;
  cfg.json = o.count("json") != 0;
  if (!o.count("scale-factors") && (o.count("gyro-scale-init-std-ppm") || o.count("accel-scale-init-std-ppm"))) {
    return ArgError("--gyro-scale-init-std-ppm and --accel-scale-init-std-ppm need --scale-factors");
  }
  if (o.count("smooth") && o.count("float")) {
    return ArgError("--smooth runs in double (the post-processing smoother has no float build): drop --float");
  }
  int rc = 0;
  if (o.count("scale-factors")) {
    rc = o.count("float") ? Run<float, ins::kNumStatesScale>(cfg) : Run<double, ins::kNumStatesScale>(cfg);
  } else {
    rc = o.count("float") ? Run<float>(cfg) : Run<double>(cfg);
  }
  if (rc != 0 || !log_run.active()) return rc;
  return log_run.Finish(o.at("out"), cfg.json);
}

}  // namespace

TNAV_COMMAND(ins, "GNSS/INS post-processing with the unit's estimator; 'ins score' against a truth", RunIns);
