// `tnav ins --imu-format broad` and `tnav ins score --broad`: see tnav_ins_broad.hpp.
#include "host_sim/tools/tnav_ins_broad.hpp"

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "host_sim/host_io.hpp"
#include "host_sim/tools/csv_util.hpp"
#include "host_sim/tools/tnav_ins_input.hpp"
#include "math/ins/attitude_filter.hpp"
#include "math/rotation.hpp"
#include "math/units.hpp"

namespace tn::host {
namespace {

using math::kRadPerDeg;

// q_ned_from_enu: 180 deg about (1, 1, 0)/sqrt(2) (swaps x and y, flips z); q_flu_from_frd: 180 deg about x.
const Eigen::Quaterniond& QNedFromEnu() {
  static const Eigen::Quaterniond q(0.0, std::sqrt(0.5), std::sqrt(0.5), 0.0);
  return q;
}
const Eigen::Quaterniond& QFluFromFrd() {
  static const Eigen::Quaterniond q(0.0, 1.0, 0.0, 0.0);
  return q;
}

// Parses one number from [b, e); true only if the whole cell is a number (blanks allowed) by the one rule of
// every tnav input (csv::ParseDecimal), or "nan" / "NaN" / "-nan" (the trials' lost optical markers, a
// solution's rows before alignment); callers decide whether NaN is allowed.
bool ParseCell(const char* b, const char* e, double* out) {
  while (b < e && (*b == ' ' || *b == '\t')) ++b;
  while (e > b && (e[-1] == ' ' || e[-1] == '\t' || e[-1] == '\r')) --e;
  const std::string cell(b, e);
  if (cell == "nan" || cell == "NaN" || cell == "-nan") {
    *out = std::nan("");
    return true;
  }
  return cell.find('\0') == std::string::npos && tn::host::tools::csv::ParseDecimal(cell.c_str(), out);
}

int Usage(std::FILE* out, int code) {
  std::fprintf(
      out,
      "usage: tnav ins --imu TRIAL.csv --imu-format broad --out FILE.nav [--imu-frame flu|frd]\n"
      "                [--arw-deg-rt-h A] [--gyro-bias-std-deg-h G] [--bias-corr-time-s T]\n"
      "                [--gyro-bias-init-deg-h X,Y,Z] [--gyro-bias-init-std-deg-h S]\n"
      "                [--init-att-deg ROLL,PITCH,YAW] [--start-s T0] [--end-s T1] [--float]\n"
      "                [--config FILE.json] [--json]\n"
      "       tnav ins score SOLUTION.nav TRIAL.csv --broad [--json]\n"
      "Attitude and heading reference (no GNSS): one row per IMU sample, week t lat lon h vN vE vD roll "
      "pitch\n"
      "yaw (deg), NaN position and velocity, body FRD w.r.t. NED with x = magnetic north. BROAD files are\n"
      "in the FLU sensor frame (the default --imu-frame for this format). Accelerometer flags\n"
      "(--vrw-mps-rt-h, --accel-bias-*) are accepted and unused. docs/estimator_attitude.md.\n");
  return code;
}

int ArgError(const char* cmd, const std::string& msg) {
  std::fprintf(stderr, "tnav %s: error: %s\n", cmd, msg.c_str());
  return 2;
}

bool ParseTriple(const std::string& s, double v[3]) {
  std::string t = s;
  for (char& c : t) {
    if (c == '[' || c == ']') c = ' ';
  }
  const char* p = t.c_str();
  for (int k = 0; k < 3; ++k) {
    const char* q = std::strchr(p, ',');
    const char* e = (k < 2) ? q : p + std::strlen(p);
    if (e == nullptr) return false;
    if (!ParseCell(p, e, &v[k]) || !std::isfinite(v[k])) return false;
    p = e + (k < 2 ? 1 : 0);
  }
  return true;
}

// Options of the attitude-only run.
struct Options {
  std::string imu, out, format, frame = "flu";
  bool json = false, use_float = false;
  double start_s = -INFINITY, end_s = INFINITY;
  bool have_arw = false, have_bias_std = false, have_corr = false, have_init_std = false;
  double arw_deg_rt_h = 0, bias_std_deg_h = 0, corr_s = 0, init_std_deg_h = 0;
  bool have_bias_init = false, have_att = false;
  double bias_init_deg_h[3] = {0, 0, 0}, att_deg[3] = {0, 0, 0};
};

// Applies one option (key without dashes, '-' or '_' separated) with its value. Returns "" or the error.
std::string ApplyOption(Options* o, std::string key, const std::string& val) {
  for (char& c : key) {
    if (c == '_') c = '-';
  }
  auto num = [&](double* out) -> std::string {
    if (!ParseCell(val.data(), val.data() + val.size(), out) || !std::isfinite(*out)) {
      return "--" + key + ": not a finite number: '" + val + "'";
    }
    return "";
  };
  std::string e;
  if (key == "imu") {
    o->imu = val;
  } else if (key == "out") {
    o->out = val;
  } else if (key == "imu-format") {
    o->format = val;
  } else if (key == "imu-frame") {
    if (val != "flu" && val != "frd") return "--imu-frame must be flu or frd, not '" + val + "'";
    o->frame = val;
  } else if (key == "start-s") {
    e = num(&o->start_s);
  } else if (key == "end-s") {
    e = num(&o->end_s);
  } else if (key == "arw-deg-rt-h") {
    e = num(&o->arw_deg_rt_h);
    o->have_arw = true;
    if (e.empty() && !(o->arw_deg_rt_h > 0)) e = "--arw-deg-rt-h must be > 0";
  } else if (key == "gyro-bias-std-deg-h") {
    e = num(&o->bias_std_deg_h);
    o->have_bias_std = true;
    if (e.empty() && !(o->bias_std_deg_h >= 0)) e = "--gyro-bias-std-deg-h must be >= 0";
  } else if (key == "bias-corr-time-s") {
    e = num(&o->corr_s);
    o->have_corr = true;
    if (e.empty() && !(o->corr_s > 0)) e = "--bias-corr-time-s must be > 0";
  } else if (key == "gyro-bias-init-std-deg-h") {
    e = num(&o->init_std_deg_h);
    o->have_init_std = true;
    if (e.empty() && !(o->init_std_deg_h > 0)) e = "--gyro-bias-init-std-deg-h must be > 0";
  } else if (key == "gyro-bias-init-deg-h") {
    if (!ParseTriple(val, o->bias_init_deg_h)) return "--gyro-bias-init-deg-h needs X,Y,Z (deg/h)";
    o->have_bias_init = true;
  } else if (key == "init-att-deg") {
    if (!ParseTriple(val, o->att_deg)) return "--init-att-deg needs ROLL,PITCH,YAW (deg)";
    o->have_att = true;
  } else if (key == "vrw-mps-rt-h" || key == "accel-bias-std-mgal" || key == "accel-bias-init-std-mgal") {
    double unused = 0;
    e = num(&unused);
  } else if (key == "accel-bias-init-mps2") {
    double unused[3];
    if (!ParseTriple(val, unused)) return "--accel-bias-init-mps2 needs X,Y,Z (m/s^2)";
  } else if (key == "gnss" || key == "mag" || key == "baro" || key == "gnss-outages" ||
             key == "lever-arm-m" || key == "init-lla-deg-m" || key == "init-vel-ned-mps" ||
             key == "imu-rate-hz") {
    return "--" + key +
           " does not apply to --imu-format broad (attitude only; the file carries its own time "
           "and magnetometer)";
  } else {
    return "unknown option '--" + key + "'";
  }
  return e;
}

// --config: the strict JSON reader of tnav ins (tnav_ins_input.hpp: typed keys, no duplicates, nothing after
// the object), then the same checks as the flags.
std::string ReadConfig(const std::string& path, Options* o) {
  std::vector<tn::host::tools::ins_input::ConfigEntry> entries;
  std::string err;
  if (!tn::host::tools::ins_input::ReadConfigFile(path, &entries, &err)) return err;
  for (const auto& e : entries) {
    if (e.flag == "json" || e.flag == "float") {
      (e.flag == "json" ? o->json : o->use_float) = e.value == "true";
    } else if (e.flag == "smooth" || e.flag == "nhc" || e.flag == "no-still" || e.flag == "scale-factors") {
      if (e.value == "true")
        return path + ": '" + e.key + "' does not apply to --imu-format broad (attitude only)";
    } else {
      const std::string a = ApplyOption(o, e.flag, e.value);
      if (!a.empty()) return path + ": " + a;
    }
  }
  return "";
}

template <typename T>
math::ins::AttitudeFilterParams<T> FilterParams(const Options& o) {
  math::ins::AttitudeFilterParams<T> p;
  if (o.have_arw) p.gyro_arw_radps_rthz = static_cast<T>(o.arw_deg_rt_h * kRadPerDeg / 60.0);
  if (o.have_bias_std) p.gyro_bias_std_radps = static_cast<T>(o.bias_std_deg_h * kRadPerDeg / 3600.0);
  if (o.have_corr) p.gyro_bias_corr_time_s = static_cast<T>(o.corr_s);
  if (o.have_init_std) p.gyro_bias_init_std_radps = static_cast<T>(o.init_std_deg_h * kRadPerDeg / 3600.0);
  return p;
}

// The first sample: the given attitude (--init-att-deg) or the filter's own alignment, then the given bias.
template <typename T>
bool StartFilter(const Options& o, const math::Vec3<T>& gyr, const math::Vec3<T>& acc,
                 const math::Vec3<T>& mag, math::ins::AttitudeFilter<T>* filter) {
  using V3 = math::Vec3<T>;
  bool ok;
  if (o.have_att) {
    math::Euler<T> e;
    e.roll_rad = static_cast<T>(o.att_deg[0] * kRadPerDeg);
    e.pitch_rad = static_cast<T>(o.att_deg[1] * kRadPerDeg);
    e.yaw_rad = static_cast<T>(o.att_deg[2] * kRadPerDeg);
    ok = filter->SetAttitude(math::QuatFromEuler<T>(e));
  } else {
    ok = filter->Update(T(0.01), gyr, acc, mag, true);
  }
  if (ok && o.have_bias_init) {
    ok = filter->SetGyroBias(V3(static_cast<T>(o.bias_init_deg_h[0] * kRadPerDeg / 3600.0),
                                static_cast<T>(o.bias_init_deg_h[1] * kRadPerDeg / 3600.0),
                                static_cast<T>(o.bias_init_deg_h[2] * kRadPerDeg / 3600.0)));
  }
  return ok;
}

// The run's counters on stdout (one JSON line with --json).
template <typename T>
void PrintFilterStatus(const Options& o, const math::ins::AttitudeFilter<T>& filter, long rows,
                       double run_s) {
  const math::ins::AttitudeFilterStatus& s = filter.status();
  const math::Vec3<T> b = filter.gyro_bias_body_radps();
  if (o.json) {
    std::printf(
        "{\"samples\": %ld, \"acc_updates\": %u, \"acc_rejected\": %u, \"mag_updates\": %u, "
        "\"mag_rejected\": %u, "
        "\"mag_disturbed\": %u, \"mag_new_fields\": %u, \"rest_updates\": %u, \"covariance_resets\": %u, "
        "\"gyro_bias_body_deg_h\": [%.3f, %.3f, %.3f], \"precision\": \"%s\", \"run_time_s\": %.3f}\n",
        rows, s.acc_updates, s.acc_rejected, s.mag_updates, s.mag_rejected, s.mag_disturbed, s.mag_new_fields,
        s.rest_updates, s.covariance_resets, static_cast<double>(b.x()) / kRadPerDeg * 3600.0,
        static_cast<double>(b.y()) / kRadPerDeg * 3600.0, static_cast<double>(b.z()) / kRadPerDeg * 3600.0,
        o.use_float ? "float" : "double", run_s);
  } else {
    std::printf("samples %ld  acc updates %u rejected %u  mag updates %u rejected %u disturbed %u  rest %u\n",
                rows, s.acc_updates, s.acc_rejected, s.mag_updates, s.mag_rejected, s.mag_disturbed,
                s.rest_updates);
  }
}

template <typename T>
int RunFilter(const Options& o, BroadReader* reader, std::FILE* out) {
  using V3 = math::Vec3<T>;
  math::ins::AttitudeFilter<T> filter(FilterParams<T>(o));
  const bool flu = o.frame == "flu";
  auto to_body = [flu](const Eigen::Vector3d& v) {
    return flu ? V3(static_cast<T>(v.x()), static_cast<T>(-v.y()), static_cast<T>(-v.z())) : v.cast<T>();
  };
  bool started = false;
  double last_t = 0;
  long rows = 0;
  const auto t0 = std::chrono::steady_clock::now();
  BroadRow r;
  int rc;
  while ((rc = reader->Next(&r)) == 1) {
    if (r.t_s < o.start_s || r.t_s > o.end_s) continue;
    const bool ok =
        started ? filter.Update(static_cast<T>(r.t_s - last_t), to_body(r.gyr_radps), to_body(r.acc_mps2),
                                to_body(r.mag_ut), true)
                : StartFilter(o, to_body(r.gyr_radps), to_body(r.acc_mps2), to_body(r.mag_ut), &filter);
    started = true;
    if (!ok) {
      std::fprintf(stderr, "tnav ins: error: %s line %ld: sample rejected by the filter (time step %.6f s)\n",
                   o.imu.c_str(), r.line, r.t_s - last_t);
      return 1;
    }
    last_t = r.t_s;
    ++rows;
    const math::Euler<double> e =
        math::EulerFromQuat<double>(filter.q_ned_from_body().template cast<double>());
    std::fprintf(out, "0 %.6f nan nan nan nan nan nan %.6f %.6f %.6f\n", r.t_s, e.roll_rad / kRadPerDeg,
                 e.pitch_rad / kRadPerDeg, e.yaw_rad / kRadPerDeg);
  }
  if (rc < 0) {
    std::fprintf(stderr, "tnav ins: error: %s\n", reader->error().c_str());
    return 1;
  }
  if (rows == 0) {
    std::fprintf(stderr, "tnav ins: error: %s: no samples in the selected time range\n", o.imu.c_str());
    return 1;
  }
  PrintFilterStatus(o, filter, rows,
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return 0;
}

}  // namespace

Eigen::Quaterniond NedFrdFromEnuFlu(const Eigen::Quaterniond& q_enu_from_flu) {
  return QNedFromEnu() * q_enu_from_flu * QFluFromFrd();
}

Eigen::Quaterniond EnuFluFromNedFrd(const Eigen::Quaterniond& q_ned_from_frd) {
  return QNedFromEnu().conjugate() * q_ned_from_frd * QFluFromFrd().conjugate();
}

BroadError BroadErrorOf(const Eigen::Quaterniond& q_est, const Eigen::Quaterniond& q_opt) {
  const Eigen::Quaterniond e = q_est.normalized() * q_opt.normalized().conjugate();
  const double w = std::fabs(e.w());
  const double z = std::fabs(e.z());
  BroadError r;
  r.total_rad = 2.0 * std::acos(std::fmin(1.0, w));
  r.heading_rad = 2.0 * std::atan2(z, w);
  r.inclination_rad = 2.0 * std::acos(std::fmin(1.0, std::sqrt(w * w + z * z)));
  return r;
}

BroadReader::~BroadReader() { CloseInput(f_); }

std::string BroadReader::Open(const std::string& path) {
  path_ = path;
  std::string open_err;
  f_ = OpenInput(path, open_err);
  if (f_ == nullptr) return error_ = open_err;
  lines_ = LineReader(f_);
  const LineReader::Status st = lines_.Next(line_);
  if (st == LineReader::kError) return error_ = path + ": " + lines_.error();
  if (st == LineReader::kEnd) return error_ = path + ": empty file (expected a BROAD header)";
  line_no_ = 1;
  int col = 0;
  std::size_t b = 0;
  for (;;) {
    const std::size_t e = line_.find(',', b);
    const std::string name = line_.substr(b, e == std::string::npos ? std::string::npos : e - b);
    static const char* kAxes[3] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k) {
      if (name == std::string("gyr_") + kAxes[k] + "_radps") col_g_[k] = col;
      if (name == std::string("acc_") + kAxes[k] + "_mps2") col_a_[k] = col;
      if (name == std::string("mag_") + kAxes[k] + "_ut") col_m_[k] = col;
      if (name == std::string("opt_q") + kAxes[k]) col_q_[k] = col;
    }
    if (name == "t_s") col_t_ = col;
    if (name == "opt_qw") col_qw_ = col;
    if (name == "movement") col_mv_ = col;
    ++col;
    if (e == std::string::npos) break;
    b = e + 1;
  }
  ncols_ = col;
  if (col_t_ < 0) return error_ = path + " line 1: no t_s column (not a BROAD CSV)";
  for (int k = 0; k < 3; ++k) {
    if (col_g_[k] < 0 || col_a_[k] < 0 || col_m_[k] < 0) {
      return error_ = path + " line 1: missing gyr_*_radps, acc_*_mps2 or mag_*_ut columns (not a BROAD CSV)";
    }
  }
  if (col_qw_ >= 0 && (col_q_[0] < 0 || col_q_[1] < 0 || col_q_[2] < 0)) {
    return error_ = path + " line 1: opt_qw without opt_qx, opt_qy, opt_qz";
  }
  return "";
}

int BroadReader::Next(BroadRow* row) {
  if (f_ == nullptr) {
    if (error_.empty()) error_ = "reader not open";
    return -1;
  }
  for (;;) {
    const LineReader::Status st = lines_.Next(line_);
    if (st == LineReader::kError) {
      error_ = path_ + ": " + lines_.error();
      return -1;
    }
    if (st == LineReader::kEnd) return 0;
    ++line_no_;
    if (!line_.empty()) break;
  }
  auto fail = [&](const std::string& why) {
    error_ = path_ + " line " + std::to_string(line_no_) + ": " + why;
    return -1;
  };
  double v[64];
  if (ncols_ > 64) return fail("too many columns");
  int n = 0;
  const char* p = line_.c_str();
  const char* end = p + line_.size();
  for (;;) {
    const char* c = static_cast<const char*>(std::memchr(p, ',', static_cast<std::size_t>(end - p)));
    const char* e = c == nullptr ? end : c;
    if (n >= ncols_) return fail("more than the header's " + std::to_string(ncols_) + " columns");
    if (!ParseCell(p, e, &v[n])) return fail("column " + std::to_string(n + 1) + " is not a number");
    ++n;
    if (c == nullptr) break;
    p = c + 1;
  }
  if (n != ncols_) {
    return fail(std::to_string(n) + " columns, the header has " + std::to_string(ncols_));
  }
  row->line = line_no_;
  row->t_s = v[col_t_];
  for (int k = 0; k < 3; ++k) {
    row->gyr_radps[k] = v[col_g_[k]];
    row->acc_mps2[k] = v[col_a_[k]];
    row->mag_ut[k] = v[col_m_[k]];
  }
  if (const std::string e = tn::host::tools::ins_input::CheckTime(row->t_s); !e.empty()) return fail(e);
  if (!row->gyr_radps.allFinite() || !row->acc_mps2.allFinite() || !row->mag_ut.allFinite()) {
    return fail("non-finite gyroscope, accelerometer or magnetometer value");
  }
  if (have_last_ && !(row->t_s > last_t_s_)) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "time %.6f s is not after the previous row's %.6f s", row->t_s, last_t_s_);
    return fail(buf);
  }
  if (have_last_) {
    if (const std::string e = tn::host::tools::ins_input::CheckImuStep(last_t_s_, row->t_s); !e.empty())
      return fail(e);
  }
  last_t_s_ = row->t_s;
  have_last_ = true;
  row->has_truth = false;
  if (col_qw_ >= 0) {
    const Eigen::Quaterniond q(v[col_qw_], v[col_q_[0]], v[col_q_[1]], v[col_q_[2]]);
    if (q.coeffs().allFinite() && q.norm() > 0.5) {
      row->q_enu_from_sensor = q.normalized();
      row->has_truth = true;
    }
  }
  row->movement = col_mv_ >= 0 && v[col_mv_] == 1.0;
  return 1;
}

int RunInsBroad(int argc, char** argv) {
  Options o;
  std::string config;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") return Usage(stdout, 0);
    if (a == "--json") {
      o.json = true;
      continue;
    }
    if (a == "--float") {
      o.use_float = true;
      continue;
    }
    if (a.rfind("--", 0) != 0) return ArgError("ins", "unexpected argument '" + a + "'");
    // The GNSS/INS runner's switches (no value) mean nothing to the attitude-only one: say so, rather than
    // taking the next argument as their value.
    if (a == "--smooth" || a == "--nhc" || a == "--no-still" || a == "--scale-factors") {
      return ArgError("ins", a + " does not apply to --imu-format broad (attitude only, docs/estimator.md)");
    }
    if (i + 1 >= argc) return ArgError("ins", a + " needs a value");
    if (a == "--config") {
      config = argv[++i];
      continue;
    }
    ++i;
  }
  // Config first, then the flags (flags win).
  if (!config.empty()) {
    const std::string e = ReadConfig(config, &o);
    if (!e.empty()) return ArgError("ins", e);
  }
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json" || a == "--float") continue;
    if (a == "--config") {
      ++i;
      continue;
    }
    const std::string e = ApplyOption(&o, a.substr(2), argv[++i]);
    if (!e.empty()) return ArgError("ins", e);
  }
  if (o.format != "broad") return ArgError("ins", "this runner needs --imu-format broad");
  if (o.imu.empty()) return ArgError("ins", "--imu FILE is required");
  if (o.out.empty()) return ArgError("ins", "--out FILE.nav is required");
  if (!(o.end_s > o.start_s)) return ArgError("ins", "--end-s must be after --start-s");
  std::string err;
  if (!CheckOutputsAreNotInputs({o.imu, config}, {o.out}, err)) return ArgError("ins", err);
  BroadReader reader;
  const std::string e = reader.Open(o.imu);
  if (!e.empty()) {
    std::fprintf(stderr, "tnav ins: error: %s\n", e.c_str());
    return 1;
  }
  // Written beside the target and renamed at the end: a failed run never overwrites a good solution.
  OutputFile out;
  if (!out.Open(o.out, err)) {
    std::fprintf(stderr, "tnav ins: error: %s\n", err.c_str());
    return 1;
  }
  const int rc =
      o.use_float ? RunFilter<float>(o, &reader, out.get()) : RunFilter<double>(o, &reader, out.get());
  if (rc != 0) return rc;
  if (!out.Commit(err)) {
    std::fprintf(stderr, "tnav ins: error: %s\n", err.c_str());
    return 1;
  }
  return 0;
}

namespace {

// The rows of a solution (.nav) as BROAD quaternions, one at a time; errors are printed with the file and
// line.
class NavSolution {
 public:
  explicit NavSolution(const std::string& path) : path_(path) {}
  ~NavSolution() { CloseInput(f_); }
  bool Open(std::string* err) {
    f_ = OpenInput(path_, *err);
    if (f_ != nullptr) lines_ = LineReader(f_);
    return f_ != nullptr;
  }
  // Advances to the first row at or after t_s; then has() and t() say whether one is there.
  bool AdvanceTo(double t_s) {
    while (!eof_ && (!have_ || t_ < t_s - 1e-6)) {
      const int k = Next();
      if (k < 0) return false;
      if (k == 0)
        eof_ = true;
      else
        have_ = true;
    }
    return true;
  }
  bool has() const { return have_; }
  bool valid() const { return valid_; }
  double t() const { return t_; }
  const Eigen::Quaterniond& q_enu_flu() const { return q_; }

 private:
  int Fail(const std::string& why) {
    std::fprintf(stderr, "tnav ins score: error: %s line %ld: %s\n", path_.c_str(), line_no_, why.c_str());
    return -1;
  }
  // Next solution row: 1 ok, 0 end, -1 error (message printed).
  int Next() {
    for (;;) {
      const LineReader::Status st = lines_.Next(line_);
      if (st == LineReader::kError) return Fail(lines_.error());
      if (st == LineReader::kEnd) return 0;
      ++line_no_;
      std::size_t b = line_.find_first_not_of(" \t");
      if (b == std::string::npos || line_[b] == '#') continue;
      break;
    }
    double v[11];
    std::istringstream ss(line_);
    std::string cell;
    int k = 0;
    while (ss >> cell) {
      if (k >= 11 || !ParseCell(cell.data(), cell.data() + cell.size(), &v[k])) {
        return Fail(k >= 11 ? "more than 11 columns"
                            : "column " + std::to_string(k + 1) + " is not a number");
      }
      ++k;
    }
    if (k != 11)
      return Fail(std::to_string(k) + " columns (expected week t lat lon h vN vE vD roll pitch yaw)");
    if (!std::isfinite(v[1]) || !(v[1] > prev_t_))
      return Fail("time not finite or not after the previous row's");
    prev_t_ = t_ = v[1];
    valid_ = std::isfinite(v[8]) && std::isfinite(v[9]) && std::isfinite(v[10]);
    if (valid_) {
      math::Euler<double> eu;
      eu.roll_rad = v[8] * kRadPerDeg;
      eu.pitch_rad = v[9] * kRadPerDeg;
      eu.yaw_rad = v[10] * kRadPerDeg;
      q_ = EnuFluFromNedFrd(math::QuatFromEuler<double>(eu));
    }
    return 1;
  }
  std::string path_, line_;
  std::FILE* f_ = nullptr;
  LineReader lines_{nullptr};
  long line_no_ = 0;
  double t_ = 0, prev_t_ = -INFINITY;
  Eigen::Quaterniond q_;
  bool valid_ = false, have_ = false, eof_ = false;
};

// Sums of the squared BROAD errors over the scored samples.
struct BroadSums {
  double total = 0, heading = 0, incl = 0;
  long n = 0;
};

// Scores the solution over the trial's movement samples with truth. 0, or the exit code (message printed).
int ScoreTrialRows(BroadReader* reader, NavSolution* nav, BroadSums* sums) {
  BroadRow r;
  int rc;
  while ((rc = reader->Next(&r)) == 1) {
    if (!nav->AdvanceTo(r.t_s)) return 1;
    if (!nav->has() || std::fabs(nav->t() - r.t_s) > 1e-6) continue;
    if (!r.movement || !r.has_truth || !nav->valid()) continue;
    const BroadError be = BroadErrorOf(nav->q_enu_flu(), r.q_enu_from_sensor);
    sums->total += be.total_rad * be.total_rad;
    sums->heading += be.heading_rad * be.heading_rad;
    sums->incl += be.inclination_rad * be.inclination_rad;
    ++sums->n;
  }
  if (rc < 0) {
    std::fprintf(stderr, "tnav ins score: error: %s\n", reader->error().c_str());
    return 1;
  }
  return 0;
}

void PrintBroadScore(const BroadSums& s, bool json) {
  const double total = std::sqrt(s.total / static_cast<double>(s.n)) / kRadPerDeg;
  const double heading = std::sqrt(s.heading / static_cast<double>(s.n)) / kRadPerDeg;
  const double incl = std::sqrt(s.incl / static_cast<double>(s.n)) / kRadPerDeg;
  if (json) {
    std::printf(
        "{\"samples\": %ld, \"total_rms_deg\": %.4f, \"heading_rms_deg\": %.4f, \"inclination_rms_deg\": "
        "%.4f}\n",
        s.n, total, heading, incl);
  } else {
    std::printf("samples %ld  total_rms_deg %.4f  heading_rms_deg %.4f  inclination_rms_deg %.4f\n", s.n,
                total, heading, incl);
  }
}

}  // namespace

int RunInsScoreBroad(int argc, char** argv) {
  std::string sol, trial;
  bool json = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") return Usage(stdout, 0);
    if (a == "--json") {
      json = true;
    } else if (a == "--broad") {
    } else if (a.rfind("--", 0) == 0) {
      return ArgError("ins score",
                      "unknown option '" + a + "' (with --broad: SOLUTION.nav TRIAL.csv [--json])");
    } else if (sol.empty()) {
      sol = a;
    } else if (trial.empty()) {
      trial = a;
    } else {
      return ArgError("ins score", "unexpected argument '" + a + "'");
    }
  }
  if (sol.empty() || trial.empty()) return ArgError("ins score", "needs SOLUTION.nav TRIAL.csv");
  BroadReader reader;
  std::string e = reader.Open(trial);
  if (e.empty() && !reader.has_truth_columns()) e = trial + ": no opt_q* columns to score against";
  NavSolution nav(sol);
  if (e.empty()) nav.Open(&e);
  if (!e.empty()) {
    std::fprintf(stderr, "tnav ins score: error: %s\n", e.c_str());
    return 1;
  }
  BroadSums sums;
  if (const int rc = ScoreTrialRows(&reader, &nav, &sums); rc != 0) return rc;
  if (sums.n == 0) {
    std::fprintf(
        stderr,
        "tnav ins score: error: no movement sample of %s with truth has a solution row at its time in %s\n",
        trial.c_str(), sol.c_str());
    return 1;
  }
  PrintBroadScore(sums, json);
  return 0;
}

}  // namespace tn::host
