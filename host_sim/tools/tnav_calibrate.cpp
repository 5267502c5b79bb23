// tnav calibrate: General Sensor Model calibration of a 3-axis accelerometer, magnetometer or gyro triad from
// a CSV session (see docs/calibration.md). Host side of calib/fit.hpp: the same fitter the firmware runs, in
// double.
#include "host_sim/tools/tnav_calibrate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "calib/direction_bins.hpp"
#include "calib/fit.hpp"
#include "calib/noise_estimate.hpp"
#include "calib/six_pose.hpp"
#include "calib/still_bias.hpp"
#include "calib/still_detector.hpp"
#include "host_sim/tools/csv_util.hpp"
#include "host_sim/tools/tnav_command.hpp"
#include "math/magnetic_model.hpp"
#include "math/units.hpp"
#include "math/wgs84.hpp"

namespace {

using tn::calib::FitError;
using tn::calib::FitParams;
using tn::calib::FitReport;
using tn::calib::Pose;
using tn::calib::PoseSet;
using tn::calib::SensorFitter;
using tn::host::tools::csv::ParseNumber;
using Vec3 = tn::calib::Vec3<double>;

constexpr const char* kUsage =
    "usage: tnav calibrate accel|mag|gyro|array --input FILE.csv [--g-mps2 G | --lat-deg L --alt-m H |\n"
    "                      --field-nt F | --lat-deg L --lon-deg L [--alt-m H] [--year Y]] [--json]\n"
    "                      [--refit-without-outliers] [--no-temperature] [--dir-weight W]\n"
    "                      [--method auto|six-pose|least-squares]\n"
    "                      [--max-poses N] [--noise-nt S | --noise-mps2 S | --noise-radps S]\n"
    "\n"
    "Fits calibrated = matrix (raw - bias) (with temperature terms when the poses span >= 5 degC) to the\n"
    "reference magnitude: gravity for accel (--g-mps2, or normal gravity at --lat-deg/--alt-m; default\n"
    "9.80665), field strength for mag (--field-nt, or the WMM2025 F at\n"
    "--lat-deg/--lon-deg (deg), --alt-m (above the ellipsoid, default 0) and --year (decimal, default "
    "today;\n"
    "2025.0-2030.0)), the turntable rate for gyro (rate_radps column). A gyro session of still poses only\n"
    "(rate_radps 0 everywhere; no axis columns needed) gives the bias alone: the per-axis mean of the "
    "poses;\n"
    "the matrix stays the identity (not estimated).\n"
    "CSV header: x,y,z required; optional t_s (a stream: still poses are detected), temp_c, pose (rows with\n"
    "the same label are averaged), ref_x,ref_y,ref_z (known direction of the reference vector, body frame),\n"
    "rate_radps and axis_x,axis_y,axis_z (gyro turntable: rate about the body axis). At most 256 labelled "
    "or\n"
    "still poses. Without t_s and pose the rows are a cloud of single samples, any number (streamed, as "
    "Magneto\n"
    "and MotionCal take them); a file without a header, three numbers per line (space or comma separated), "
    "is\n"
    "such a cloud of x y z. --max-poses N (24..256): bin a cloud by direction into at most N poses.\n"
    "Noise: --noise-nt/--noise-mps2/--noise-radps give the per-axis sample noise (datasheet); otherwise it "
    "is\n"
    "estimated from the data (still windows, or second differences of consecutive samples). The fit is "
    "usable\n"
    "when its residual is within 3x the noise floor (or below 0.5% of the reference).\n"
    "--dir-weight W (0..1]: weight of the residual across a known direction vs along it (default 1).\n"
    "--method: auto (default) fits the classic six poses (exactly six poses with known directions, one on "
    "each\n"
    "of +x, -x, +y, -y, +z, -z) by the six-pose (Ferraris) method: the matrix from the +/- pair "
    "differences,\n"
    "each axis's bias from its own pair; any other set of poses by least squares. six-pose refuses other "
    "sets;\n"
    "least-squares fits six poses by least squares too.\n"
    "Exit: 0 usable fit, 1 bad data or unusable fit, 2 bad arguments.\n";

using tn::host::tools::calibrate::ArgError;
using tn::host::tools::calibrate::DataError;

/// Where the reference magnitude comes from. One small function per source so a model-based source (the WMM
/// field strength at --lat-deg/--lon-deg/--year) can be swapped in for magnetometers.
struct ReferenceMagnitude {
  double value = 0.0;  // output unit
  std::string source;  // for the report
};

bool AccelReference(double g_arg, double lat_deg, double alt_m, ReferenceMagnitude* out, std::string* err) {
  if (!std::isnan(g_arg)) {
    // From the Moon's 1.6 to a 10 g centrifuge: a reference like 1e-300 leaves a fit of denormal numbers.
    if (!(g_arg >= 1.0 && g_arg <= 100.0)) return *err = "--g-mps2 must be in [1, 100] m/s^2", false;
    *out = {g_arg, "--g-mps2"};
  } else if (!std::isnan(lat_deg)) {
    if (std::abs(lat_deg) > 90.0) return *err = "--lat-deg must be within [-90, 90]", false;
    const double h = std::isnan(alt_m) ? 0.0 : alt_m;
    if (std::abs(h) > 20000.0) return *err = "--alt-m must be within +-20000", false;
    *out = {tn::math::wgs84::NormalGravitySimple_mps2(lat_deg * tn::math::kPi / 180.0, h),
            "WGS84 normal gravity"};
  } else {
    *out = {tn::math::kStandardGravity_mps2, "standard gravity (default)"};
  }
  return true;
}

/// Position and date for the WMM reference (--lat-deg/--lon-deg/--alt-m/--year with mag).
struct WmmPoint {
  bool used = false;
  double lat_deg = NAN, lon_deg = NAN, alt_m = 0.0, year = NAN;
};

/// Today's decimal year from the host clock (the default for --year).
double TodayDecimalYear() {
  const std::time_t now = std::time(nullptr);
  std::tm tm_utc{};
  if (gmtime_r(&now, &tm_utc) == nullptr) return NAN;
  const auto y = tn::math::DecimalYear(tm_utc.tm_year + 1900, tm_utc.tm_mon + 1, tm_utc.tm_mday);
  if (!y.ok()) return NAN;
  return *y;
}

bool MagReference(double field_nt, WmmPoint* wmm, ReferenceMagnitude* out, std::string* err) {
  if (wmm->used) {
    if (!std::isnan(field_nt))
      return *err = "give either --field-nt or --lat-deg/--lon-deg/--year, not both", false;
    if (std::isnan(wmm->lat_deg)) return *err = "the WMM reference needs --lat-deg L (and --lon-deg)", false;
    if (std::isnan(wmm->lon_deg)) return *err = "the WMM reference needs --lon-deg L (and --lat-deg)", false;
    if (std::abs(wmm->lat_deg) > 90.0) return *err = "--lat-deg must be within [-90, 90]", false;
    if (std::abs(wmm->lon_deg) > 360.0) return *err = "--lon-deg must be within [-360, 360]", false;
    if (wmm->alt_m < tn::math::kMinHeightValid_m || wmm->alt_m > tn::math::kMaxHeightValid_m)
      return *err = "--alt-m must be within [-1000, 850000] m (the WMM's validity range)", false;
    if (std::isnan(wmm->year)) {
      wmm->year = TodayDecimalYear();
      if (std::isnan(wmm->year)) return *err = "cannot read today's date; give --year Y", false;
    }
    if (wmm->year < tn::math::kWmmValidFromYear || wmm->year > tn::math::kWmmValidToYear)
      return *err = "--year " + std::to_string(wmm->year) + " is outside WMM2025's validity 2025.0-2030.0" +
                    " (give --field-nt F instead)",
             false;
    const auto f =
        tn::math::MagneticFieldStrength_nT(wmm->lat_deg, wmm->lon_deg, wmm->alt_m / 1000.0, wmm->year);
    if (!f.ok()) return *err = "the WMM2025 model rejected the position/date", false;
    char src[160];
    std::snprintf(src, sizeof src, "WMM2025 F at %.6f deg, %.6f deg, %.1f m, %.4f", wmm->lat_deg,
                  wmm->lon_deg, wmm->alt_m, wmm->year);
    *out = {*f, src};
    return true;
  }
  if (std::isnan(field_nt))
    return *err = "mag needs --field-nt F (nT) or --lat-deg L --lon-deg L [--alt-m H] [--year Y] (WMM2025)",
           false;
  if (!(field_nt > 1000.0 && field_nt < 100000.0))
    return *err = "--field-nt must be in (1000, 100000) nT", false;
  *out = {field_nt, "--field-nt"};
  return true;
}

/// One CSV row, parsed.
struct Row {
  Vec3 raw = Vec3::Zero();
  double t_s = 0, temp_c = 0, rate = 0;
  Vec3 ref = Vec3::Zero();
  Vec3 axis = Vec3::Zero();
  std::string label;
};

using tn::host::tools::calibrate::Mat;
using tn::host::tools::calibrate::Num;
using tn::host::tools::calibrate::Vec;

/// Streams the rows of a session file (CSV with a header, or headerless x y z lines); Rewind() starts again,
/// so several passes read the file in bounded memory.
class RowReader {
 public:
  RowReader() = default;
  RowReader(const RowReader&) = delete;
  RowReader& operator=(const RowReader&) = delete;
  ~RowReader() { tn::host::CloseInput(f_); }
  std::string Open(const std::string& path, const std::string& kind) {
    path_ = path;
    std::string open_err;
    f_ = tn::host::OpenInput(path, open_err);
    if (f_ == nullptr) return open_err;
    lines_ = tn::host::LineReader(f_);
    std::string line;
    tn::host::LineReader::Status st;
    while ((st = lines_.Next(line)) == tn::host::LineReader::kLine && line.empty()) {
    }
    if (st == tn::host::LineReader::kError) return "'" + path + "': " + lines_.error();
    if (st == tn::host::LineReader::kEnd) return "'" + path + "' is empty";
    const long n = lines_.line_no();
    const std::vector<std::string> loose = tn::host::tools::csv::SplitLoose(line);
    double v;
    if (loose.size() == 3 && tn::host::tools::csv::ParseNumber(loose[0], &v)) {
      headerless_ = true;  // Magneto / MotionCal style: x y z per line
      data_start_line_ = 0;
      col_ = {{"x", 0}, {"y", 1}, {"z", 2}};
      n_cols_ = 3;
    } else {
      const std::vector<std::string> header = tn::host::tools::csv::SplitCsv(line);
      for (std::size_t i = 0; i < header.size(); ++i) {
        const auto it = col_.find(header[i]);
        if (header[i].empty()) return "header column " + std::to_string(i + 1) + " has no name";
        if (it != col_.end())
          return "duplicate column '" + header[i] + "' in the header (columns " +
                 std::to_string(it->second + 1) + " and " + std::to_string(i + 1) + ")";
        col_[header[i]] = static_cast<int>(i);
      }
      n_cols_ = header.size();
      data_start_line_ = n;
    }
    for (const char* c : {"x", "y", "z"})
      if (!Has(c)) return std::string("missing column '") + c + "' (header needs x,y,z)";
    for (const char* g : {"ref", "axis"}) {
      const std::string gx = std::string(g) + "_x", gy = std::string(g) + "_y", gz = std::string(g) + "_z";
      const int k = (Has(gx) ? 1 : 0) + (Has(gy) ? 1 : 0) + (Has(gz) ? 1 : 0);
      if (k != 0 && k != 3)
        return "columns " + gx + "," + gy + "," + gz +
               " go together (a direction has three components); the header has " + std::to_string(k) +
               " of them";
    }
    has_ref_ = Has("ref_x");
    has_axis_ = Has("axis_x");
    has_temp_ = Has("temp_c");
    has_t_ = Has("t_s");
    has_pose_ = Has("pose");
    has_rate_ = Has("rate_radps");
    if (kind == "gyro" && !has_rate_) return "gyro needs a rate_radps column (0 for still poses)";
    return Rewind();
  }
  std::string Rewind() {
    if (std::fseek(f_, 0, SEEK_SET) != 0) {
      return "cannot re-read '" + path_ + "' (a regular file is needed: it is read more than once)";
    }
    std::clearerr(f_);
    lines_ = tn::host::LineReader(f_);
    line_no_ = 0;
    std::string line;
    while (line_no_ < data_start_line_ && lines_.Next(line) == tn::host::LineReader::kLine) ++line_no_;
    return "";
  }
  /// Next data row: 1 row, 0 end of file, -1 error (*err).
  int Next(Row* r, std::string* err) {
    std::string line;
    tn::host::LineReader::Status st;
    while ((st = lines_.Next(line)) == tn::host::LineReader::kLine) {
      ++line_no_;
      if (line.empty()) continue;
      const std::vector<std::string> f =
          headerless_ ? tn::host::tools::csv::SplitLoose(line) : tn::host::tools::csv::SplitCsv(line);
      if (f.size() != n_cols_) {
        *err = "line " + std::to_string(line_no_) + ": " + std::to_string(f.size()) + " fields, " +
               (headerless_ ? std::string("expected 3 (x y z)") : "header has " + std::to_string(n_cols_));
        return -1;
      }
      auto get = [&](const char* c, double* v) {
        if (!tn::host::tools::csv::ParseNumber(f[static_cast<std::size_t>(col_.at(c))], v)) {
          *err = "line " + std::to_string(line_no_) + ": column '" + c + "' is not a finite number";
          return false;
        }
        if (const std::string why = tn::host::tools::calibrate::ImplausibleCell(c, *v); !why.empty()) {
          *err = "line " + std::to_string(line_no_) + ": " + why;
          return false;
        }
        return true;
      };
      if (!get("x", &r->raw.x()) || !get("y", &r->raw.y()) || !get("z", &r->raw.z())) return -1;
      if (has_t_ && !get("t_s", &r->t_s)) return -1;
      if (has_temp_ && !get("temp_c", &r->temp_c)) return -1;
      if (has_rate_ && !get("rate_radps", &r->rate)) return -1;
      // Known directions: all three cells empty means "not known for this row".
      r->ref.setZero();
      if (has_ref_) {
        const bool empty = f[static_cast<std::size_t>(col_.at("ref_x"))].empty() &&
                           f[static_cast<std::size_t>(col_.at("ref_y"))].empty() &&
                           f[static_cast<std::size_t>(col_.at("ref_z"))].empty();
        if (!empty &&
            (!get("ref_x", &r->ref.x()) || !get("ref_y", &r->ref.y()) || !get("ref_z", &r->ref.z())))
          return -1;
      }
      if (has_axis_ &&
          (!get("axis_x", &r->axis.x()) || !get("axis_y", &r->axis.y()) || !get("axis_z", &r->axis.z())))
        return -1;
      if (has_pose_) r->label = f[static_cast<std::size_t>(col_.at("pose"))];
      return 1;
    }
    if (st == tn::host::LineReader::kError) {
      *err = "'" + path_ + "': " + lines_.error();
      return -1;
    }
    return 0;
  }
  bool Has(const std::string& c) const { return col_.count(c) > 0; }
  bool has_ref() const { return has_ref_; }
  bool has_axis() const { return has_axis_; }
  bool has_temp() const { return has_temp_; }
  bool has_t() const { return has_t_; }
  bool has_pose() const { return has_pose_; }
  bool headerless() const { return headerless_; }

 private:
  std::string path_;
  std::FILE* f_ = nullptr;
  tn::host::LineReader lines_{nullptr};  // bounded lines (host_io.hpp)
  std::map<std::string, int> col_;
  std::size_t n_cols_ = 0;
  long data_start_line_ = 0;
  long line_no_ = 0;
  bool headerless_ = false, has_ref_ = false, has_axis_ = false, has_temp_ = false, has_t_ = false,
       has_pose_ = false, has_rate_ = false;
};

/// The reference of one row as a pose (single sample).
struct PoseMaker {
  std::string kind;
  double ref_value = 0;
  bool has_ref = false, has_axis = false, has_temp = false;
  // Fills the reference part of *p from a row (its raw/temperature are set by the caller).
  bool Reference(const Row& r0, double rate, Pose<double>* p, std::string* err) const {
    p->has_temp = has_temp;
    if (kind == "gyro") {
      const Vec3 ax = has_axis ? r0.axis : r0.ref;
      if (rate != 0.0 && !(ax.norm() > 0.5))
        return *err =
                   "gyro pose with a rate but no axis (axis_x,axis_y,axis_z: the rotation axis, body frame)",
               false;
      p->ref_magnitude = std::abs(rate);
      p->ref_dir = rate == 0.0 ? Vec3::UnitZ() : Vec3((rate < 0 ? -1.0 : 1.0) * ax.normalized());
      p->has_ref_dir = true;
    } else {
      p->ref_magnitude = ref_value;
      p->has_ref_dir = false;
      if (has_ref && r0.ref.norm() > 0.5) {
        p->ref_dir = r0.ref.normalized();
        p->has_ref_dir = true;
      }
    }
    return true;
  }
};

/// A cloud of single samples read from the file on every pass of the fitter (any number, bounded memory).
class FileCloud final : public tn::calib::PoseSource<double> {
 public:
  FileCloud(RowReader* reader, const PoseMaker* maker, int n) : reader_(reader), maker_(maker), n_(n) {}
  int count() const override { return n_; }
  const Pose<double>& at(int k) const override {
    if (k < next_) {
      if (!reader_->Rewind().empty()) failed_ = true;
      next_ = 0;
    }
    while (next_ <= k) {
      Row r;
      std::string err;
      if (reader_->Next(&r, &err) != 1) {  // the file changed since the first pass
        failed_ = true;
        cur_ = Pose<double>{};
        cur_.raw = Vec3::Constant(NAN);
        next_ = k + 1;
        return cur_;
      }
      cur_ = Pose<double>{};
      cur_.raw = r.raw;
      cur_.temp_c = r.temp_c;
      cur_.n_samples = 1;
      cur_.first_sample = cur_.last_sample = static_cast<std::uint32_t>(next_);
      if (!maker_->Reference(r, r.rate, &cur_, &err)) failed_ = true;
      ++next_;
    }
    return cur_;
  }
  bool failed() const { return failed_; }

 private:
  RowReader* reader_;
  const PoseMaker* maker_;
  int n_;
  mutable int next_ = 0;
  mutable Pose<double> cur_;
  mutable bool failed_ = false;
};

/// Writes the whole report and checks every write and the final flush (a full disk or closed pipe is an
/// error).
int WriteChecked(const std::string& text) {
  errno = 0;
  const std::size_t n = std::fwrite(text.data(), 1, text.size(), stdout);
  const bool flushed = std::fflush(stdout) == 0;
  if (n != text.size() || !flushed || std::ferror(stdout)) {
    std::fprintf(stderr, "tnav calibrate: error: cannot write the report to stdout: %s\n",
                 errno != 0 ? std::strerror(errno) : "write failed");
    return 1;
  }
  return 0;
}

struct SphereCoverage {
  int cells = 0, covered = 0;
  int face[6] = {};
  int per_face = 0;
  std::vector<std::string> gaps;  // faces with less than half of their cells covered
};

/// The options of `tnav calibrate accel|mag|gyro` (kUsage).
struct Options {
  std::string kind, input;
  bool json = false, refit = false, no_temp = false;
  double g = NAN, lat = NAN, alt = NAN, field = NAN, dir_weight = 1.0, lon = NAN, year = NAN, max_poses = NAN;
  double noise = NAN;           // --noise-*: per-axis sample noise
  std::string noise_opt;        // which --noise-* option gave it
  std::string method = "auto";  // --method: auto, six-pose or least-squares
};

/// Parses argv[2..] into *o (o->kind set) and checks the combination: -1 to go on, else the exit code.
int ParseOptions(int argc, char** argv, Options* o) {
  const std::string& kind = o->kind;
  std::string& input = o->input;
  bool &json = o->json, &refit = o->refit, &no_temp = o->no_temp;
  double &g = o->g, &lat = o->lat, &alt = o->alt, &field = o->field, &dir_weight = o->dir_weight,
         &lon = o->lon, &year = o->year, &max_poses = o->max_poses, &noise = o->noise;
  std::string& noise_opt = o->noise_opt;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    auto need = [&](double* v) {
      if (i + 1 >= argc || !ParseNumber(argv[i + 1], v)) return false;
      ++i;
      return true;
    };
    if (a == "--help" || a == "-h") {
      return WriteChecked(kUsage);
    } else if (a == "--input" && i + 1 < argc) {
      input = argv[++i];
    } else if (a == "--json") {
      json = true;
    } else if (a == "--refit-without-outliers") {
      refit = true;
    } else if (a == "--dir-weight") {
      if (!need(&dir_weight) || !(dir_weight > 0.0 && dir_weight <= 1.0))
        return ArgError("--dir-weight needs a number in (0, 1]");
    } else if (a == "--method") {
      if (i + 1 >= argc) return ArgError("--method needs auto, six-pose or least-squares");
      o->method = argv[++i];
      if (o->method != "auto" && o->method != "six-pose" && o->method != "least-squares")
        return ArgError("--method needs auto, six-pose or least-squares, not '" + o->method + "'");
    } else if (a == "--no-temperature") {
      no_temp = true;
    } else if (a == "--g-mps2") {
      if (!need(&g)) return ArgError("--g-mps2 needs a number");
    } else if (a == "--lat-deg") {
      if (!need(&lat)) return ArgError("--lat-deg needs a number");
    } else if (a == "--alt-m") {
      if (!need(&alt)) return ArgError("--alt-m needs a number");
    } else if (a == "--lon-deg") {
      if (!need(&lon)) return ArgError("--lon-deg needs a number");
    } else if (a == "--year") {
      if (!need(&year)) return ArgError("--year needs a number (decimal year, e.g. 2026.5)");
    } else if (a == "--field-nt") {
      if (!need(&field)) return ArgError("--field-nt needs a number");
    } else if (a == "--max-poses") {
      if (!need(&max_poses) || max_poses != std::floor(max_poses) || max_poses < 24 ||
          max_poses > tn::calib::kMaxPoses)
        return ArgError("--max-poses needs a whole number in [24, 256]");
    } else if (a == "--noise-nt" || a == "--noise-mps2" || a == "--noise-radps") {
      if (!noise_opt.empty()) return ArgError("give one noise option, not both " + noise_opt + " and " + a);
      noise_opt = a;
      if (!need(&noise) || !(noise > 0.0))
        return ArgError(a + " needs a positive number (per-axis sample noise)");
    } else {
      return ArgError("unknown or incomplete option '" + a + "'");
    }
  }
  if (input.empty()) return ArgError("--input FILE.csv is required");
  if (!std::isnan(g) && !std::isnan(lat))
    return ArgError("give either --g-mps2 or --lat-deg/--alt-m, not both");
  if (!std::isnan(g) && kind != "accel") return ArgError("--g-mps2 is for accel");
  if (!std::isnan(lat) && kind != "accel" && kind != "mag") return ArgError("--lat-deg is for accel or mag");
  if ((!std::isnan(lon) || !std::isnan(year)) && kind != "mag")
    return ArgError("--lon-deg/--year are for mag (the WMM2025 reference field)");
  if (!noise_opt.empty()) {
    const char* want = kind == "mag" ? "--noise-nt" : (kind == "accel" ? "--noise-mps2" : "--noise-radps");
    if (noise_opt != want) return ArgError(noise_opt + " is not for " + kind + " (use " + want + ")");
  }
  if (!std::isnan(max_poses) && kind == "gyro")
    return ArgError("--max-poses is for accel or mag (a cloud of samples)");
  if (!std::isnan(field) && kind != "mag") return ArgError("--field-nt is for mag");
  if (o->method == "six-pose" && kind == "gyro") return ArgError("--method six-pose is for accel or mag");

  return -1;
}

/// The WMM point of a mag session, when --lat-deg/--lon-deg/--year/--alt-m ask for the WMM2025 reference.
WmmPoint WmmPointOf(const Options& o) {
  WmmPoint wmm;
  if (o.kind == "mag" &&
      (!std::isnan(o.lat) || !std::isnan(o.lon) || !std::isnan(o.year) || !std::isnan(o.alt))) {
    wmm.used = true;
    wmm.lat_deg = o.lat;
    wmm.lon_deg = o.lon;
    wmm.alt_m = std::isnan(o.alt) ? 0.0 : o.alt;
    wmm.year = o.year;
  }
  return wmm;
}

/// The poses the fitter sees, gathered from the session file in the mode its columns call for.
struct Gathered {
  std::string mode;  // for the report
  std::unique_ptr<PoseSet<double>> poses = std::make_unique<PoseSet<double>>();
  std::vector<std::string> labels;   // one per pose (not for a cloud of single samples)
  std::unique_ptr<FileCloud> cloud;  // a cloud of single samples, read again on every pass
  SphereCoverage bin_cov;            // the direction binning's own coverage (binned clouds)
  bool binned = false;
};

/// What pass 1 found in the file.
struct FirstPass {
  long n_rows = 0;
  double t_first = 0, t_last = 0;
  tn::calib::NoiseEstimator<double> noise_est;  // second differences of consecutive samples
};

/// One pass of pose gathering over the session file: the reader, the result and the row and error text the
/// passes share.
struct PoseGatherer {
  PoseGatherer(RowReader& r, Gathered& g) : reader(r), out(g) {}
  RowReader& reader;
  Gathered& out;
  PoseSet<double>* poses = out.poses.get();
  std::vector<std::string>& labels = out.labels;
  std::string& mode = out.mode;
  std::string err;
  Row row;

  bool Rewind() {
    err = reader.Rewind();
    return err.empty();
  }
  int Labelled(const PoseMaker& maker);
  int Stream(const FirstPass& first, double ref_value);
  int Binned(const Options& o, const FirstPass& first, double ref_value);
  int Cloud(const PoseMaker& maker, long n_rows);
};

/// Labelled poses: rows with the same label are averaged (at most 256 labels, bounded accumulators). Returns
/// -1 when done, else the exit code.
int PoseGatherer::Labelled(const PoseMaker& maker) {
  mode = "labelled poses";
  struct Acc {
    Row first;
    Vec3 mean = Vec3::Zero();
    double m2 = 0, t = 0, rate = 0;
    std::uint32_t n = 0, first_row = 0, last_row = 0;
  };
  std::vector<Acc> acc;
  std::map<std::string, std::size_t> index;
  if (!Rewind()) return DataError(err);
  std::uint32_t k = 0;
  for (int got; (got = reader.Next(&row, &err)) != 0; ++k) {
    if (got < 0) return DataError(err);
    auto it = index.find(row.label);
    if (it == index.end()) {
      if (acc.size() >= static_cast<std::size_t>(tn::calib::kMaxPoses))
        return DataError(
            "more than 256 pose labels (at most 256 poses; a cloud without a pose column has no limit)");
      it = index.emplace(row.label, acc.size()).first;
      acc.emplace_back();
      acc.back().first = row;
      acc.back().first_row = k;
      labels.push_back(row.label);
    }
    Acc& a = acc[it->second];
    ++a.n;
    const Vec3 d = row.raw - a.mean;
    a.mean += d / static_cast<double>(a.n);
    a.m2 += d.dot(row.raw - a.mean);
    a.t += row.temp_c;
    a.rate += row.rate;
    a.last_row = k;
  }
  for (const Acc& a : acc) {
    Pose<double> p;
    const double n = static_cast<double>(a.n);
    p.raw = a.mean;
    p.raw_std = a.n > 1 ? std::sqrt(a.m2 / (3.0 * (n - 1))) : 0.0;
    p.temp_c = a.t / n;
    p.n_samples = a.n;
    p.first_sample = a.first_row;
    p.last_sample = a.last_row;
    if (!maker.Reference(a.first, a.rate / n, &p, &err)) return DataError(err);
    (void)poses->Add(p);
  }
  return -1;
}

/// A stream: still intervals by calib's StillDetector (the unit's detector), window 0.25 s, threshold 3x the
/// 20th percentile of the windows' standard deviation (pass 2), detection (pass 3), labels (pass 4).
int PoseGatherer::Stream(const FirstPass& first, double ref_value) {
  const long n_rows = first.n_rows;
  const double t_first = first.t_first, t_last = first.t_last;
  const bool has_temp = reader.has_temp();
  // A stream: still intervals by calib's StillDetector (the unit's detector), window 0.25 s, threshold 3x the
  // 20th percentile of the windows' standard deviation (pass 2), detection (pass 3), labels (pass 4).
  mode = "stream (still poses detected)";
  const double dt = n_rows > 1 ? (t_last - t_first) / static_cast<double>(n_rows - 1) : 0;
  if (!(dt > 0)) return DataError("t_s must increase");
  tn::calib::StillParams<double> sp;
  sp.window_samples = std::max(8, static_cast<int>(std::lround(0.25 / dt)));
  if (!Rewind()) return DataError(err);
  tn::calib::LogHistogram<double, 64> wstd(1e-9);
  {
    Vec3 sum = Vec3::Zero(), sq = Vec3::Zero(), ref0 = Vec3::Zero();
    int n = 0;
    for (int got; (got = reader.Next(&row, &err)) != 0;) {
      if (got < 0) return DataError(err);
      if (n == 0) ref0 = row.raw;
      const Vec3 d = row.raw - ref0;
      sum += d;
      sq += d.cwiseProduct(d);
      if (++n < sp.window_samples) continue;
      const Vec3 m = sum / n;
      const Vec3 var = (sq / n - m.cwiseProduct(m)) * (static_cast<double>(n) / (n - 1));
      wstd.Add(std::sqrt(std::max(var.maxCoeff(), 0.0)));
      sum.setZero();
      sq.setZero();
      n = 0;
    }
  }
  if (wstd.count() == 0) return DataError("stream shorter than one 0.25 s window");
  sp.max_std_raw = std::max(3.0 * wstd.Quantile(0.2), 1e-9);
  sp.min_windows = 4;
  auto det = std::make_unique<tn::calib::StillDetector<double>>(sp);
  if (!Rewind()) return DataError(err);
  for (int got; (got = reader.Next(&row, &err)) != 0;) {
    if (got < 0) return DataError(err);
    if (!det->Add(row.raw, row.temp_c, has_temp)) return DataError("more than 256 still poses");
  }
  if (!det->Finish()) return DataError("more than 256 still poses");
  // Pass 4: the time span and the known direction at each pose's first sample.
  std::vector<double> t0(static_cast<std::size_t>(det->poses().size())), t1 = t0;
  if (!Rewind()) return DataError(err);
  {
    int next = 0;
    std::uint32_t k = 0;
    for (int got; (got = reader.Next(&row, &err)) != 0 && next < det->poses().size(); ++k) {
      if (got < 0) return DataError(err);
      Pose<double>& p = det->poses()[next];
      if (k == p.first_sample) {
        t0[static_cast<std::size_t>(next)] = row.t_s;
        p.ref_magnitude = ref_value;
        if (reader.has_ref() && row.ref.norm() > 0.5) {
          p.ref_dir = row.ref.normalized();
          p.has_ref_dir = true;
        }
      }
      if (k == p.last_sample) t1[static_cast<std::size_t>(next++)] = row.t_s;
    }
  }
  for (int k = 0; k < det->poses().size(); ++k) {
    (void)poses->Add(det->poses()[k]);
    labels.push_back("t=" + Num(t0[static_cast<std::size_t>(k)]) + ".." +
                     Num(t1[static_cast<std::size_t>(k)]));
  }
  return -1;
}

/// A cloud binned by direction (the unit's SELF_CALIBRATE MAG reduction) into at most max_poses poses.
int PoseGatherer::Binned(const Options& o, const FirstPass& first, double ref_value) {
  const double max_poses = o.max_poses;
  const std::string& noise_opt = o.noise_opt;
  const tn::calib::NoiseEstimator<double>& noise_est = first.noise_est;
  // A cloud binned by direction (the unit's SELF_CALIBRATE MAG reduction) into at most N poses.
  mode = "cloud binned by direction";
  out.binned = true;
  tn::calib::DirectionBinner<double> bins;
  if (!bins.Begin(poses, static_cast<int>(max_poses))) return ArgError("--max-poses out of range");
  if (!Rewind()) return DataError(err);
  for (int got; (got = reader.Next(&row, &err)) != 0;) {
    if (got < 0) return DataError(err);
    bins.Add(row.raw);
  }
  out.bin_cov.cells = bins.cells();
  out.bin_cov.covered = bins.covered();
  out.bin_cov.per_face = bins.edge() * bins.edge();
  for (int f = 0; f < 6; ++f) out.bin_cov.face[f] = bins.face_covered(f);
  bins.Finish(noise_opt.empty() ? noise_est.Sigma() : 0.0);
  for (int k = 0; k < poses->size(); ++k) {
    Pose<double>& p = (*poses)[k];
    p.ref_magnitude = ref_value;
    labels.push_back("bin of " + std::to_string(p.n_samples) + " samples");
  }
  return -1;
}

/// Gathers the poses (labelled, stream, binned cloud or cloud of single samples): -1 when done, else the exit
/// code.
int GatherPoses(RowReader& reader, const PoseMaker& maker, const Options& o, const FirstPass& first,
                double ref_value, Gathered* out) {
  PoseGatherer pg(reader, *out);
  if (reader.has_pose()) return pg.Labelled(maker);
  if (reader.has_t() && o.kind != "gyro") return pg.Stream(first, ref_value);
  if (!std::isnan(o.max_poses)) return pg.Binned(o, first, ref_value);
  return pg.Cloud(maker, first.n_rows);
}

int PoseGatherer::Cloud(const PoseMaker& maker, long n_rows) {
  mode = "cloud of single samples";
  if (n_rows > 100000000L)
    return DataError("more than 1e8 samples in a cloud: give --max-poses N to bin them");
  if (!Rewind()) return DataError(err);
  out.cloud = std::make_unique<FileCloud>(&reader, &maker, static_cast<int>(n_rows));
  return -1;
}

/// Sphere coverage of the calibrated directions (MotionCal style): 216 direction cells, per cube face; a
/// binned cloud reports its binning's own coverage (raw directions, every sample).
SphereCoverage CalibratedCoverage(const tn::calib::PoseSource<double>& source, const FitReport<double>& r,
                                  const Gathered& gathered) {
  const int n_poses = source.count();
  const bool binned = gathered.binned;
  const SphereCoverage& bin_cov = gathered.bin_cov;
  SphereCoverage cov;
  auto scratch = std::make_unique<PoseSet<double>>();
  tn::calib::DirectionBinner<double> cells;
  (void)cells.Begin(scratch.get(), tn::calib::kMaxPoses);
  cells.SetCentre(Vec3::Zero());
  for (int k = 0; k < n_poses; ++k) {
    const Pose<double>& p = source.at(k);
    if (!(p.ref_magnitude > 0)) continue;
    const Vec3 c = tn::calib::Apply(r.model, p.raw, p.temp_c);
    cells.Add(c);
  }
  if (binned) {
    cov = bin_cov;  // the binning's own coverage (raw directions, every sample)
  } else {
    cov.cells = cells.cells();
    cov.covered = cells.covered();
    cov.per_face = cells.edge() * cells.edge();
    for (int f = 0; f < 6; ++f) cov.face[f] = cells.face_covered(f);
  }
  for (int f = 0; f < 6; ++f)
    if (2 * cov.face[f] < cov.per_face) cov.gaps.push_back(tn::calib::FaceName(f));
  return cov;
}

/// Everything the report shows (tnav calibrate's JSON and text reports).
struct Outcome {
  const std::string& kind;
  const char* unit;
  const ReferenceMagnitude& ref;
  const WmmPoint& wmm;
  long n_rows;
  const std::string& mode;
  int n_poses;
  const FitReport<double>& r;
  const FitParams<double>& params;
  const char* noise_src;
  bool refitted;
  bool bias_only;      // still gyro poses: bias alone, matrix not estimated (calib/still_bias.hpp)
  const char* method;  // how the model was fitted (MethodName)
  const SphereCoverage& cov;
  double cov_frac;
  const std::string& gaps_text;
  const tn::calib::PoseSource<double>& source;
  const std::vector<std::string>& labels;
  const std::string& verdict;
  const std::vector<std::string>& reasons;

  std::string Json() const;
  std::string Text() const;
};

std::string Outcome::Json() const {
  std::string o;
  o = "{\n";
  o += "  \"sensor\": \"" + kind + "\",\n  \"unit\": \"" + unit + "\",\n";
  o += "  \"reference_magnitude\": " + (kind == "gyro" ? std::string("null") : Num(ref.value)) +
       ",\n  \"reference_source\": \"" + ref.source + "\",\n";
  if (wmm.used)
    o += "  \"reference_field\": {\"lat_deg\": " + Num(wmm.lat_deg) + ", \"lon_deg\": " + Num(wmm.lon_deg) +
         ", \"alt_m\": " + Num(wmm.alt_m) + ", \"year\": " + Num(wmm.year) + ", \"f_nt\": " + Num(ref.value) +
         ", \"model\": \"WMM2025\"},\n";
  o += "  \"input\": {\"rows\": " + std::to_string(n_rows) + ", \"mode\": \"" + mode +
       "\", \"poses\": " + std::to_string(n_poses) + "},\n";
  o += "  \"bias\": " + Vec(r.model.bias) + ",\n  \"matrix\": " + Mat(r.model.matrix) + ",\n";
  o += "  \"estimated\": \"" + std::string(bias_only ? "bias only" : "bias and matrix") + "\",\n";
  o += "  \"method\": \"" + std::string(method) + "\",\n";
  o += "  \"residual_rms\": " + Num(r.residual_rms) + ",\n  \"residual_sigma\": " + Num(r.residual_sigma) +
       ",\n";
  o += "  \"noise_estimate\": " + Num(r.noise_out) + ",\n  \"noise_source\": \"" + noise_src + "\",\n";
  o += "  \"noise_floor\": " + Num(r.noise_floor) + ",\n  \"noise_ratio\": " + Num(r.noise_ratio) + ",\n";
  o += "  \"degrees_of_freedom\": {\"residuals\": " + std::to_string(r.n_residuals) +
       ", \"unknowns\": " + std::to_string(r.n_unknowns) + ", \"good_needs_residuals\": " +
       std::to_string(static_cast<int>(params.good_dof_factor) * r.n_unknowns) + "},\n";
  o += "  \"std_errors\": {\"bias\": " + Vec(r.bias_std) + ", \"matrix\": " + Mat(r.matrix_std) +
       ", \"bias_drift_per_c\": " + Vec(r.bias_drift_std) +
       ", \"scale_drift_per_c\": " + Num(r.scale_drift_std) + "},\n";
  o += "  \"outliers\": [";
  bool first = true;
  for (int k = 0; k < std::min(n_poses, tn::calib::kMaxPoses); ++k) {
    if (!r.outlier[static_cast<std::size_t>(k)]) continue;
    o += (first ? "" : ", ") + std::to_string(k);
    first = false;
  }
  o += "],\n  \"n_outliers\": " + std::to_string(r.n_outliers) + ",\n";
  o += "  \"refitted_without_outliers\": " + std::string(refitted ? "true" : "false") + ",\n";
  o += "  \"parameters_determined\": " + std::to_string(r.parameters_determined) + ",\n";
  o += "  \"coverage\": {\"axes_covered\": " + std::to_string(r.coverage.axes_covered) +
       ", \"mean_resultant\": " + Num(r.coverage.mean_resultant) +
       ", \"min_spread\": " + Num(r.coverage.min_spread) +
       ", \"poor\": " + (r.coverage.poor ? "true" : "false") + "},\n";
  o += "  \"sphere_coverage\": {\"cells\": " + std::to_string(cov.cells) +
       ", \"covered\": " + std::to_string(cov.covered) + ", \"fraction\": " + Num(cov_frac) +
       ", \"faces\": {";
  for (int f = 0; f < 6; ++f)
    o += std::string(f ? ", " : "") + "\"" + tn::calib::FaceName(f) +
         "\": " + Num(cov.per_face ? static_cast<double>(cov.face[f]) / cov.per_face : 0.0);
  o += "}, \"gaps\": [";
  for (std::size_t i = 0; i < cov.gaps.size(); ++i) o += (i ? ", \"" : "\"") + cov.gaps[i] + "\"";
  o += "]},\n";
  o += "  \"temperature\": {\"fitted\": " + std::string(r.temperature_fitted ? "true" : "false") +
       ", \"t_cal_c\": " + Num(r.model.t_cal_c) + ", \"bias_drift_per_c\": " + Vec(r.model.bias_drift_per_c) +
       ", \"scale_drift_per_c\": " + Num(r.model.scale_drift_per_c) + "},\n";
  o += "  \"iterations\": " + std::to_string(r.iterations) + ",\n";
  const int listed = std::min(n_poses, tn::calib::kMaxPoses);
  o += "  \"poses_listed\": " + std::to_string(listed) + ",\n  \"poses\": [";
  for (int k = 0; k < listed; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    const Pose<double>& p = source.at(k);
    const std::string label =
        k < static_cast<int>(labels.size()) ? labels[uk] : "row " + std::to_string(k + 1);
    o += std::string(k ? ",\n    " : "\n    ") + "{\"index\": " + std::to_string(k) + ", \"label\": \"" +
         label + "\", \"samples\": " + std::to_string(p.n_samples) +
         ", \"residual\": " + Num(r.pose_residual[uk]) +
         ", \"outlier\": " + (r.outlier[uk] ? "true" : "false") +
         ", \"excluded\": " + (r.excluded[uk] ? "true" : "false") + ", \"temp_c\": " + Num(p.temp_c) + "}";
  }
  o += "],\n  \"verdict\": {\"usable\": " + std::string(r.usable ? "true" : "false") + ", \"text\": \"" +
       verdict + "\", \"reasons\": [";
  for (std::size_t i = 0; i < reasons.size(); ++i) o += (i ? ", \"" : "\"") + reasons[i] + "\"";
  o += "]}\n}\n";
  return o;
}

std::string Outcome::Text() const {
  std::string o;
  char b[512];
  std::snprintf(b, sizeof b,
                "tnav calibrate %s: %ld rows, %s, %d poses, %d parameters determined%s, %d iterations\n",
                kind.c_str(), n_rows, mode.c_str(), r.n_poses_used, r.parameters_determined,
                r.temperature_fitted ? " + temperature terms" : "", r.iterations);
  o += b;
  if (kind != "gyro") o += "reference         " + Num(ref.value) + " " + unit + " (" + ref.source + ")\n";
  o += std::string("method            ") + method + "\n";
  o += "bias (raw)        " + Vec(r.model.bias) + " +- " + Vec(r.bias_std) + "\n";
  o += std::string("matrix (") + unit + "/raw) " + Mat(r.model.matrix) +
       (bias_only ? " (not estimated: still poses only)" : "") + "\n";
  o += std::string("residual rms      ") + Num(r.residual_rms) + " " + unit + " (robust sigma " +
       Num(r.residual_sigma) + ")\n";
  if (r.noise_source != tn::calib::NoiseSource::kNone) {
    std::snprintf(b, sizeof b,
                  "noise             %.4g %s per sample (%s); noise floor %.4g %s, residual/floor %.2f\n",
                  r.noise_out, unit, noise_src, r.noise_floor, unit, r.noise_ratio);
  } else if (bias_only) {
    std::snprintf(b, sizeof b,
                  "noise             unknown (single samples without --noise-radps): no check against it\n");
  } else {
    std::snprintf(b, sizeof b,
                  "noise             unknown (single samples without --noise-*): fixed %.1f%% limit\n",
                  100.0 * params.max_residual_rel);
  }
  o += b;
  std::snprintf(b, sizeof b, "dof               %d residuals for %d unknowns (GOOD needs >= %d)\n",
                r.n_residuals, r.n_unknowns, static_cast<int>(params.good_dof_factor) * r.n_unknowns);
  o += b;
  if (bias_only) {
    // A bias needs no coverage of directions.
    o += "estimated         bias only (still poses): scale and misalignment not estimated, matrix left "
         "identity\n"
         "                  (rotations at known rates give them)\n";
  } else {
    std::snprintf(b, sizeof b, "coverage          %d/6 axes, mean resultant %.3f%s\n",
                  r.coverage.axes_covered, r.coverage.mean_resultant, r.coverage.poor ? " (POOR)" : "");
    o += b;
    std::snprintf(b, sizeof b, "sphere            %.0f%% of %d direction cells covered%s%s%s\n",
                  100.0 * cov_frac, cov.cells, cov.gaps.empty() ? "" : "; gaps: ", gaps_text.c_str(),
                  cov.gaps.empty() ? "" : " (turn the unit so the reference points along these sensor axes)");
    o += b;
  }
  o += "verdict           " + verdict + "\n";
  for (const auto& s : reasons) o += "  - " + s + "\n";
  return o;
}

// Pass 1 (every mode): validate every row, count, time span, noise from second differences. Returns -1 to
// go on, else the exit code.
int ReadFirstPass(RowReader& reader, const PoseMaker& maker, const std::string& kind, FirstPass* pass1) {
  std::string err;
  Row row;
  long& n_rows = pass1->n_rows;
  for (int got; (got = reader.Next(&row, &err)) != 0;) {
    if (got < 0) return DataError(err);
    if (Pose<double> scratch; kind == "gyro" && !maker.Reference(row, row.rate, &scratch, &err))
      return DataError("data row " + std::to_string(n_rows + 1) + ": " + err);
    if (n_rows == 0) pass1->t_first = row.t_s;
    pass1->t_last = row.t_s;
    pass1->noise_est.Add(row.raw);
    ++n_rows;
    if (n_rows > 2000000000L) return DataError("more than 2e9 rows");
  }
  if (n_rows == 0) return DataError("no data rows");
  return -1;
}

// Why a fit is not simply good: unusable (with the residual against the noise floor), few spare degrees of
// freedom, poor coverage, outliers, a temperature spread.
std::vector<std::string> VerdictReasons(const FitReport<double>& r, const FitParams<double>& params,
                                        const char* unit) {
  std::vector<std::string> reasons;
  if (!r.usable) {
    std::string why = tn::calib::FitErrorText(r.error);
    if (r.error == FitError::kAboveNoise) {
      char b[160];
      std::snprintf(b, sizeof b, " (residual %.3g %s is %.1fx the noise floor %.3g %s; limit %.0fx)",
                    r.residual_rms, unit, r.noise_ratio, r.noise_floor, unit, params.max_noise_ratio);
      why += b;
    }
    reasons.push_back(why);
  }
  if (r.warnings & tn::calib::kWarnFewSpareDof)
    reasons.push_back("few spare degrees of freedom: " + std::to_string(r.n_residuals) + " residuals for " +
                      std::to_string(r.n_unknowns) + " unknowns (GOOD needs at least " +
                      std::to_string(static_cast<int>(params.good_dof_factor) * r.n_unknowns) + ")");
  if (r.warnings & tn::calib::kWarnPoorCoverage) reasons.push_back("poses cover the sphere poorly");

  if (r.warnings & tn::calib::kWarnOutliers)
    reasons.push_back(std::to_string(r.n_outliers) + " outlier pose(s)");
  if (r.warnings & tn::calib::kWarnTemperatureSpread)
    reasons.push_back("pose temperatures spread more than 1 degC (no temperature terms fitted)");
  return reasons;
}

// What the fit of the gathered poses needs downstream: its parameters, which method ran, the report.
struct FitRun {
  FitParams<double> params;
  bool bias_only = false;
  bool refitted = false;
  const char* method = "";
  std::unique_ptr<FitReport<double>> report = std::make_unique<FitReport<double>>();
};

// The fit of the gathered poses (still-pose bias, six-pose or least squares; one refit without the outliers
// with --refit). -1 to go on, else the exit code.
int FitPoses(const Options& opt, const std::string& kind, const Gathered& gathered,
             const tn::calib::PoseSource<double>& source, tn::calib::NoiseEstimator<double>& noise_est,
             bool has_ref, FitRun* out) {
  const int n_poses = source.count();
  FitParams<double>& params = out->params;
  params.fit_temperature = !opt.no_temp;
  params.tangential_weight = opt.dir_weight;
  if (!opt.noise_opt.empty()) {
    params.noise_out = opt.noise;
  } else if (gathered.cloud || gathered.binned) {
    params.noise_raw = noise_est.Sigma();  // second differences (binned poses carry no noise of their own)
  }
  // Gyro poses all still (no rotation at a known rate): the bias alone (calib/still_bias.hpp).
  bool& bias_only = out->bias_only;
  bias_only = kind == "gyro";
  for (int k = 0; k < n_poses && bias_only; ++k) bias_only = !(source.at(k).ref_magnitude > 0.0);
  // The classic six poses: the six-pose (Ferraris) method (calib/six_pose.hpp), unless --method
  // least-squares.
  tn::calib::SixPoses six;
  const bool six_pose = !bias_only && !gathered.cloud && opt.method != "least-squares" &&
                        tn::calib::FindSixPoses<double>(source, &six);
  if (opt.method == "six-pose" && !six_pose)
    return DataError(
        "--method six-pose needs exactly six poses with known directions, one on each of +x, -x, "
        "+y, -y, +z, -z (within 10 degrees)");
  out->method = bias_only ? "still-pose mean (bias only)"
                : six_pose
                    ? "six-pose (Ferraris: matrix from the +/- pairs, each axis's bias from its own pair)"
                    : "least squares";
  FitReport<double>* report = out->report.get();
  auto fit = [&](const bool* exclude) {
    if (bias_only) return tn::calib::FitBiasFromStillPoses(source, params, report, exclude);
    if (six_pose) return tn::calib::FitSixPoses(source, six, params, report);
    auto fitter = std::make_unique<SensorFitter<double>>();
    fitter->Run(source, params, exclude);
    fitter->MakeReport(report);
  };
  fit(nullptr);
  if (opt.refit && report->n_outliers > 0 && report->usable && n_poses <= tn::calib::kMaxPoses) {
    bool ex[tn::calib::kMaxPoses] = {};
    for (int k = 0; k < n_poses; ++k) ex[k] = report->outlier[static_cast<std::size_t>(k)];
    fit(ex);
    out->refitted = true;
  }
  if (gathered.cloud && gathered.cloud->failed())
    return DataError("'" + opt.input + "' changed while it was read");
  const FitReport<double>& r = *report;
  if (r.error == FitError::kTooFewPoses) {
    const int unknowns = bias_only ? 3 : (kind == "gyro" || has_ref ? 12 : 9);
    return DataError("only " + std::to_string(n_poses) + " poses: " + tn::calib::FitErrorText(r.error) +
                     " (" + std::to_string(unknowns) +
                     " unknowns; a pose gives 1 residual, 3 with a known direction)");
  }
  if (r.error == FitError::kCoplanar || r.error == FitError::kNonFinite)
    return DataError(tn::calib::FitErrorText(r.error));
  return -1;
}

int Run(int argc, char** argv) {
  if (argc < 2) return ArgError(std::string("missing sensor kind\n") + kUsage);
  const std::string kind = argv[1];
  if (kind == "--help" || kind == "-h") return WriteChecked(kUsage);
  if (kind != "accel" && kind != "mag" && kind != "gyro" && kind != "array")
    return ArgError("unknown sensor kind '" + kind + "' (accel, mag, gyro or array)");
  if (kind == "array")
    return tn::host::tools::RunCalibrateArray(argc, argv);  // host_sim/tools/tnav_calibrate_array.cpp
  Options opt;
  opt.kind = kind;
  if (const int rc = ParseOptions(argc, argv, &opt); rc >= 0) return rc;
  const std::string& input = opt.input;
  const bool json = opt.json;
  WmmPoint wmm = WmmPointOf(opt);

  ReferenceMagnitude ref;
  std::string err;
  if (kind == "accel" && !AccelReference(opt.g, opt.lat, opt.alt, &ref, &err)) return ArgError(err);
  if (kind == "mag" && !MagReference(opt.field, &wmm, &ref, &err)) return ArgError(err);
  if (kind == "gyro") ref = {0.0, "rate_radps column"};

  RowReader reader;
  err = reader.Open(input, kind);
  if (!err.empty()) return DataError(err);
  PoseMaker maker{kind, ref.value, reader.has_ref(), reader.has_axis(), reader.has_temp()};

  FirstPass pass1;
  if (const int rc = ReadFirstPass(reader, maker, kind, &pass1); rc >= 0) return rc;
  const long n_rows = pass1.n_rows;
  tn::calib::NoiseEstimator<double>& noise_est = pass1.noise_est;

  Gathered gathered;
  if (const int rc = GatherPoses(reader, maker, opt, pass1, ref.value, &gathered); rc >= 0) return rc;
  const std::string& mode = gathered.mode;
  const std::vector<std::string>& labels = gathered.labels;
  const std::unique_ptr<FileCloud>& cloud = gathered.cloud;
  const auto& poses = gathered.poses;
  const tn::calib::PoseSource<double>& source =
      cloud ? static_cast<const tn::calib::PoseSource<double>&>(*cloud) : *poses;
  const int n_poses = source.count();

  FitRun fitted;
  if (const int rc = FitPoses(opt, kind, gathered, source, noise_est, reader.has_ref(), &fitted); rc >= 0)
    return rc;
  const FitParams<double>& params = fitted.params;
  const bool bias_only = fitted.bias_only, refitted = fitted.refitted;
  const char* method = fitted.method;
  const FitReport<double>& r = *fitted.report;

  const SphereCoverage cov = CalibratedCoverage(source, r, gathered);

  const char* unit = kind == "accel" ? "m/s^2" : (kind == "mag" ? "nT" : "rad/s");
  const char* noise_src =
      r.noise_source == tn::calib::NoiseSource::kGiven     ? "given"
      : r.noise_source == tn::calib::NoiseSource::kSamples ? "second differences of consecutive samples"
      : r.noise_source == tn::calib::NoiseSource::kPoses   ? "scatter within the poses (still windows)"
                                                           : "none";
  const std::vector<std::string> reasons = VerdictReasons(r, params, unit);
  const std::string verdict = !r.usable ? "unusable" : (reasons.empty() ? "good" : "usable with warnings");
  std::string gaps_text;
  for (std::size_t i = 0; i < cov.gaps.size(); ++i) gaps_text += (i ? ", " : "") + cov.gaps[i];
  const double cov_frac = cov.cells > 0 ? static_cast<double>(cov.covered) / cov.cells : 0.0;

  const Outcome outcome{kind,     unit,      ref,       wmm,      n_rows,    mode,   n_poses,
                        r,        params,    noise_src, refitted, bias_only, method, cov,
                        cov_frac, gaps_text, source,    labels,   verdict,   reasons};
  const std::string o = json ? outcome.Json() : outcome.Text();
  if (cloud && cloud->failed()) return DataError("'" + input + "' changed while it was read");
  if (WriteChecked(o) != 0) return 1;
  return r.usable ? 0 : 1;
}
}  // namespace

TNAV_COMMAND(calibrate, "sensor calibration (accel, mag, gyro) from a CSV session", Run);
