// tnav plot: PNG/SVG plots with gnuplot (docs/plots.md).
//   calibration SESSION.csv  calibrated magnitude per pose and the residual sphere (the calib library's fit)
//   replay NAV.csv           track against GPS, attitude, innovations and speed/altitude over time
//   ins SOL.nav [TRUTH.nav]  errors against the truth (interpolated at the solution times), outages shaded
// Inputs are streamed: each row is checked and converted into a gnuplot data file in a private scratch
// directory, then gnuplot (Debian gnuplot-nox) draws it; memory does not grow with the file length.
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "calib/fit.hpp"
#include "calib/sensor_model.hpp"
#include "host_sim/host_io.hpp"
#include "host_sim/tools/csv_util.hpp"
#include "host_sim/tools/tnav_command.hpp"
#include "math/numeric.hpp"
#include "math/units.hpp"
#include "math/wgs84.hpp"

namespace {

using tn::host::tools::csv::ParseNumber;
using tn::host::tools::csv::SplitCsv;
constexpr double kNo = std::numeric_limits<double>::quiet_NaN();

constexpr const char* kUsage =
    "usage: tnav plot calibration SESSION.csv [--sensor accel|mag] [--g-mps2 G | --field-nt F] [--out "
    "FILE]...\n"
    "       tnav plot replay NAV.csv [--out FILE]...\n"
    "       tnav plot ins SOLUTION.nav [TRUTH.nav] [--outages FILE] [--out FILE]...\n"
    "       tnav plot decode DECODED.csv [REFERENCE.csv] [--from T] [--to T] [--out FILE]...\n"
    "       (each also [--size W,H])\n"
    "\n"
    "Draws with gnuplot (Debian gnuplot-nox). --out FILE.png or FILE.svg (repeat for both); default\n"
    "<input without extension>_<plot>.png. --size W,H sets the size in pixels (default per plot).\n"
    "  calibration  the session CSV of tnav calibrate (x,y,z; optional pose, temp_c, ref_x,ref_y,ref_z; "
    "rows\n"
    "               with the same pose label are averaged, else each row is a pose; at most 256): fits the\n"
    "               General Sensor Model (calib/fit.hpp) to gravity (--g-mps2, default 9.80665) or the "
    "field\n"
    "               strength (--sensor mag --field-nt F) and plots the calibrated magnitude per pose and "
    "the\n"
    "               calibrated directions on the reference sphere coloured by residual.\n"
    "  replay       the CSV of tetranav-sim --replay --out: track (east/north from the first aligned\n"
    "               position) against the GPS fixes, roll/pitch/yaw/compass, innovations, speed and "
    "altitude.\n"
    "  ins          .nav files (week t lat lon h vN vE vD roll pitch yaw; degrees, metres, m/s, seconds; "
    "time\n"
    "               increasing): without TRUTH.nav the solution itself, with it the errors (solution minus\n"
    "               truth interpolated at the solution's times) in N/E/D position, velocity and attitude;\n"
    "               --outages FILE (lines 'start end', seconds in the .nav time) shades GNSS outages.\n"
    "  decode       the CSV of tnav decode (t_s,...,omegax_radps,omegay_radps,omegaz_radps): omega per axis "
    "in\n"
    "               deg/s; with REFERENCE.csv (t_s,omegax_radps,omegay_radps,omegaz_radps, e.g. the gyros; "
    "rows\n"
    "               at the same times) the reference drawn under it and the vector RMS difference printed.\n"
    "               --from/--to T: the time window, s (default: all).\n"
    "Prints a one-line summary. Exit: 0 written, 1 bad input or gnuplot failure, 2 bad arguments.\n";

int ArgError(const std::string& msg) {
  std::fprintf(stderr, "tnav plot: error: %s\n", msg.c_str());
  return 2;
}
int DataError(const std::string& msg) {
  std::fprintf(stderr, "tnav plot: error: %s\n", msg.c_str());
  return 1;
}

std::string Fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}
/// A number for a gnuplot data file ("NaN" for a missing value: gnuplot skips it).
std::string Dat(double v) { return std::isfinite(v) ? Fmt("%.9g", v) : "NaN"; }

/// A private scratch directory (mkdtemp), removed with its files at the end.
class Scratch {
 public:
  Scratch() {
    const char* tmp = std::getenv("TMPDIR");
    std::string t = std::string(tmp && *tmp ? tmp : "/tmp") + "/tnav_plot_XXXXXX";
    if (::mkdtemp(&t[0]) != nullptr) dir_ = t;
  }
  ~Scratch() {
    for (const std::string& f : files_) std::remove(f.c_str());
    if (!dir_.empty()) ::rmdir(dir_.c_str());
  }
  bool ok() const { return !dir_.empty(); }
  std::string File(const std::string& name) {
    files_.push_back(dir_ + "/" + name);
    return files_.back();
  }

 private:
  std::string dir_;
  std::vector<std::string> files_;
};

/// Output files: .png -> pngcairo, .svg -> svg. Empty list -> default name.
struct Outputs {
  std::vector<std::string> files;
  int width = 0, height = 0;  ///< --size W,H (0: the plot's default)
  bool SetSize(const char* s, std::string& err) {
    // Two whole numbers by the one number rule (csv::ParseDecimal: no blanks, signs only as numbers have
    // them).
    const char* comma = s == nullptr ? nullptr : std::strchr(s, ',');
    double wd = 0, hd = 0;
    const bool parsed = comma != nullptr &&
                        std::strspn(s, "0123456789") == static_cast<std::size_t>(comma - s) &&
                        std::strspn(comma + 1, "0123456789") == std::strlen(comma + 1) &&
                        tn::host::tools::csv::ParseDecimal(std::string(s, comma).c_str(), &wd) &&
                        tn::host::tools::csv::ParseDecimal(comma + 1, &hd);
    if (!parsed || wd < 200 || hd < 150 || wd > 8000 || hd > 8000)
      return err = "--size needs W,H in pixels (200..8000, 150..8000)", false;
    const int w = static_cast<int>(wd), h = static_cast<int>(hd);
    width = w;
    height = h;
    return true;
  }
  bool Add(const std::string& f, std::string& err) {
    const auto ends = [&](const char* e) {
      const std::size_t n = std::strlen(e);
      return f.size() > n && f.compare(f.size() - n, n, e) == 0;
    };
    if (!ends(".png") && !ends(".svg")) return err = "--out must end in .png or .svg: '" + f + "'", false;
    files.push_back(f);
    return true;
  }
  /// Consumes --out FILE / --size W,H at argv[i]: 1 consumed (i advanced), 0 not these, -1 bad (err set).
  int Option(int argc, char** argv, int& i, std::string& err) {
    const std::string a = argv[i];
    if (a != "--out" && a != "--size") return 0;
    const char* v = i + 1 < argc ? argv[++i] : nullptr;
    if (a == "--size") return SetSize(v, err) ? 1 : -1;
    if (v == nullptr) return err = "--out needs a file", -1;
    return Add(v, err) ? 1 : -1;
  }
  void Default(const std::string& input, const char* kind) {
    if (!files.empty()) return;
    std::string stem = input;
    const std::size_t slash = stem.find_last_of('/');
    const std::size_t dot = stem.find_last_of('.');
    if (dot != std::string::npos && (slash == std::string::npos || dot > slash)) stem.resize(dot);
    files.push_back(stem + "_" + kind + ".png");
  }
};

std::string Quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("''") : std::string(1, c);
  return q + "'";
}

/// Runs gnuplot on `body` once per output (terminal chosen by extension). False with `err`.
bool RunGnuplot(Scratch& scratch, const std::string& body, int width, int height, const Outputs& out,
                std::string& err) {
  if (out.width > 0) {
    width = out.width;
    height = out.height;
  }
  for (const std::string& file : out.files) {
    const bool svg = file.compare(file.size() - 4, 4, ".svg") == 0;
    const std::string script_path = scratch.File(svg ? "plot_svg.gp" : "plot_png.gp");
    const std::string drawn = scratch.File(svg ? "out.svg" : "out.png");  // copied to `file` when complete
    {
      std::ofstream s(script_path);
      s << (svg ? "set terminal svg size " : "set terminal pngcairo size ") << width << "," << height
        << (svg ? " dynamic font 'sans,10'\n" : " font 'DejaVu Sans,9'\n");
      s << "set output " << Quote(drawn) << "\n" << body << "\nunset output\n";
      if (!s) return err = "cannot write the gnuplot script", false;
    }
    const pid_t pid = ::fork();
    if (pid < 0) return err = std::string("fork: ") + std::strerror(errno), false;
    if (pid == 0) {
      ::execlp("gnuplot", "gnuplot", script_path.c_str(), static_cast<char*>(nullptr));
      std::fprintf(stderr,
                   "tnav plot: error: cannot run gnuplot (%s): install Debian's gnuplot-nox "
                   "(toolchain/setup.sh does)\n",
                   std::strerror(errno));
      ::_exit(127);
    }
    int st = 0;
    while (::waitpid(pid, &st, 0) < 0 && errno == EINTR) {
    }
    if (!WIFEXITED(st) || WEXITSTATUS(st) != 0) {
      return err =
                 WIFEXITED(st) && WEXITSTATUS(st) == 127 ? "gnuplot not found" : "gnuplot failed on " + file,
             false;
    }
    struct stat sb {};
    if (::stat(drawn.c_str(), &sb) != 0 || sb.st_size == 0)
      return err = "gnuplot wrote nothing for " + file, false;
    // Replace `file` only with a complete plot, and only if it is a regular file or nothing (host_io.hpp).
    tn::host::OutputFile dst;
    if (!dst.Open(file, err, true)) return false;
    std::FILE* src = std::fopen(drawn.c_str(), "rb");
    if (src == nullptr) return err = "cannot read the drawn plot for " + file, false;
    char buf[65536];
    std::size_t n = 0;
    bool copied = true;
    while (copied && (n = std::fread(buf, 1, sizeof buf, src)) > 0)
      copied = std::fwrite(buf, 1, n, dst.get()) == n;
    copied = copied && !std::ferror(src);
    std::fclose(src);
    if (!copied) return err = "cannot write '" + file + "': " + std::strerror(errno ? errno : EIO), false;
    if (!dst.Commit(err)) return false;
  }
  return true;
}

std::string Written(const Outputs& out) {
  std::string s;
  for (const std::string& f : out.files) s += (s.empty() ? "" : ", ") + f;
  return s;
}

/// Outage intervals [start, end] from FILE (two numbers a line, '#' comments).
bool ReadOutages(const std::string& path, std::vector<std::pair<double, double>>& out, std::string& err) {
  std::string open_err;
  std::FILE* f = tn::host::OpenInput(path, open_err);
  if (f == nullptr) return err = "outages: " + open_err, false;
  const tn::host::InputCloser closer(f);
  tn::host::LineReader in(f);
  std::string line;
  tn::host::LineReader::Status st;
  while ((st = in.Next(line)) == tn::host::LineReader::kLine) {
    const std::string where = path + " line " + std::to_string(in.line_no()) + ": ";
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::vector<std::string> cells;
    for (const std::string& c : tn::host::tools::csv::SplitLoose(line)) cells.push_back(c);
    if (cells.empty()) continue;
    double a = 0, b = 0;
    if (cells.size() != 2 || !ParseNumber(cells[0], &a) || !ParseNumber(cells[1], &b) || b <= a)
      return err = where + "expected 'start end' seconds with end > start", false;
    if (out.size() >= 10000) return err = path + ": more than 10000 outages", false;
    out.emplace_back(a, b);
  }
  if (st == tn::host::LineReader::kError) return err = path + ": " + in.error(), false;
  return true;
}

bool InOutage(const std::vector<std::pair<double, double>>& o, double t) {
  for (const auto& iv : o) {
    if (t >= iv.first && t <= iv.second) return true;
  }
  return false;
}

std::string OutageRects(const std::vector<std::pair<double, double>>& o) {
  std::string s;
  int k = 1;
  for (const auto& iv : o) {
    s += "set object " + std::to_string(k++) + " rect from " + Dat(iv.first) + ", graph 0 to " +
         Dat(iv.second) + ", graph 1 behind fc rgb '#ffd8d0' fs solid 1.0 noborder\n";
  }
  return s;
}

/// A CSV file opened with its header read into column indices.
struct CsvInput {
  std::vector<std::string> head;
  std::map<std::string, std::size_t> col;
  std::string error;  // set when Line() stopped on a read error or an over-long line
  CsvInput() = default;
  CsvInput(const CsvInput&) = delete;
  CsvInput& operator=(const CsvInput&) = delete;
  ~CsvInput() { tn::host::CloseInput(f_); }
  /// "" or the error message.
  std::string Open(const std::string& path) {
    path_ = path;
    std::string open_err;
    f_ = tn::host::OpenInput(path, open_err);
    if (f_ == nullptr) return open_err;
    in_ = tn::host::LineReader(f_);
    std::string line;
    if (!Line(line)) return error.empty() ? "'" + path + "' is empty" : error;
    head = SplitCsv(line);
    for (std::size_t i = 0; i < head.size(); ++i) col[head[i]] = i;
    return "";
  }
  /// The next line (bounded, host_io.hpp); false at the end or on an error (then `error` is set).
  bool Line(std::string& line) {
    const tn::host::LineReader::Status st = in_.Next(line);
    if (st == tn::host::LineReader::kError) error = "'" + path_ + "': " + in_.error();
    return st == tn::host::LineReader::kLine;
  }

 private:
  std::FILE* f_ = nullptr;
  tn::host::LineReader in_{nullptr};
  std::string path_;
};

/// The argument loop of every plot: --out/--size (Outputs); named(option, value, err) for an option followed
/// by a value (true: taken; false: not this plot's option, or a bad value with err set); the rest are the
/// positional files, in order into first and second (second may be null). 0, or the exit code of ArgError.
template <typename Named>
int ParsePlotArgs(int argc, char** argv, Outputs& out, std::string* first, std::string* second,
                  Named&& named) {
  std::string err;
  for (int i = 2; i < argc; ++i) {
    const int o = out.Option(argc, argv, i, err);
    if (o < 0) return ArgError(err);
    if (o > 0) continue;
    const std::string a = argv[i];
    if (a[0] == '-' && i + 1 < argc && named(a, argv[i + 1], err)) {
      ++i;
    } else if (!err.empty()) {
      return ArgError(err);
    } else if (a[0] != '-' && first->empty()) {
      *first = a;
    } else if (a[0] != '-' && second != nullptr && second->empty()) {
      *second = a;
    } else {
      return ArgError("unknown or incomplete option '" + a + "'");
    }
  }
  return 0;
}

// ---- calibration -----------------------------------------------------------------------------------------

// The gnuplot script of `tnav plot calibration`: magnitudes per pose, and the calibrated directions on the
// reference sphere coloured by their residual.
std::string CalibrationScript(const std::string& dat, const std::string& sensor, std::size_t poses,
                              double residual_rms, const char* unit, const std::string& verdict, double ref,
                              double res_max) {
  std::string b;
  b += "set multiplot layout 1,2 title " +
       Quote("tnav plot calibration: " + sensor + ", " + std::to_string(poses) + " poses, residual rms " +
             Fmt("%.4g", residual_rms) + " " + unit + " (" + verdict + ")") +
       "\n";
  b += "set grid\nset xlabel 'pose'\nset ylabel " + Quote(std::string("magnitude [") + unit + "]") + "\n";
  b += "set key bottom right box opaque\n";
  b += "plot " + Quote(dat) +
       " using 1:3 with points pt 6 lc rgb '#999999' title 'raw, scaled to the mean', " + Quote(dat) +
       " using 1:2 with linespoints pt 7 ps 0.6 lc rgb '#1060c0' title 'calibrated', " + Dat(ref) +
       " with lines lw 2 lc rgb '#c03020' title " + Quote("reference " + Fmt("%.6g", ref)) + "\n";
  b += "unset xlabel\nunset ylabel\nset view equal xyz\nset view 60,30\nset xyplane 0\nunset key\n";
  b += "set xlabel 'x'\nset ylabel 'y'\nset zlabel 'z'\nset xrange [-1.2:1.2]\nset yrange [-1.2:1.2]\n"
       "set zrange [-1.2:1.2]\nset ticslevel 0\nset parametric\nset isosamples 13,9\nset urange [0:2*pi]\n"
       "set vrange [-pi/2:pi/2]\nset palette defined (0 '#2060ff', 1 '#20c040', 2 '#ff2020')\n";
  b += "set cblabel " + Quote(std::string("|residual| [") + unit + "]") +
       "\nset cbrange [0:" + Dat(std::max(res_max, 1e-12)) + "]\n";
  b += "set title 'calibrated directions on the reference sphere'\n";
  b += "splot cos(u)*cos(v),sin(u)*cos(v),sin(v) with lines lc rgb '#dddddd', " + Quote(dat) +
       " using 5:6:7:(abs($4)) with points pt 7 ps 1.2 lc palette\n";
  b += "unset multiplot\n";
  return b;
}

// The gnuplot script of `tnav plot replay`: track, attitude, innovations, speed and altitude.
std::string ReplayScript(const std::string& nav_dat, const std::string& gps_dat, long rows, double path_m,
                         long gps_points) {
  std::string b;
  b += "set multiplot layout 2,2 title " +
       Quote("tnav plot replay: " + std::to_string(rows) + " rows, path " + Fmt("%.0f", path_m) + " m, " +
             std::to_string(gps_points) + " GPS fixes") +
       "\n";
  b += "set grid\nset key top left box opaque\n";
  b += "set title 'track (from the first aligned position)'\nset size ratio -1\nset xlabel 'east [m]'\n"
       "set ylabel 'north [m]'\n";
  b += "plot " + Quote(gps_dat) + " using 2:3 with points pt 6 ps 0.7 lc rgb '#d07020' title 'GPS fix', " +
       Quote(nav_dat) + " using 2:3 with lines lw 2 lc rgb '#1060c0' title 'solution'\n";
  b += "set size noratio\nset xlabel 't [s]'\nset title 'attitude'\nset ylabel 'roll, pitch [deg]'\n"
       "set y2label 'yaw, compass [deg]'\nset y2range [0:360]\nset y2tics 0,90,360\nset ytics nomirror\n";
  b += "plot " + Quote(nav_dat) +
       " using 1:8 axes x1y2 with points pt 7 ps 0.15 lc rgb '#a0a0a0' title 'compass', " + Quote(nav_dat) +
       " using 1:7 axes x1y2 with lines lc rgb '#1060c0' title 'yaw (INS)', " + Quote(nav_dat) +
       " using 1:5 with lines lc rgb '#c03020' title 'roll', " + Quote(nav_dat) +
       " using 1:6 with lines lc rgb '#20a040' title 'pitch'\n";
  b += "unset y2label\nunset y2tics\nset y2range [*:*]\nset ytics mirror\n";
  b += "set title 'GPS/INS innovations'\nset ylabel 'horizontal innovation [m]'\n";
  b += "plot " + Quote(nav_dat) +
       " using 1:9 with steps lc rgb '#8030a0' title 'INS - GPS at each correction'\n";
  b += "set title 'speed and altitude'\nset ylabel 'speed [m/s]'\nset y2label 'altitude [m]'\nset y2tics "
       "autofreq\n"
       "set ytics nomirror\n";
  b += "plot " + Quote(nav_dat) + " using 1:10 with lines lc rgb '#1060c0' title 'ground speed', " +
       Quote(nav_dat) + " using 1:11 with lines lc rgb '#20a040' title 'TAS', " + Quote(nav_dat) +
       " using 1:4 axes x1y2 with lines lc rgb '#c03020' title 'altitude (ellipsoid)', " + Quote(nav_dat) +
       " using 1:12 axes x1y2 with lines dt 2 lc rgb '#c07070' title 'pressure altitude'\n";
  b += "unset multiplot\n";
  return b;
}

// The gnuplot script of `tnav plot ins`: the errors against a truth, or the solution alone.
std::string InsScript(const std::string& dat, const std::vector<std::pair<double, double>>& outages,
                      bool with_truth, long compared, long epochs) {
  std::string b = OutageRects(outages);
  b += "set grid\nset key top left box opaque horizontal\nset xlabel 't [s]'\n";
  if (with_truth) {
    b += "set multiplot layout 3,1 title " +
         Quote("tnav plot ins: solution minus truth, " + std::to_string(compared) + " epochs" +
               (outages.empty() ? std::string() : ", GNSS outages shaded")) +
         "\n";
    b += "set ylabel 'position error [m]'\nplot " + Quote(dat) +
         " using 1:2 with lines lc rgb '#c03020' title 'north', " + Quote(dat) +
         " using 1:3 with lines lc rgb '#20a040' title 'east', " + Quote(dat) +
         " using 1:4 with lines lc rgb '#1060c0' title 'up', " + Quote(dat) +
         " using 1:11 with lines lw 2 lc rgb '#000000' title 'horizontal'\n";
    b += "set ylabel 'velocity error [m/s]'\nplot " + Quote(dat) +
         " using 1:5 with lines lc rgb '#c03020' title 'north', " + Quote(dat) +
         " using 1:6 with lines lc rgb '#20a040' title 'east', " + Quote(dat) +
         " using 1:7 with lines lc rgb '#1060c0' title 'down'\n";
    b += "set ylabel 'attitude error [deg]'\nplot " + Quote(dat) +
         " using 1:8 with lines lc rgb '#c03020' title 'roll', " + Quote(dat) +
         " using 1:9 with lines lc rgb '#20a040' title 'pitch', " + Quote(dat) +
         " using 1:10 with lines lc rgb '#1060c0' title 'yaw'\n";
  } else {
    b += "set multiplot layout 2,2 title " + Quote("tnav plot ins: " + std::to_string(epochs) + " epochs") +
         "\n";
    b += "set title 'track'\nset size ratio -1\nset xlabel 'east [m]'\nset ylabel 'north [m]'\nplot " +
         Quote(dat) +
         " using 3:2 with lines lw 2 lc rgb '#1060c0' notitle\nset size noratio\nset xlabel 't [s]'\nset "
         "title ''\n";
    b += "set ylabel 'height [m]'\nplot " + Quote(dat) + " using 1:4 with lines lc rgb '#c03020' notitle\n";
    b += "set ylabel 'speed [m/s]'\nplot " + Quote(dat) +
         " using 1:11 with lines lc rgb '#20a040' title 'ground', " + Quote(dat) +
         " using 1:7 with lines lc rgb '#1060c0' title 'down'\n";
    b += "set ylabel 'attitude [deg]'\nplot " + Quote(dat) + " using 1:8 with lines title 'roll', " +
         Quote(dat) + " using 1:9 with lines title 'pitch', " + Quote(dat) +
         " using 1:10 with lines title 'yaw'\n";
  }
  b += "unset multiplot\n";
  return b;
}

// The session's rows averaged per pose (rows with the same `pose` label are one pose; without the column
// each row is one) into `poses`, each with the reference magnitude `ref` and, given ref_x..z, its reference
// direction. Returns "" or the error.
std::string ReadCalibrationPoses(CsvInput& csv, double ref, tn::calib::PoseSet<double>* poses) {
  std::string line;
  const bool has_pose = csv.col.count("pose") > 0, has_temp = csv.col.count("temp_c") > 0;
  const bool has_ref = csv.col.count("ref_x") && csv.col.count("ref_y") && csv.col.count("ref_z");
  // Per pose sums (bounded by the 256 poses of the fit).
  struct Acc {
    tn::calib::Vec3<double> sum = tn::calib::Vec3<double>::Zero(), sq = tn::calib::Vec3<double>::Zero(),
                            ref = tn::calib::Vec3<double>::Zero();
    double temp = 0;
    std::uint32_t n = 0;
  };
  std::vector<Acc> acc;
  std::map<std::string, std::size_t> index;
  long line_no = 1;
  while (csv.Line(line)) {
    ++line_no;
    if (line.empty()) continue;
    const std::vector<std::string> f = SplitCsv(line);
    const std::string where = "line " + std::to_string(line_no) + ": ";
    if (f.size() != csv.head.size())
      return where + std::to_string(f.size()) + " fields, header has " + std::to_string(csv.head.size());
    double v[3], t = 0, r[3] = {0, 0, 0};
    for (int k = 0; k < 3; ++k) {
      if (!ParseNumber(f[csv.col[std::string(1, static_cast<char>('x' + k))]], &v[k]))
        return where + "x, y and z must be finite numbers";
    }
    if (has_temp && !ParseNumber(f[csv.col["temp_c"]], &t)) return where + "temp_c is not a finite number";
    if (has_ref) {
      const char* names[] = {"ref_x", "ref_y", "ref_z"};
      for (int k = 0; k < 3; ++k) {
        if (!ParseNumber(f[csv.col[names[k]]], &r[k])) return where + "ref_x..z must be finite numbers";
      }
    }
    const std::string label = has_pose ? f[csv.col["pose"]] : std::to_string(line_no);
    auto it = index.find(label);
    if (it == index.end()) {
      if (acc.size() >= static_cast<std::size_t>(tn::calib::kMaxPoses))
        return where + "more than " + std::to_string(tn::calib::kMaxPoses) +
               " poses (label the rows of one pose with a pose column)";
      it = index.emplace(label, acc.size()).first;
      acc.emplace_back();
      acc.back().ref = tn::calib::Vec3<double>(r[0], r[1], r[2]);
    }
    Acc& a = acc[it->second];
    const tn::calib::Vec3<double> x(v[0], v[1], v[2]);
    a.sum += x;
    a.sq += x.cwiseProduct(x);
    a.temp += t;
    ++a.n;
  }
  if (!csv.error.empty()) return csv.error;
  for (const Acc& a : acc) {
    tn::calib::Pose<double> p;
    const double n = a.n;
    p.raw = a.sum / n;
    const tn::calib::Vec3<double> var = (a.sq / n - p.raw.cwiseProduct(p.raw)).cwiseMax(0.0);
    p.raw_std = a.n > 1 ? std::sqrt(var.sum() / 3.0 * n / (n - 1)) : 0.0;
    p.temp_c = a.temp / n;
    p.has_temp = has_temp;
    p.n_samples = a.n;
    p.ref_magnitude = ref;
    if (a.ref.norm() > 0.5) {
      p.ref_dir = a.ref.normalized();
      p.has_ref_dir = true;
    }
    (void)poses->Add(p);  // at most kMaxPoses by construction
  }
  return std::string();
}

// The options of `tnav plot calibration`: the session, the sensor and its reference magnitude (g or the
// field). Returns -1 to go on, else the exit code.
int CalibrationArgs(int argc, char** argv, Outputs& out, std::string* input, std::string* sensor,
                    double* ref) {
  *sensor = "accel";
  double g = NAN, field = NAN;
  if (const int arg_rc = ParsePlotArgs(argc, argv, out, input, nullptr,
                                       [&](const std::string& a, const char* v, std::string& why) {
                                         if (a == "--sensor") {
                                           *sensor = v;
                                         } else if (a == "--g-mps2") {
                                           if (!ParseNumber(v, &g) || !(g >= 1 && g <= 100))
                                             return why = "--g-mps2 must be in [1, 100] m/s^2", false;
                                         } else if (a == "--field-nt") {
                                           if (!ParseNumber(v, &field) || !(field > 1000 && field < 100000))
                                             return why = "--field-nt must be in (1000, 100000) nT", false;
                                         } else {
                                           return false;
                                         }
                                         return true;
                                       }))
    return arg_rc;
  if (input->empty()) return ArgError("plot calibration needs SESSION.csv");
  if (*sensor != "accel" && *sensor != "mag") return ArgError("--sensor must be accel or mag");
  if (*sensor == "accel" && !std::isnan(field)) return ArgError("--field-nt is for --sensor mag");
  if (*sensor == "mag" && !std::isnan(g)) return ArgError("--g-mps2 is for --sensor accel");
  if (*sensor == "mag" && std::isnan(field)) return ArgError("--sensor mag needs --field-nt F (nT)");
  *ref = *sensor == "mag" ? field : (std::isnan(g) ? tn::math::kStandardGravity_mps2 : g);
  return -1;
}

// Reads the session's poses and fits the sensor model to them. "" or the error.
std::string FitSession(const std::string& input, double ref, tn::calib::PoseSet<double>* poses,
                       tn::calib::FitReport<double>* report) {
  CsvInput csv;
  std::string err = csv.Open(input);
  if (!err.empty()) return err;
  for (const char* c : {"x", "y", "z"})
    if (csv.col.count(c) == 0) return std::string("missing column '") + c + "' (header needs x,y,z)";
  const bool has_temp = csv.col.count("temp_c") > 0;
  err = ReadCalibrationPoses(csv, ref, poses);
  if (!err.empty()) return err;
  if (poses->size() < 9) return "only " + std::to_string(poses->size()) + " poses, at least 9 needed";
  tn::calib::FitParams<double> params;
  params.fit_temperature = has_temp;
  auto fitter = std::make_unique<tn::calib::SensorFitter<double>>();
  fitter->Run(*poses, params);
  fitter->MakeReport(report);
  using tn::calib::FitError;
  if (report->error == FitError::kTooFewPoses || report->error == FitError::kCoplanar ||
      report->error == FitError::kNonFinite)
    return std::string("cannot fit: ") + tn::calib::FitErrorText(report->error);
  return std::string();
}

// The calibrated magnitudes' range and the largest residual, for the plot and the summary line.
struct PoseFigures {
  double mag_min = 1e300, mag_max = -1e300, res_max = 0;
};

// One row per pose into the data file `dat`: calibrated and raw magnitude, residual, calibrated direction on
// the unit sphere, outlier flag. False if it cannot be written.
bool WritePoseData(const std::string& dat, const tn::calib::PoseSet<double>& poses,
                   const tn::calib::FitReport<double>& rep, double ref, PoseFigures* fig) {
  std::FILE* d = std::fopen(dat.c_str(), "w");
  if (d == nullptr) return false;
  double raw_mean = 0;
  for (int k = 0; k < poses.size(); ++k) raw_mean += poses[k].raw.norm();
  raw_mean /= poses.size();
  for (int k = 0; k < poses.size(); ++k) {
    const tn::calib::Pose<double>& p = poses[k];
    const tn::calib::Vec3<double> c = tn::calib::Apply(rep.model, p.raw, p.temp_c);
    const double m = c.norm();
    fig->mag_min = std::min(fig->mag_min, m);
    fig->mag_max = std::max(fig->mag_max, m);
    const double res = rep.pose_residual[static_cast<std::size_t>(k)];
    fig->res_max = std::max(fig->res_max, std::fabs(res));
    const tn::calib::Vec3<double> u = c / ref;
    std::fprintf(d, "%d %s %s %s %s %s %s %d\n", k, Dat(m).c_str(),
                 Dat(p.raw.norm() * ref / raw_mean).c_str(), Dat(res).c_str(), Dat(u.x()).c_str(),
                 Dat(u.y()).c_str(), Dat(u.z()).c_str(), rep.outlier[static_cast<std::size_t>(k)] ? 1 : 0);
  }
  return std::fclose(d) == 0;
}

int PlotCalibration(int argc, char** argv) {
  std::string input, sensor, err;
  double ref = 0;
  Outputs out;
  if (const int rc = CalibrationArgs(argc, argv, out, &input, &sensor, &ref); rc >= 0) return rc;
  const char* unit = sensor == "mag" ? "nT" : "m/s^2";
  out.Default(input, "calibration");
  if (!tn::host::CheckOutputsAreNotInputs({input}, out.files, err)) return ArgError(err);
  auto poses = std::make_unique<tn::calib::PoseSet<double>>();
  auto report = std::make_unique<tn::calib::FitReport<double>>();
  err = FitSession(input, ref, poses.get(), report.get());
  if (!err.empty()) return DataError(err);
  const tn::calib::FitReport<double>& rep = *report;

  Scratch scratch;
  if (!scratch.ok()) return DataError("cannot create a scratch directory");
  const std::string dat = scratch.File("poses.dat");
  PoseFigures fig;
  if (!WritePoseData(dat, *poses, rep, ref, &fig)) return DataError("cannot write " + dat);
  const std::string verdict =
      rep.usable ? "usable fit" : std::string("UNUSABLE: ") + tn::calib::FitErrorText(rep.error);
  const std::string b =
      CalibrationScript(dat, sensor, poses->size(), rep.residual_rms, unit, verdict, ref, fig.res_max);
  if (!RunGnuplot(scratch, b, 1100, 480, out, err)) return DataError(err);
  std::printf(
      "tnav plot calibration: %d poses, residual_rms %.6g %s, calibrated magnitude %.6g..%.6g (reference "
      "%.6g), %s; wrote %s\n",
      poses->size(), rep.residual_rms, unit, fig.mag_min, fig.mag_max, ref, verdict.c_str(),
      Written(out).c_str());
  return 0;
}

// ---- replay ----------------------------------------------------------------------------------------------

/// East/north [m] of (lat, lon) from an origin, on the WGS84 ellipsoid's local radii (good to ~1e-4 over km).
void EastNorth(double lat0_deg, double lon0_deg, double h_m, double lat_deg, double lon_deg, double& e,
               double& n) {
  const double s = std::sin(lat0_deg * tn::math::kRadPerDeg);
  const double w = std::sqrt(1.0 - tn::math::wgs84::kEccentricitySquared * s * s);
  const double rn = tn::math::wgs84::kSemiMajorAxis_m / w;  // prime vertical
  const double rm = tn::math::wgs84::kSemiMajorAxis_m * (1.0 - tn::math::wgs84::kEccentricitySquared) /
                    (w * w * w);  // meridian
  n = (lat_deg - lat0_deg) * tn::math::kRadPerDeg * (rm + h_m);
  e = std::remainder(lon_deg - lon0_deg, 360.0) * tn::math::kRadPerDeg * (rn + h_m) *
      std::cos(lat0_deg * tn::math::kRadPerDeg);
}

// The columns `tnav plot replay` reads from a tetranav-sim --out CSV.
const char* const kReplayRequired[] = {"t_s",    "aligned", "lat_deg",  "lon_deg",   "alt_m",
                                       "vn_mps", "ve_mps",  "roll_deg", "pitch_deg", "yaw_deg"};
const char* const kReplayOptional[] = {"true_heading_deg", "tas_mps",     "pressure_alt_m",
                                       "gps_lat_deg",      "gps_lon_deg", "pos_innovation_m"};

// The replay CSV's columns of one row (the required ones, then the optional ones: NaN when absent or empty).
// Returns "" or the row's error (`where` names the line).
std::string ReplayRowValues(CsvInput& csv, const std::vector<std::string>& f, const std::string& where,
                            std::map<std::string, double>* v) {
  std::string error;
  for (const char* c : kReplayRequired) {
    // The position and velocity cells are empty when the unit has no position (attitude only): NaN here.
    const std::string cell = f[csv.col[c]];
    const bool may_be_empty = std::strcmp(c, "t_s") != 0 && std::strcmp(c, "aligned") != 0 &&
                              std::strncmp(c, "roll", 4) != 0 && std::strncmp(c, "pitch", 5) != 0 &&
                              std::strncmp(c, "yaw", 3) != 0;
    if (may_be_empty && cell.empty()) {
      (*v)[c] = NAN;
    } else if (!ParseNumber(cell, &(*v)[c])) {
      error = where + "column '" + c + "' is not a finite number";
    }
  }
  for (const char* c : kReplayOptional) {
    double x = NAN;
    if (csv.col.count(c) && !f[csv.col[c]].empty() && !ParseNumber(f[csv.col[c]], &x))
      error = where + "column '" + c + "' is not a finite number";
    (*v)[c] = x;
  }
  return error;
}

// The replay rows' running state: the origin (the first aligned row), the path, the GPS points drawn and the
// largest position innovation.
struct ReplayTrack {
  bool have_origin = false;
  double lat0 = 0, lon0 = 0, h0 = 0, last_t = -1e300, last_gps_lat = NAN, last_gps_lon = NAN, path_m = 0,
         last_e = NAN, last_n = NAN, max_innov = 0;
  long rows = 0, gps_points = 0;

  // One row's values (ReplayRowValues): its plot lines to nd (the solution) and gd (a new GPS fix); "" or the
  // row's error (`where` names the line).
  std::string Add(std::map<std::string, double>& v, const std::string& where, std::FILE* nd, std::FILE* gd) {
    if (!(v["t_s"] > last_t)) return where + "t_s must increase";
    if (std::fabs(v["lat_deg"]) > 90 || std::fabs(v["lon_deg"]) > 360)
      return where + "latitude/longitude out of range";
    last_t = v["t_s"];
    ++rows;
    const bool aligned = v["aligned"] != 0.0 && std::isfinite(v["lat_deg"]) && std::isfinite(v["lon_deg"]);
    double e = NAN, n = NAN;
    if (aligned && !have_origin) {
      have_origin = true;
      lat0 = v["lat_deg"];
      lon0 = v["lon_deg"];
      h0 = v["alt_m"];
    }
    if (aligned) {
      EastNorth(lat0, lon0, h0, v["lat_deg"], v["lon_deg"], e, n);
      if (std::isfinite(last_e)) path_m += std::hypot(e - last_e, n - last_n);
      last_e = e;
      last_n = n;
    }
    const double th = v["true_heading_deg"];
    const double innov = v["pos_innovation_m"];
    if (std::isfinite(innov)) max_innov = std::max(max_innov, innov);
    std::fprintf(nd, "%s %s %s %s %s %s %s %s %s %s %s %s\n", Dat(v["t_s"]).c_str(), Dat(e).c_str(),
                 Dat(n).c_str(), Dat(aligned ? v["alt_m"] : kNo).c_str(),
                 Dat(aligned ? v["roll_deg"] : kNo).c_str(), Dat(aligned ? v["pitch_deg"] : kNo).c_str(),
                 Dat(aligned ? std::fmod(v["yaw_deg"] + 360.0, 360.0) : kNo).c_str(),
                 Dat(th >= 0 ? th : kNo).c_str(), Dat(innov).c_str(),
                 Dat(aligned ? std::hypot(v["vn_mps"], v["ve_mps"]) : kNo).c_str(), Dat(v["tas_mps"]).c_str(),
                 Dat(v["pressure_alt_m"]).c_str());
    const double glat = v["gps_lat_deg"], glon = v["gps_lon_deg"];
    if (have_origin && std::isfinite(glat) && std::isfinite(glon) &&
        (glat != last_gps_lat || glon != last_gps_lon)) {
      double ge = 0, gn = 0;
      EastNorth(lat0, lon0, h0, glat, glon, ge, gn);
      std::fprintf(gd, "%s %s %s\n", Dat(v["t_s"]).c_str(), Dat(ge).c_str(), Dat(gn).c_str());
      last_gps_lat = glat;
      last_gps_lon = glon;
      ++gps_points;
    }
    return std::string();
  }
};

int PlotReplay(int argc, char** argv) {
  std::string input, err;
  Outputs out;
  if (const int arg_rc = ParsePlotArgs(argc, argv, out, &input, nullptr,
                                       [](const std::string&, const char*, std::string&) { return false; }))
    return arg_rc;
  if (input.empty()) return ArgError("plot replay needs NAV.csv (tetranav-sim --replay FILE --out NAV.csv)");
  out.Default(input, "replay");
  if (!tn::host::CheckOutputsAreNotInputs({input}, out.files, err)) return ArgError(err);
  CsvInput csv;
  err = csv.Open(input);
  if (!err.empty()) return DataError(err);
  std::string line;
  for (const char* c : kReplayRequired) {
    if (csv.col.count(c) == 0)
      return DataError(std::string("missing column '") + c + "' (not a tetranav-sim --out CSV)");
  }
  Scratch scratch;
  if (!scratch.ok()) return DataError("cannot create a scratch directory");
  const std::string nav_dat = scratch.File("nav.dat"), gps_dat = scratch.File("gps.dat");
  std::FILE* nd = std::fopen(nav_dat.c_str(), "w");
  std::FILE* gd = std::fopen(gps_dat.c_str(), "w");
  if (nd == nullptr || gd == nullptr) {
    if (nd) std::fclose(nd);
    if (gd) std::fclose(gd);
    return DataError("cannot write the scratch files");
  }
  ReplayTrack track;
  long line_no = 1;
  std::string error;
  while (csv.Line(line)) {
    ++line_no;
    if (line.empty()) continue;
    const std::vector<std::string> f = SplitCsv(line);
    const std::string where = "line " + std::to_string(line_no) + ": ";
    if (f.size() != csv.head.size()) {
      error = where + std::to_string(f.size()) + " fields, header has " + std::to_string(csv.head.size());
      break;
    }
    std::map<std::string, double> v;
    error = ReplayRowValues(csv, f, where, &v);
    if (error.empty()) error = track.Add(v, where, nd, gd);
    if (!error.empty()) break;
  }
  if (!csv.error.empty()) return DataError(csv.error);
  const bool closed = std::fclose(nd) == 0 && std::fclose(gd) == 0;
  if (!error.empty()) return DataError(input + ": " + error);
  if (!closed) return DataError("cannot write the scratch files");
  if (track.rows == 0 || !track.have_origin) return DataError(input + ": no aligned rows to plot");
  const std::string b = ReplayScript(nav_dat, gps_dat, track.rows, track.path_m, track.gps_points);
  if (!RunGnuplot(scratch, b, 1200, 860, out, err)) return DataError(err);
  std::printf("tnav plot replay: %ld rows, %ld GPS fixes, path %.1f m, max innovation %.3f m; wrote %s\n",
              track.rows, track.gps_points, track.path_m, track.max_innov, Written(out).c_str());
  return 0;
}

// ---- ins -------------------------------------------------------------------------------------------------

struct NavRow {
  double t = 0;  // week * 604800 + t, minus the first row's week
  double lat = 0, lon = 0, h = 0, v[3] = {}, att[3] = {};
};

/// Streams a .nav file row by row, checking every field.
class NavReader {
 public:
  NavReader() = default;
  NavReader(const NavReader&) = delete;
  NavReader& operator=(const NavReader&) = delete;
  ~NavReader() { tn::host::CloseInput(f_); }
  bool Open(const std::string& path, std::string& err) {
    path_ = path;
    f_ = tn::host::OpenInput(path, err);
    if (f_ == nullptr) return false;
    in_ = tn::host::LineReader(f_);
    return true;
  }
  /// Next row: 1 ok, 0 end of file, -1 error (in err).
  int Next(NavRow& r, std::string& err) {
    std::string line;
    tn::host::LineReader::Status st;
    while ((st = in_.Next(line)) == tn::host::LineReader::kLine) {
      ++line_;
      const std::size_t hash = line.find('#');
      if (hash != std::string::npos) line.resize(hash);
      double f[11];
      int n = 0;
      unsigned nan_cells = 0;  // bit k: column k is "nan"
      const char* p = line.c_str();
      char* end = nullptr;
      for (;;) {
        while (*p == ' ' || *p == '\t' || *p == ',' || *p == '\r') ++p;
        if (*p == '\0') break;
        if (n == 11) return Bad(err, "more than 11 numbers");
        if (!DecimalCell(p, &end, &f[n])) {
          const std::string cell(p, static_cast<const char*>(end));
          if (cell != "nan" && cell != "-nan") return Bad(err, "not a finite number");
          f[n] = std::numeric_limits<double>::quiet_NaN();  // tnav ins's own "no solution" cell
          nan_cells |= 1u << n;
        }
        p = end;
        ++n;
      }
      if (n == 0) continue;
      if (n != 11)
        return Bad(
            err, "expected 11 numbers (week t lat lon h vN vE vD roll pitch yaw), got " + std::to_string(n));
      // tnav ins's own rows without a solution: all nine states "nan" (before alignment) or the position (no
      // position source yet). Skipped, counted; any other NaN is an error.
      constexpr unsigned kNoSolution = 0x7FCu, kNoPosition = 0x1Cu;
      if (nan_cells != 0 && nan_cells != kNoSolution && nan_cells != kNoPosition)
        return Bad(err, "not a finite number");
      if (!have_week_) {
        week0_ = f[0];
        have_week_ = true;
      }
      r.t = (f[0] - week0_) * 604800.0 + f[1];
      if ((rows_ > 0 || no_solution_ > 0) && !(r.t > last_t_)) return Bad(err, "time must increase");
      if (nan_cells != 0) {
        last_t_ = r.t;
        ++no_solution_;
        continue;
      }
      if (std::fabs(f[2]) > 90 || std::fabs(f[3]) > 360) return Bad(err, "latitude/longitude out of range");
      r.lat = f[2];
      r.lon = f[3];
      r.h = f[4];
      for (int k = 0; k < 3; ++k) {
        r.v[k] = f[5 + k];
        r.att[k] = f[8 + k];
      }
      last_t_ = r.t;
      ++rows_;
      return 1;
    }
    if (st == tn::host::LineReader::kError) return err = path_ + ": " + in_.error(), -1;
    return 0;
  }
  double week0() const { return week0_; }
  /// Rows skipped because they hold no solution or no position (tnav ins before alignment).
  long no_solution() const { return no_solution_; }

 private:
  int Bad(std::string& err, const std::string& what) {
    err = path_ + " line " + std::to_string(line_) + ": " + what;
    return -1;
  }
  // One cell from p up to the next blank or comma, by the one number rule (csv::ParseDecimal); *end after it.
  static bool DecimalCell(const char* p, char** end, double* v) {
    const char* e = p;
    while (*e != '\0' && *e != ' ' && *e != '\t' && *e != ',' && *e != '\r') ++e;
    *end = const_cast<char*>(e);
    return tn::host::tools::csv::ParseDecimal(std::string(p, e).c_str(), v);
  }
  std::string path_;
  std::FILE* f_ = nullptr;
  tn::host::LineReader in_{nullptr};
  long line_ = 0, rows_ = 0, no_solution_ = 0;
  double last_t_ = 0, week0_ = 0;
  bool have_week_ = false;
};

using tn::math::Wrap180Deg;

// The truth rows around a solution epoch, read forward as the solution advances (both files in time order).
class TruthBracket {
 public:
  explicit TruthBracket(NavReader& truth) : truth_(truth) {}
  /// 1: ta().t <= t <= tb().t; 0: t lies outside the truth's span; -1: a read error (in err).
  int Around(double t, std::string& err) {
    while (!done_ && (!have_b_ || tb_.t < t)) {
      ta_ = tb_;
      have_a_ = have_b_;
      const int r = truth_.Next(tb_, err);
      if (r < 0) return -1;
      if (r == 0) {
        done_ = true;
        have_b_ = false;
      } else {
        have_b_ = true;
      }
    }
    if (have_b_ && tb_.t == t) {
      ta_ = tb_;  // an exact truth epoch
      have_a_ = true;
    }
    return have_a_ && have_b_ && t >= ta_.t && t <= tb_.t ? 1 : 0;
  }
  const NavRow& ta() const { return ta_; }
  const NavRow& tb() const { return tb_; }

 private:
  NavReader& truth_;
  NavRow ta_, tb_;
  bool have_a_ = false, have_b_ = false, done_ = false;
};

// The errors of one solution epoch against the truth interpolated at its time: north, east, up [m] (position
// of the solution seen from the truth), vN vE vD [m/s], roll pitch yaw [deg] (wrapped to +-180).
void InsErrors(const NavRow& s, const NavRow& ta, const NavRow& tb, double (&err9)[9]) {
  const double w = tb.t > ta.t ? (s.t - ta.t) / (tb.t - ta.t) : 0.0;
  const auto lerp = [w](double a, double b) { return a + w * (b - a); };
  const double lat = lerp(ta.lat, tb.lat), lon = ta.lon + w * Wrap180Deg(tb.lon - ta.lon),
               h = lerp(ta.h, tb.h);
  double e = 0, n = 0;
  EastNorth(lat, lon, h, s.lat, s.lon, e, n);
  err9[0] = n;
  err9[1] = e;
  err9[2] = s.h - h;
  for (int k = 0; k < 3; ++k) err9[3 + k] = s.v[k] - lerp(ta.v[k], tb.v[k]);
  for (int k = 0; k < 3; ++k)
    err9[6 + k] = Wrap180Deg(s.att[k] - (ta.att[k] + w * Wrap180Deg(tb.att[k] - ta.att[k])));
}

// Sums over the compared epochs for the summary line.
struct InsErrorStats {
  long compared = 0, skipped = 0, epochs = 0;
  double sum_h2 = 0, sum_h2_out = 0, sum_h2_in = 0, max_h_in = 0, max_h = 0;
  long n_out = 0, n_in = 0;
  double sum[9] = {};
  void Add(const double (&err9)[9], double hz, bool in_outage) {
    sum_h2 += hz * hz;
    max_h = std::max(max_h, hz);
    if (in_outage) {
      sum_h2_in += hz * hz;
      ++n_in;
      max_h_in = std::max(max_h_in, hz);
    } else {
      sum_h2_out += hz * hz;
      ++n_out;
    }
    for (int k = 0; k < 9; ++k) sum[k] += err9[k];
    ++compared;
  }
};

// The solution itself (no truth): east/north from its first position, height, velocity, attitude, speed.
struct SolutionRows {
  double lat0 = NAN, lon0 = NAN, h0 = 0;
  void Write(std::FILE* d, const NavRow& s) {
    if (std::isnan(lat0)) {
      lat0 = s.lat;
      lon0 = s.lon;
      h0 = s.h;
    }
    double e = 0, n = 0;
    EastNorth(lat0, lon0, h0, s.lat, s.lon, e, n);
    std::fprintf(d, "%s %s %s %s %s %s %s %s %s %s %s\n", Dat(s.t).c_str(), Dat(n).c_str(), Dat(e).c_str(),
                 Dat(s.h).c_str(), Dat(s.v[0]).c_str(), Dat(s.v[1]).c_str(), Dat(s.v[2]).c_str(),
                 Dat(s.att[0]).c_str(), Dat(s.att[1]).c_str(),
                 Dat(std::fmod(s.att[2] + 360.0, 360.0)).c_str(), Dat(std::hypot(s.v[0], s.v[1])).c_str());
  }
};

// The solution's rows into the data file d: as they are, or their errors against the truth. 1 ok, -1 a read
// error (in err).
int WriteInsData(NavReader& sol, NavReader* truth, const std::vector<std::pair<double, double>>& outages,
                 std::FILE* d, InsErrorStats& st, std::string& err) {
  NavRow s;
  SolutionRows plain;
  std::optional<TruthBracket> bracket;
  if (truth != nullptr) bracket.emplace(*truth);
  int rc = 0;
  while ((rc = sol.Next(s, err)) == 1) {
    ++st.epochs;
    if (!bracket) {
      plain.Write(d, s);
      continue;
    }
    const int r = bracket->Around(s.t, err);
    if (r < 0) return -1;
    if (r == 0) {
      ++st.skipped;  // outside the truth's span
      continue;
    }
    double err9[9];
    InsErrors(s, bracket->ta(), bracket->tb(), err9);
    const double hz = std::hypot(err9[0], err9[1]);
    st.Add(err9, hz, InOutage(outages, s.t));
    std::fprintf(d, "%s", Dat(s.t).c_str());
    for (double x : err9) std::fprintf(d, " %s", Dat(x).c_str());
    std::fprintf(d, " %s\n", Dat(hz).c_str());
  }
  return rc < 0 ? -1 : 1;
}

void PrintInsSummary(const InsErrorStats& st, const NavReader& sol, bool with_truth, const Outputs& out) {
  if (!with_truth) {
    std::printf("tnav plot ins: %ld epochs (no truth), %ld rows without a solution skipped; wrote %s\n",
                st.epochs, sol.no_solution(), Written(out).c_str());
    return;
  }
  const double c = static_cast<double>(st.compared);
  const double* sum = st.sum;
  std::printf(
      "tnav plot ins: %ld epochs compared, %ld outside the truth skipped, %ld without a solution skipped; "
      "horizontal error rms %.3f m "
      "(outside outages %.3f m over %ld, during outages %.3f m over %ld, max %.3f m), max %.3f m; "
      "mean error north %.4f east %.4f up %.4f m, vN %.4f vE %.4f vD %.4f m/s, roll %.4f pitch %.4f yaw "
      "%.4f deg; wrote %s\n",
      st.compared, st.skipped, sol.no_solution(), std::sqrt(st.sum_h2 / c),
      st.n_out ? std::sqrt(st.sum_h2_out / static_cast<double>(st.n_out)) : 0.0, st.n_out,
      st.n_in ? std::sqrt(st.sum_h2_in / static_cast<double>(st.n_in)) : 0.0, st.n_in, st.max_h_in, st.max_h,
      sum[0] / c, sum[1] / c, sum[2] / c, sum[3] / c, sum[4] / c, sum[5] / c, sum[6] / c, sum[7] / c,
      sum[8] / c, Written(out).c_str());
}

int PlotIns(int argc, char** argv) {
  std::string sol_path, truth_path, outages_path, err;
  Outputs out;
  if (const int arg_rc = ParsePlotArgs(argc, argv, out, &sol_path, &truth_path,
                                       [&](const std::string& a, const char* v, std::string&) {
                                         if (a != "--outages") return false;
                                         outages_path = v;
                                         return true;
                                       }))
    return arg_rc;
  if (sol_path.empty()) return ArgError("plot ins needs SOLUTION.nav");
  out.Default(sol_path, "ins");
  if (!tn::host::CheckOutputsAreNotInputs({sol_path, truth_path, outages_path}, out.files, err))
    return ArgError(err);
  std::vector<std::pair<double, double>> outages;
  if (!outages_path.empty() && !ReadOutages(outages_path, outages, err)) return DataError(err);
  NavReader sol, truth;
  if (!sol.Open(sol_path, err)) return DataError(err);
  const bool with_truth = !truth_path.empty();
  if (with_truth && !truth.Open(truth_path, err)) return DataError(err);
  Scratch scratch;
  if (!scratch.ok()) return DataError("cannot create a scratch directory");
  const std::string dat = scratch.File("ins.dat");
  std::FILE* d = std::fopen(dat.c_str(), "w");
  if (d == nullptr) return DataError("cannot write " + dat);
  InsErrorStats st;
  const int rc = WriteInsData(sol, with_truth ? &truth : nullptr, outages, d, st, err);
  const bool closed = std::fclose(d) == 0;
  if (rc < 0) return DataError(err);
  if (!closed) return DataError("cannot write " + dat);
  if (st.epochs == 0) {
    return DataError(sol_path + (sol.no_solution() > 0 ? ": no rows with a solution (" +
                                                             std::to_string(sol.no_solution()) + " without)"
                                                       : ": no rows"));
  }
  if (with_truth && st.compared == 0) return DataError("no solution epoch lies within the truth's time span");
  const std::string b = InsScript(dat, outages, with_truth, st.compared, st.epochs);
  if (!RunGnuplot(scratch, b, 1000, with_truth ? 900 : 760, out, err)) return DataError(err);
  PrintInsSummary(st, sol, with_truth, out);
  return 0;
}

// The omega columns of a tnav decode output (or of a reference with the same names), one row at a time.
struct OmegaRows {
  CsvInput csv;
  std::size_t c[4] = {0, 0, 0, 0};  // t_s, omegax, omegay, omegaz
  long line_no = 1;
  std::string Open(const std::string& path) {
    std::string err = csv.Open(path);
    if (!err.empty()) return err;
    const char* names[4] = {"t_s", "omegax_radps", "omegay_radps", "omegaz_radps"};
    for (int k = 0; k < 4; ++k) {
      if (csv.col.count(names[k]) == 0) return "'" + path + "': missing column '" + names[k] + "'";
      c[k] = csv.col[names[k]];
    }
    return "";
  }
  /// 1 a row (v: t_s and omega), 0 the end, -1 an error (err).
  int Next(double v[4], std::string& err) {
    std::string line;
    while (csv.Line(line)) {
      ++line_no;
      if (line.empty()) continue;
      const std::vector<std::string> f = SplitCsv(line);
      if (f.size() != csv.head.size()) return err = "line " + std::to_string(line_no) + ": field count", -1;
      for (int k = 0; k < 4; ++k) {
        if (!ParseNumber(f[c[k]], &v[k]))
          return err =
                     "line " + std::to_string(line_no) + ": column '" + csv.head[c[k]] + "' is not a number",
                 -1;
      }
      return 1;
    }
    if (!csv.error.empty()) return err = csv.error, -1;
    return 0;
  }
};

int PlotDecode(int argc, char** argv) {
  std::string input, reference, err;
  double from_s = -1e300, to_s = 1e300;
  Outputs out;
  const int rc = ParsePlotArgs(argc, argv, out, &input, &reference,
                               [&](const std::string& a, const char* v, std::string& why) {
                                 if (a != "--from" && a != "--to") return false;
                                 if (tn::host::tools::csv::ParseDecimal(v, a == "--from" ? &from_s : &to_s))
                                   return true;
                                 why = a + " needs a decimal time in seconds";
                                 return false;
                               });
  if (rc != 0) return rc;
  if (input.empty()) return ArgError("plot decode needs DECODED.csv (tnav decode --output)");
  if (!(from_s < to_s)) return ArgError("--from must be before --to");
  out.Default(input, "decode");
  if (!tn::host::CheckOutputsAreNotInputs({input, reference}, out.files, err)) return ArgError(err);
  OmegaRows dec, ref;
  if (!(err = dec.Open(input)).empty()) return DataError(err);
  if (!reference.empty() && !(err = ref.Open(reference)).empty()) return DataError(err);
  Scratch scratch;
  if (!scratch.ok()) return DataError("cannot create a scratch directory");
  const std::string dat = scratch.File("omega.dat");
  std::FILE* d = std::fopen(dat.c_str(), "w");
  if (d == nullptr) return DataError("cannot write the scratch files");
  double v[4], r[4] = {0, kNo, kNo, kNo}, sum_sq = 0;
  long rows = 0;
  int st = 0;
  while ((st = dec.Next(v, err)) == 1) {
    if (!reference.empty()) {
      const int rs = ref.Next(r, err);
      if (rs < 0) break;
      if (rs == 0 || std::fabs(r[0] - v[0]) > 1e-6) {
        err = "'" + reference + "': its rows must have the times of '" + input + "' (t_s " + Dat(v[0]) + ")";
        st = -1;
        break;
      }
    }
    if (v[0] < from_s || v[0] > to_s) continue;
    ++rows;
    if (!reference.empty()) {
      for (int k = 1; k < 4; ++k) sum_sq += (v[k] - r[k]) * (v[k] - r[k]);
    }
    std::fprintf(d, "%s %s %s %s %s %s %s\n", Dat(v[0]).c_str(), Dat(v[1] * tn::math::kDegPerRad).c_str(),
                 Dat(v[2] * tn::math::kDegPerRad).c_str(), Dat(v[3] * tn::math::kDegPerRad).c_str(),
                 Dat(r[1] * tn::math::kDegPerRad).c_str(), Dat(r[2] * tn::math::kDegPerRad).c_str(),
                 Dat(r[3] * tn::math::kDegPerRad).c_str());
  }
  const bool wrote = std::fclose(d) == 0;
  if (st < 0 || !err.empty()) return DataError(err);
  if (!wrote) return DataError("cannot write the scratch files");
  if (rows == 0) return DataError("no samples in the time window");
  std::string body = "set multiplot layout 3,1\nset grid\nset key top right\nset xlabel 't (s)'\n";
  const char* axis[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    body += std::string("set ylabel 'omega_") + axis[k] + " (deg/s)'\nplot ";
    if (!reference.empty())
      body += Quote(dat) + " using 1:" + std::to_string(5 + k) +
              " with lines lw 2 lc rgb '#999999' title 'reference', ";
    body += Quote(dat) + " using 1:" + std::to_string(2 + k) +
            " with lines lw 1 lc rgb '#1f77b4' title 'decoded'\n";
  }
  body += "unset multiplot\n";
  if (!RunGnuplot(scratch, body, 1100, 800, out, err)) return DataError(err);
  if (reference.empty()) {
    std::printf("decode plot: %ld samples; wrote %s\n", rows, Written(out).c_str());
  } else {
    std::printf(
        "decode plot: %ld samples, omega vector RMS difference to the reference %.1f deg/s; wrote %s\n", rows,
        std::sqrt(sum_sq / static_cast<double>(rows)) * tn::math::kDegPerRad, Written(out).c_str());
  }
  return 0;
}

int RunPlot(int argc, char** argv) {
  if (argc < 2) return ArgError(std::string("missing plot kind\n") + kUsage);
  const std::string kind = argv[1];
  if (kind == "--help" || kind == "-h") {
    std::fputs(kUsage, stdout);
    return 0;
  }
  for (int i = 2; i < argc; ++i) {
    if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      std::fputs(kUsage, stdout);
      return 0;
    }
  }
  if (kind == "calibration") return PlotCalibration(argc, argv);
  if (kind == "replay") return PlotReplay(argc, argv);
  if (kind == "ins") return PlotIns(argc, argv);
  if (kind == "decode") return PlotDecode(argc, argv);
  return ArgError("unknown plot '" + kind + "' (calibration, replay, ins or decode)");
}

}  // namespace

TNAV_COMMAND(plot,
             "PNG/SVG plots with gnuplot: calibration session, replay solution, INS errors, array decode",
             RunPlot);
