// tnav air: one air-data computation from static pressure, differential pressure and temperature.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "host_sim/tools/args.hpp"
#include "host_sim/tools/tnav_command.hpp"
#include "math/air_data.hpp"
#include "math/atmosphere.hpp"

namespace {

constexpr double kKtPerMps = 3600.0 / 1852.0;

void Usage(std::FILE* out) {
  std::fprintf(
      out,
      "usage: tnav air --static-pa P --diff-pa Q --oat-c T [--rh-pct RH] [--qnh-hpa QNH] [--tat]\n"
      "                [--recovery R] [--min-qc-pa Q] [--pec IAS:DELTA,...] [--json]\n"
      "\n"
      "  --static-pa P   static pressure, Pa (> 0)\n"
      "  --diff-pa Q     pitot-static differential (impact) pressure, Pa, zero-corrected\n"
      "  --oat-c T       outside air temperature, deg C (total temperature with --tat)\n"
      "  --rh-pct RH     relative humidity 0..100 %% (default: dry air)\n"
      "  --qnh-hpa QNH   altimeter setting for baro_alt_m, hPa (default 1013.25)\n"
      "  --tat           --oat-c is a total-temperature probe reading; OAT from recovery factor\n"
      "  --recovery R    probe recovery factor 0..1 (default 1)\n"
      "  --min-qc-pa Q   minimum impact pressure for a valid airspeed, Pa (default 10)\n"
      "  --pec TABLE     position-error table, IAS:CAS-IAS pairs in m/s, increasing IAS\n"
      "  --json          one JSON object instead of text\n"
      "\n"
      "Compressible subsonic (Saint-Venant) relations, US-1976 standard atmosphere; see docs/air_data.md.\n"
      "Numbers are decimal (no hex, nan or inf); an option given twice is an error.\n"
      "Exit status: 0 ok, 2 bad arguments, 1 input rejected (e.g. supersonic, RH out of range).\n");
}

bool ParseDouble(const char* s, double* v) { return tn::host::tools::csv::ParseDecimal(s, v); }

bool ParsePec(const char* s, tn::math::air::PositionErrorTable<double>* t) {
  std::string str(s);
  size_t pos = 0;
  t->count = 0;
  while (pos <= str.size()) {
    size_t comma = str.find(',', pos);
    if (comma == std::string::npos) comma = str.size();
    const std::string pair = str.substr(pos, comma - pos);
    const size_t colon = pair.find(':');
    if (colon == std::string::npos || t->count >= tn::math::air::PositionErrorTable<double>::kMaxPoints)
      return false;
    if (!ParseDouble(pair.substr(0, colon).c_str(), &t->ias_mps[t->count]) ||
        !ParseDouble(pair.substr(colon + 1).c_str(), &t->delta_mps[t->count])) {
      return false;
    }
    ++t->count;
    pos = comma + 1;
  }
  return t->count > 0;
}

void PrintWarnings(std::FILE* out, uint32_t w, bool json) {
  const struct {
    uint32_t bit;
    const char* name;
  } kNames[] = {
      {tn::math::air::kWarnAirspeedBelowMinimum, "airspeed_below_minimum"},
      {tn::math::air::kWarnNegativeDiffPressure, "negative_diff_pressure_clamped"},
      {tn::math::air::kWarnPositionErrorClamped, "position_error_table_clamped"},
      {tn::math::air::kWarnHumidityUnknown, "humidity_unknown_dry_air_assumed"},
  };
  bool first = true;
  for (const auto& n : kNames) {
    if (!(w & n.bit)) continue;
    if (json) {
      std::fprintf(out, "%s\"%s\"", first ? "" : ", ", n.name);
    } else {
      std::fprintf(out, "%s%s", first ? "" : ", ", n.name);
    }
    first = false;
  }
  if (!json && first) std::fprintf(out, "none");
}

// The computation the arguments ask for. params.position_error points into pec: not copied.
struct AirQuery {
  tn::math::air::AirDataInput<double> in{};
  tn::math::air::AirDataParams<double> params;
  tn::math::air::PositionErrorTable<double> pec{};
  double oat_c = 0.0;  // --oat-c as given, deg C
  bool json = false;
};

// Parses the arguments into q. Returns -1 to go on, else the exit status.
int ParseAirArgs(int argc, char** argv, AirQuery& q) {
  tn::math::air::AirDataInput<double>& in = q.in;
  tn::math::air::AirDataParams<double>& params = q.params;
  tn::math::air::PositionErrorTable<double>& pec = q.pec;
  bool have_p = false, have_q = false, have_t = false, have_rh = false;
  double& oat_c = q.oat_c;
  double qnh_hpa = in.qnh_Pa / 100.0;
  constexpr double kBig = 1.0e12;  // the physical ranges are checked by ComputeAirData (exit 1)
  tn::host::tools::args::Parser args("tnav air");
  args.Flag("--json", &q.json)
      .Flag("--tat", &in.temperature_is_total)
      .Number("--static-pa", &in.static_Pa, -kBig, kBig, &have_p)
      .Number("--diff-pa", &in.diff_Pa, -kBig, kBig, &have_q)
      .Number("--oat-c", &oat_c, -kBig, kBig, &have_t)
      .Number("--rh-pct", &in.rh_pct, -kBig, kBig, &have_rh)
      .Number("--qnh-hpa", &qnh_hpa, -kBig, kBig)
      .Number("--recovery", &params.recovery_factor, -kBig, kBig)
      .Number("--min-qc-pa", &params.min_qc_Pa, -kBig, kBig)
      .Custom("--pec", [&](const char* v, std::string& why) {
        if (!ParsePec(v, &pec)) {
          why = std::string("wants IAS:DELTA pairs in m/s separated by commas, got '") + v + "'";
          return false;
        }
        params.position_error = &pec;
        return true;
      });
  if (const int rc = args.Run(argc, argv, 1, Usage); rc >= 0) return rc;
  in.has_rh = have_rh;
  in.qnh_Pa = qnh_hpa * 100.0;
  if (!have_p || !have_q || !have_t) {
    std::fprintf(stderr,
                 "tnav air: error: --static-pa, --diff-pa and --oat-c are required (see tnav air --help)\n");
    return 2;
  }
  return -1;
}

using AirOutput = tn::math::air::AirDataOutput<double>;

void PrintAirJson(const AirOutput& o) {
  std::printf(
      "{\"pressure_alt_m\": %.4f, \"baro_alt_m\": %.4f, \"density_alt_m\": %.4f, \"density_alt_dry_m\": "
      "%.4f, "
      "\"ias_mps\": %.5f, \"cas_mps\": %.5f, \"eas_mps\": %.5f, \"tas_mps\": %.5f, \"mach\": %.6f, "
      "\"rho_kgpm3\": %.9g, \"oat_c\": %.4f, \"vapour_pressure_pa\": %.3f, \"virtual_temp_c\": %.4f, "
      "\"airspeed_valid\": %s, \"warnings\": [",
      o.pressure_alt_m, o.baro_alt_m, o.density_alt_m, o.density_alt_dry_m, o.ias_mps, o.cas_mps, o.eas_mps,
      o.tas_mps, o.mach, o.rho_kgpm3, o.oat_K - tn::math::atmosphere::kZeroCelsius_K, o.vapour_pressure_Pa,
      o.virtual_temp_K - tn::math::atmosphere::kZeroCelsius_K, o.airspeed_valid ? "true" : "false");
  PrintWarnings(stdout, o.warnings, true);
  std::printf("]}\n");
}

void PrintAirText(const tn::math::air::AirDataInput<double>& in, const AirOutput& o) {
  std::printf("pressure altitude  %10.2f m   (%.0f ft)\n", o.pressure_alt_m, o.pressure_alt_m / 0.3048);
  std::printf("baro altitude      %10.2f m   (QNH %.2f hPa)\n", o.baro_alt_m, in.qnh_Pa / 100.0);
  std::printf("density altitude   %10.2f m   (dry air: %.2f m)\n", o.density_alt_m, o.density_alt_dry_m);
  std::printf("IAS                %10.3f m/s (%.2f kt)%s\n", o.ias_mps, o.ias_mps * kKtPerMps,
              o.airspeed_valid ? "" : "  INVALID");
  std::printf("CAS                %10.3f m/s (%.2f kt)\n", o.cas_mps, o.cas_mps * kKtPerMps);
  std::printf("EAS                %10.3f m/s (%.2f kt)\n", o.eas_mps, o.eas_mps * kKtPerMps);
  std::printf("TAS                %10.3f m/s (%.2f kt)\n", o.tas_mps, o.tas_mps * kKtPerMps);
  std::printf("Mach               %10.4f\n", o.mach);
  std::printf("density            %10.5f kg/m^3\n", o.rho_kgpm3);
  std::printf("OAT                %10.2f C\n", o.oat_K - tn::math::atmosphere::kZeroCelsius_K);
  if (in.has_rh) {
    std::printf("vapour pressure    %10.1f Pa, virtual temperature %.2f C\n", o.vapour_pressure_Pa,
                o.virtual_temp_K - tn::math::atmosphere::kZeroCelsius_K);
  }
  std::printf("warnings           ");
  PrintWarnings(stdout, o.warnings, false);
  std::printf("\n");
}

int RunAir(int argc, char** argv) {
  AirQuery q;
  if (const int rc = ParseAirArgs(argc, argv, q); rc >= 0) return rc;
  tn::math::air::AirDataInput<double>& in = q.in;
  // Clear messages for the common mistakes before the library's own checks.
  if (std::isfinite(in.static_Pa) && !(in.static_Pa > 0.0)) {
    std::fprintf(stderr, "tnav air: error: static pressure must be positive, got %g Pa\n", in.static_Pa);
    return 1;
  }
  in.temperature_K = q.oat_c + tn::math::atmosphere::kZeroCelsius_K;
  const auto r = tn::math::air::ComputeAirData(in, q.params);
  if (!r.ok()) {
    std::fprintf(stderr, "tnav air: error: %s\n", tn::math::air::AirDataErrorMessage(r.error()));
    return 1;
  }
  const tn::math::air::AirDataOutput<double>& o = *r;
  if (!tn::host::tools::csv::AllFinite(o.pressure_alt_m, o.baro_alt_m, o.density_alt_m, o.density_alt_dry_m,
                                       o.ias_mps, o.cas_mps, o.eas_mps, o.tas_mps, o.mach, o.rho_kgpm3,
                                       o.oat_K, o.vapour_pressure_Pa, o.virtual_temp_K)) {
    std::fprintf(stderr, "tnav air: error: the inputs give a non-finite result (out of the model's range)\n");
    return 1;
  }
  if (q.json) {
    PrintAirJson(o);
  } else {
    PrintAirText(in, o);
  }
  return 0;
}

}  // namespace

TNAV_COMMAND(air, "air data: altitudes and airspeeds from static/differential pressure and temperature",
             RunAir);
