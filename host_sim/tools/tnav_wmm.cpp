// tnav wmm: geomagnetic field at one point and date, like NOAA's point calculator (WMM2025 or IGRF-14).
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "host_sim/tools/args.hpp"
#include "host_sim/tools/tnav_command.hpp"
#include "math/magnetic_model.hpp"
#include "math/units.hpp"

namespace {

using tn::math::MagneticModelId;
namespace warn = tn::math::magnetic_warning;

void Usage(std::FILE* out) {
  std::fprintf(
      out,
      "usage: tnav wmm --lat-deg L --lon-deg L --alt-km H --year Y [--model wmm2025|igrf14] [--json]\n"
      "\n"
      "Geomagnetic field at geodetic latitude/longitude (degrees, WGS84), height above the ellipsoid (km)\n"
      "and date (decimal year such as 2026.25, or YYYY-MM-DD).\n"
      "  --model wmm2025  World Magnetic Model 2025, valid 2025.0-2030.0 (default)\n"
      "  --model igrf14   IGRF-14, 1900.0-2030.0 (for old recordings)\n"
      "  --json           one JSON object: declination_deg, inclination_deg, h_nt, x_nt, y_nt, z_nt,\n"
      "                   f_nt, gv_deg (null where grid variation is not defined, |lat| < 55 deg), the\n"
      "                   rates <name>_per_year, and warnings (array of strings)\n"
      "Dates outside the model's validity and heights outside -1..850 km still compute, with a warning.\n"
      "Exit status: 0 ok, 1 a non-finite result (never printed), 2 bad arguments.\n");
}

int Fail(const std::string& msg) {
  std::fprintf(stderr, "tnav wmm: error: %s\n", msg.c_str());
  return 2;
}

bool ParseNumber(const char* s, double* out) { return tn::host::tools::csv::ParseDecimal(s, out); }

// Decimal year ("2026.25") or calendar date ("2026-04-02").
bool ParseYear(const char* s, double* out) {
  int y = 0, m = 0, d = 0;
  char tail = 0;
  if (std::strlen(s) == 10 && std::sscanf(s, "%4d-%2d-%2d%c", &y, &m, &d, &tail) == 3) {
    const auto r = tn::math::DecimalYear(y, m, d);
    if (!r.ok()) return false;
    *out = *r;
    return true;
  }
  return ParseNumber(s, out);
}

std::vector<std::string> WarningNames(uint32_t w) {
  std::vector<std::string> names;
  if (w & warn::kDateOutsideValidity) names.push_back("date_outside_model_validity");
  if (w & warn::kHeightOutsideValidity) names.push_back("height_outside_-1_to_850_km");
  if (w & warn::kHorizontalFieldBlackout) {
    names.push_back("blackout_zone_h_below_2000_nt");
  } else if (w & warn::kHorizontalFieldWeak) {
    names.push_back("caution_zone_h_below_6000_nt");
  }
  return names;
}

// One point and date, as the arguments give them.
struct WmmQuery {
  double lat_deg = NAN, lon_deg = NAN, alt_km = NAN, year = NAN;
  MagneticModelId model = MagneticModelId::kWmm2025;
  bool json = false;
};

// Parses and range-checks the arguments. Returns -1 to go on, else the exit status.
int ParseWmmArgs(int argc, char** argv, WmmQuery& q) {
  double& lat = q.lat_deg;
  double& lon = q.lon_deg;
  double& alt = q.alt_km;
  double& year = q.year;
  MagneticModelId& model = q.model;
  bool have_lat = false, have_lon = false, have_alt = false, have_year = false;
  tn::host::tools::args::Parser args("tnav wmm");
  args.Flag("--json", &q.json)
      .Number("--lat-deg", &lat, -1e300, 1e300, &have_lat)  // ranges checked below, with their own messages
      .Number("--lon-deg", &lon, -1e300, 1e300, &have_lon)
      .Number("--alt-km", &alt, -1e300, 1e300, &have_alt)
      .Custom("--year",
              [&](const char* v, std::string& why) {
                if (!ParseYear(v, &year)) {
                  why = std::string("cannot parse '") + v + "' (decimal year or YYYY-MM-DD)";
                  return false;
                }
                have_year = true;
                return true;
              })
      .Custom("--model", [&](const char* v, std::string& why) {
        if (std::strcmp(v, "wmm2025") == 0) {
          model = MagneticModelId::kWmm2025;
        } else if (std::strcmp(v, "igrf14") == 0) {
          model = MagneticModelId::kIgrf14;
        } else {
          why = std::string("unknown model '") + v + "' (use wmm2025 or igrf14)";
          return false;
        }
        return true;
      });
  if (const int rc = args.Run(argc, argv, 1, Usage); rc >= 0) return rc;
  if (!have_lat || !have_lon || !have_alt || !have_year) {
    return Fail("--lat-deg, --lon-deg, --alt-km and --year are all required");
  }
  if (lat < -90.0 || lat > 90.0) return Fail("--lat-deg must be within -90..90");
  if (lon < -360.0 || lon > 360.0) return Fail("--lon-deg must be within -360..360");
  if (alt * 1000.0 < tn::math::kMinHeightHard_m || alt * 1000.0 > tn::math::kMaxHeightHard_m) {
    return Fail("--alt-km must be within -1000..40000");
  }
  if (year < tn::math::kMinYearHard || year > tn::math::kMaxYearHard) {
    return Fail("--year must be within 1900..2100");
  }
  return -1;
}

using Elements = tn::math::MagneticElements<double>;

void PrintWmmJson(const WmmQuery& q, const Elements& e, const std::vector<std::string>& warnings) {
  const auto info = tn::math::GetMagneticModelInfo(q.model);
  const double lat = q.lat_deg, lon = q.lon_deg, alt = q.alt_km, year = q.year;
  std::printf("{\"model\": \"%s\", \"lat_deg\": %.9g, \"lon_deg\": %.9g, \"alt_km\": %.9g, \"year\": %.9g, ",
              info.name, lat, lon, alt, year);
  std::printf("\"declination_deg\": %.8f, \"inclination_deg\": %.8f, ", e.decl_rad / tn::math::kRadPerDeg,
              e.incl_rad / tn::math::kRadPerDeg);
  std::printf("\"h_nt\": %.6f, \"x_nt\": %.6f, \"y_nt\": %.6f, \"z_nt\": %.6f, \"f_nt\": %.6f, ", e.h_nt,
              e.x_nt, e.y_nt, e.z_nt, e.f_nt);
  if (e.gv_defined) {
    std::printf("\"gv_deg\": %.8f, ", e.gv_rad / tn::math::kRadPerDeg);
  } else {
    std::printf("\"gv_deg\": null, ");
  }
  std::printf("\"declination_deg_per_year\": %.8f, \"inclination_deg_per_year\": %.8f, ",
              e.decl_dot_radpy / tn::math::kRadPerDeg, e.incl_dot_radpy / tn::math::kRadPerDeg);
  std::printf(
      "\"h_nt_per_year\": %.6f, \"x_nt_per_year\": %.6f, \"y_nt_per_year\": %.6f, "
      "\"z_nt_per_year\": %.6f, \"f_nt_per_year\": %.6f, ",
      e.h_dot_ntpy, e.x_dot_ntpy, e.y_dot_ntpy, e.z_dot_ntpy, e.f_dot_ntpy);
  std::printf("\"warnings\": [");
  for (size_t i = 0; i < warnings.size(); ++i) std::printf("%s\"%s\"", i ? ", " : "", warnings[i].c_str());
  std::printf("]}\n");
}

void PrintWmmText(const WmmQuery& q, const Elements& e, const std::vector<std::string>& warnings) {
  const auto info = tn::math::GetMagneticModelInfo(q.model);
  const double lat = q.lat_deg, lon = q.lon_deg, alt = q.alt_km, year = q.year;
  std::printf("Model: %s   lat %.6f deg  lon %.6f deg  height %.3f km  date %.4f\n\n", info.name, lat, lon,
              alt, year);
  std::printf("  %-22s %16s %16s\n", "element", "value", "change/year");
  std::printf("  %-22s %12.4f deg %12.4f deg\n", "D declination", e.decl_rad / tn::math::kRadPerDeg,
              e.decl_dot_radpy / tn::math::kRadPerDeg);
  std::printf("  %-22s %12.4f deg %12.4f deg\n", "I inclination", e.incl_rad / tn::math::kRadPerDeg,
              e.incl_dot_radpy / tn::math::kRadPerDeg);
  std::printf("  %-22s %13.1f nT %13.1f nT\n", "H horizontal", e.h_nt, e.h_dot_ntpy);
  std::printf("  %-22s %13.1f nT %13.1f nT\n", "X north", e.x_nt, e.x_dot_ntpy);
  std::printf("  %-22s %13.1f nT %13.1f nT\n", "Y east", e.y_nt, e.y_dot_ntpy);
  std::printf("  %-22s %13.1f nT %13.1f nT\n", "Z down", e.z_nt, e.z_dot_ntpy);
  std::printf("  %-22s %13.1f nT %13.1f nT\n", "F total", e.f_nt, e.f_dot_ntpy);
  if (e.gv_defined) std::printf("  %-22s %12.4f deg\n", "GV grid variation", e.gv_rad / tn::math::kRadPerDeg);
  for (const std::string& w : warnings) std::printf("warning: %s\n", w.c_str());
}

int RunWmm(int argc, char** argv) {
  WmmQuery q;
  if (const int rc = ParseWmmArgs(argc, argv, q); rc >= 0) return rc;
  const auto r = tn::math::EvaluateMagneticModel<double>(
      q.model, q.lat_deg * tn::math::kRadPerDeg, q.lon_deg * tn::math::kRadPerDeg, q.alt_km * 1000.0, q.year);
  if (!r.ok())
    return Fail("model evaluation rejected the input (error " + std::to_string(int(r.error())) + ")");
  const auto& e = *r;
  if (!tn::host::tools::csv::AllFinite(e.decl_rad, e.incl_rad, e.h_nt, e.x_nt, e.y_nt, e.z_nt, e.f_nt,
                                       e.decl_dot_radpy, e.incl_dot_radpy, e.h_dot_ntpy, e.x_dot_ntpy,
                                       e.y_dot_ntpy, e.z_dot_ntpy, e.f_dot_ntpy)) {
    std::fprintf(stderr, "tnav wmm: error: the model gives a non-finite result at this point\n");
    return 1;
  }
  const std::vector<std::string> warnings = WarningNames(e.warnings);
  if (q.json) {
    PrintWmmJson(q, e, warnings);
  } else {
    PrintWmmText(q, e, warnings);
  }
  return 0;
}

}  // namespace

TNAV_COMMAND(wmm, "geomagnetic field (WMM2025 / IGRF-14) at a point and date", RunWmm);
