// tnav geodesy: WGS84 conversions and normal gravity for points read from stdin, one per line.
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "host_sim/host_io.hpp"
#include "host_sim/tools/args.hpp"
#include "host_sim/tools/tnav_command.hpp"
#include "math/geodesy.hpp"
#include "math/gravity.hpp"
#include "math/units.hpp"
#include "math/wgs84.hpp"

namespace {

void Usage(std::FILE* out) {
  std::fprintf(
      out,
      "usage: tnav geodesy lla2ecef|ecef2lla|gravity [--no-header] < points\n"
      "\n"
      "Reads one point per line from stdin (numbers separated by commas and/or blanks; empty lines,\n"
      "'#' comments and a leading header line are skipped) and writes CSV to stdout. Degrees, metres.\n"
      "  lla2ecef  in: lat_deg,lon_deg,h_m   out: x_m,y_m,z_m (WGS84 ECEF)\n"
      "  ecef2lla  in: x_m,y_m,z_m           out: lat_deg,lon_deg,h_m (geodetic, ellipsoidal height)\n"
      "  gravity   in: lat_deg,h_m  or  lat_deg,lon_deg,h_m\n"
      "            out: g_north_mps2,g_east_mps2,g_down_mps2,g_mps2,g_simple_mps2\n"
      "            (normal gravity vector in NED with height; g_simple is the Somigliana formula with\n"
      "             the 1 - 2h/r height term of the original design)\n"
      "Numbers are decimal (no hex, nan or inf); a result that is not finite is an error, never printed.\n"
      "Exit status: 0 ok, 1 bad input data (message names the line) or no point at all, 2 bad arguments.\n");
}

int Error(int code, const char* fmt, const char* a = "", long line = 0) {
  std::fprintf(stderr, "tnav geodesy: error: ");
  if (line > 0) std::fprintf(stderr, "line %ld: ", line);
  std::fprintf(stderr, fmt, a);
  std::fprintf(stderr, "\n");
  return code;
}

// Splits on commas/blanks and parses every field as a finite double. Returns false on a non-number.
bool ParseNumbers(const std::string& line, std::vector<double>* out) {
  out->clear();
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ',' || line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    if (i >= line.size()) break;
    size_t j = i;
    while (j < line.size() && line[j] != ',' && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
    const std::string field = line.substr(i, j - i);
    double v = 0.0;
    if (!tn::host::tools::csv::ParseDecimal(field.c_str(), &v)) return false;
    out->push_back(v);
    i = j;
  }
  return true;
}

// One point of each mode: prints its CSV row and returns -1, or returns Error's exit status.
int Lla2Ecef(const std::vector<double>& v, long line_no) {
  if (v.size() != 3) return Error(1, "expected 3 numbers (lat_deg,lon_deg,h_m)%s", "", line_no);
  const auto r =
      tn::math::EcefFromGeodetic<double>({v[0] * tn::math::kRadPerDeg, v[1] * tn::math::kRadPerDeg, v[2]});
  if (!r.ok()) return Error(1, "latitude outside [-90, 90] or height outside [-1e6, 1e9] m%s", "", line_no);
  if (!tn::host::tools::csv::AllFinite(r->x(), r->y(), r->z()))
    return Error(1, "result not finite%s", "", line_no);
  std::printf("%.6f,%.6f,%.6f\n", r->x(), r->y(), r->z());
  return -1;
}

int Ecef2Lla(const std::vector<double>& v, long line_no) {
  if (v.size() != 3) return Error(1, "expected 3 numbers (x_m,y_m,z_m)%s", "", line_no);
  const auto g = tn::math::GeodeticFromEcef<double>(Eigen::Vector3d(v[0], v[1], v[2]));
  if (!g.ok()) return Error(1, "point within 1000 km of the Earth's centre%s", "", line_no);
  if (!tn::host::tools::csv::AllFinite(g->lat_rad, g->lon_rad, g->h_m)) {
    return Error(1, "point too far from the Earth (|x|,|y|,|z| up to 1e9 m): the result is not finite%s", "",
                 line_no);
  }
  std::printf("%.12f,%.12f,%.6f\n", g->lat_rad / tn::math::kRadPerDeg, g->lon_rad / tn::math::kRadPerDeg,
              g->h_m);
  return -1;
}

int Gravity(const std::vector<double>& v, long line_no) {
  if (v.size() != 2 && v.size() != 3) {
    return Error(1, "expected lat_deg,h_m or lat_deg,lon_deg,h_m%s", "", line_no);
  }
  const double lat = v[0], h = v.back();
  if (lat < -90.0 || lat > 90.0 || h < -1.0e6 || h > 1.0e9) {
    return Error(1, "latitude outside [-90, 90] or height outside [-1e6, 1e9] m%s", "", line_no);
  }
  const Eigen::Vector3d g = tn::math::NormalGravityNed_mps2<double>(lat * tn::math::kRadPerDeg, h);
  const double g_simple = tn::math::wgs84::NormalGravitySimple_mps2<double>(lat * tn::math::kRadPerDeg, h);
  if (!tn::host::tools::csv::AllFinite(g.x(), g.y(), g.z(), g_simple))
    return Error(1, "result not finite%s", "", line_no);
  std::printf("%.10f,%.10f,%.10f,%.10f,%.10f\n", g.x(), g.y(), g.z(), g.norm(), g_simple);
  return -1;
}

int RunGeodesy(int argc, char** argv) {
  std::string mode;
  bool no_header = false;
  std::vector<std::string> modes;
  tn::host::tools::args::Parser args("tnav geodesy");
  args.Flag("--no-header", &no_header).Positional(&modes, 1);
  if (const int rc = args.Run(argc, argv, 1, Usage); rc >= 0) return rc;
  const bool header = !no_header;
  if (!modes.empty()) mode = modes[0];
  if (mode != "lla2ecef" && mode != "ecef2lla" && mode != "gravity") {
    Usage(stderr);
    return Error(2, mode.empty() ? "missing mode%s" : "unknown mode '%s'", mode.c_str());
  }
  if (header) {
    if (mode == "lla2ecef") std::printf("x_m,y_m,z_m\n");
    if (mode == "ecef2lla") std::printf("lat_deg,lon_deg,h_m\n");
    if (mode == "gravity") std::printf("g_north_mps2,g_east_mps2,g_down_mps2,g_mps2,g_simple_mps2\n");
  }
  std::string input_error;
  // stdin must be a file or a pipe: a directory or a device is refused (OpenInput's rules).
  std::FILE* in = tn::host::OpenInput("-", input_error);
  if (in == nullptr) return Error(1, "stdin: %s", input_error.c_str());
  tn::host::LineReader reader(in, 4096);
  std::string line;
  long line_no = 0, points = 0;
  bool first_data = true;
  std::vector<double> v;
  tn::host::LineReader::Status st;
  while ((st = reader.Next(line)) == tn::host::LineReader::kLine) {
    line_no = reader.line_no();
    const size_t k = line.find_first_not_of(" \t");
    if (k == std::string::npos || line[k] == '#') continue;
    if (!ParseNumbers(line, &v)) {
      // A header starts with a name; "nan" or "inf" are numbers (and rejected as non-finite).
      char* end = nullptr;
      std::strtod(line.c_str() + k, &end);
      const bool is_header =
          first_data && std::isalpha(static_cast<unsigned char>(line[k])) && end == line.c_str() + k;
      first_data = false;
      if (is_header) continue;
      return Error(1, "not a list of finite numbers: '%s'", line.c_str(), line_no);
    }
    first_data = false;
    const int rc = mode == "lla2ecef"   ? Lla2Ecef(v, line_no)
                   : mode == "ecef2lla" ? Ecef2Lla(v, line_no)
                                        : Gravity(v, line_no);
    if (rc >= 0) return rc;
    ++points;
  }
  if (st == tn::host::LineReader::kError) return Error(1, "stdin: %s", reader.error().c_str());
  if (points == 0) return Error(1, "no points on stdin%s");
  return 0;
}

}  // namespace

TNAV_COMMAND(geodesy, "WGS84 lla2ecef | ecef2lla | normal gravity, points from stdin", RunGeodesy);
