#include "math/air_data.hpp"

#include <cmath>

#include "math/atmosphere.hpp"
#include "math/humidity.hpp"
#include "math/numeric.hpp"

namespace tn::math::air {
namespace {

namespace atm = ::tn::math::atmosphere;

// (gamma-1)/2 and gamma/(gamma-1) for gamma = 1.4.
template <typename T>
constexpr T kHalfGm1 = T(0.2);
template <typename T>
constexpr T kGOverGm1 = T(3.5);

// x^(1/3.5) - 1 for x = 1 + q, computed as expm1(log1p(q)/3.5) so that small q keeps its precision in float.
template <typename T>
T PowMinusOne(T q, T exponent) {
  return std::expm1(exponent * std::log1p(q));
}

}  // namespace

template <typename T>
T MachFromQc(T qc_Pa, T static_Pa) {
  const T q = qc_Pa > T(0) ? qc_Pa / static_Pa : T(0);
  return std::sqrt(PowMinusOne(q, T(1) / kGOverGm1<T>) / kHalfGm1<T>);
}

template <typename T>
T QcFromMach_Pa(T mach, T static_Pa) {
  return static_Pa * PowMinusOne(kHalfGm1<T> * mach * mach, kGOverGm1<T>);
}

template <typename T>
T CasFromQc_mps(T qc_Pa) {
  return static_cast<T>(atm::kA0_mps) * MachFromQc(qc_Pa, static_cast<T>(atm::kP0_Pa));
}

template <typename T>
T QcFromCas_Pa(T cas_mps) {
  return QcFromMach_Pa(cas_mps / static_cast<T>(atm::kA0_mps), static_cast<T>(atm::kP0_Pa));
}

template <typename T>
T OatFromTat_K(T tat_K, T mach, T recovery_factor) {
  return tat_K / (T(1) + recovery_factor * kHalfGm1<T> * mach * mach);
}

template <typename T>
bool ValidatePositionErrorTable(const PositionErrorTable<T>& table) {
  if (table.count > PositionErrorTable<T>::kMaxPoints) return false;
  for (size_t i = 0; i < table.count; ++i) {
    if (!AllFinite(table.ias_mps[i]) || !AllFinite(table.delta_mps[i])) return false;
    if (i > 0 && !(table.ias_mps[i] > table.ias_mps[i - 1])) return false;
  }
  return true;
}

template <typename T>
T ApplyPositionError_mps(const PositionErrorTable<T>* table, T ias_mps, bool* clamped) {
  if (clamped != nullptr) *clamped = false;
  if (table == nullptr || table->count == 0) return ias_mps;
  const size_t n = table->count;
  if (ias_mps <= table->ias_mps[0] || n == 1) {
    if (clamped != nullptr) *clamped = ias_mps != table->ias_mps[0];
    return ias_mps + table->delta_mps[0];
  }
  if (ias_mps >= table->ias_mps[n - 1]) {
    if (clamped != nullptr) *clamped = ias_mps > table->ias_mps[n - 1];
    return ias_mps + table->delta_mps[n - 1];
  }
  size_t i = 1;
  while (i < n - 1 && ias_mps > table->ias_mps[i]) ++i;
  const T x0 = table->ias_mps[i - 1];
  const T x1 = table->ias_mps[i];
  const T w = (ias_mps - x0) / (x1 - x0);
  return ias_mps + table->delta_mps[i - 1] + w * (table->delta_mps[i] - table->delta_mps[i - 1]);
}

template <typename T>
Result<AirDataOutput<T>, AirDataError> ComputeAirData(const AirDataInput<T>& in,
                                                      const AirDataParams<T>& params) {
  if (!AllFinite(in.static_Pa) || !AllFinite(in.diff_Pa) || !AllFinite(in.temperature_K) ||
      !AllFinite(in.qnh_Pa) || (in.has_rh && !AllFinite(in.rh_pct))) {
    return AirDataError::kNotFinite;
  }
  if (!AllFinite(params.min_qc_Pa) || !(params.min_qc_Pa >= T(0)) || !(params.recovery_factor >= T(0)) ||
      !(params.recovery_factor <= T(1)) || !(params.max_mach > T(0)) || !(params.max_mach <= T(1))) {
    return AirDataError::kBadParams;
  }
  if (params.position_error != nullptr && !ValidatePositionErrorTable(*params.position_error)) {
    return AirDataError::kBadPositionErrorTable;
  }
  if (!(in.temperature_K >= T(150)) || !(in.temperature_K <= T(350)))
    return AirDataError::kTemperatureOutOfRange;
  if (in.has_rh && (!(in.rh_pct >= T(0)) || !(in.rh_pct <= T(100)))) return AirDataError::kHumidityOutOfRange;
  if (!(in.qnh_Pa >= T(80000)) || !(in.qnh_Pa <= T(110000))) return AirDataError::kQnhOutOfRange;

  AirDataOutput<T> out{};
  const Result<T, atm::AtmosphereError> h_p = atm::PressureAltitude_m(in.static_Pa);
  if (!h_p.ok()) return AirDataError::kStaticPressureOutOfRange;
  out.pressure_alt_m = *h_p;
  const Result<T, atm::AtmosphereError> h_baro = atm::BaroAltitude_m(in.static_Pa, in.qnh_Pa);
  if (!h_baro.ok()) return AirDataError::kQnhOutOfRange;
  out.baro_alt_m = *h_baro;

  // Impact pressure: noise may make it negative at rest; that is zero airspeed, never NaN.
  T qc = in.diff_Pa;
  if (qc < T(0)) {
    out.warnings |= kWarnNegativeDiffPressure;
    qc = T(0);
  }
  const T qc_max = QcFromMach_Pa(params.max_mach, in.static_Pa);
  if (qc >= qc_max) return AirDataError::kSupersonic;

  out.airspeed_valid = qc >= params.min_qc_Pa && qc > T(0);
  if (!out.airspeed_valid) {
    out.warnings |= kWarnAirspeedBelowMinimum;
    qc = T(0);
  }
  out.ias_mps = CasFromQc_mps(qc);
  bool clamped = false;
  out.cas_mps =
      out.airspeed_valid ? ApplyPositionError_mps(params.position_error, out.ias_mps, &clamped) : out.ias_mps;
  if (clamped) out.warnings |= kWarnPositionErrorClamped;
  if (out.cas_mps < T(0)) out.cas_mps = T(0);
  const T qc_corrected = QcFromCas_Pa(out.cas_mps);
  if (qc_corrected >= qc_max) return AirDataError::kSupersonic;
  out.mach = MachFromQc(qc_corrected, in.static_Pa);

  out.oat_K = in.temperature_is_total ? OatFromTat_K(in.temperature_K, out.mach, params.recovery_factor)
                                      : in.temperature_K;

  // Density: moist when RH is known (vapour partial pressure from Buck), dry otherwise.
  const T rho_dry = in.static_Pa / (static_cast<T>(atm::kRAir_JpkgK) * out.oat_K);
  out.rho_kgpm3 = rho_dry;
  out.virtual_temp_K = out.oat_K;
  if (in.has_rh) {
    const Result<T, humidity::HumidityError> e =
        humidity::VapourPressure_Pa(in.static_Pa, out.oat_K, in.rh_pct);
    if (!e.ok()) {
      return e.error() == humidity::HumidityError::kTemperatureOutOfRange
                 ? AirDataError::kTemperatureOutOfRange
                 : AirDataError::kHumidityOutOfRange;
    }
    const Result<T, humidity::HumidityError> rho =
        humidity::MoistAirDensity_kgpm3(in.static_Pa, out.oat_K, *e);
    const Result<T, humidity::HumidityError> tv = humidity::VirtualTemperature_K(in.static_Pa, out.oat_K, *e);
    if (!rho.ok() || !tv.ok()) return AirDataError::kHumidityOutOfRange;
    out.vapour_pressure_Pa = *e;
    out.rho_kgpm3 = *rho;
    out.virtual_temp_K = *tv;
  } else {
    out.warnings |= kWarnHumidityUnknown;
  }

  const Result<T, atm::AtmosphereError> h_rho = atm::DensityAltitude_m(out.rho_kgpm3);
  const Result<T, atm::AtmosphereError> h_rho_dry = atm::DensityAltitude_m(rho_dry);
  if (!h_rho.ok() || !h_rho_dry.ok()) return AirDataError::kStaticPressureOutOfRange;
  out.density_alt_m = *h_rho;
  out.density_alt_dry_m = *h_rho_dry;

  // TAS = M a with a = sqrt(gamma p / rho): the humid density enters through the speed of sound.
  const T a_mps = std::sqrt(static_cast<T>(atm::kGamma) * in.static_Pa / out.rho_kgpm3);
  out.tas_mps = out.mach * a_mps;
  out.eas_mps = out.tas_mps * std::sqrt(out.rho_kgpm3 / static_cast<T>(atm::kRho0_kgpm3));
  return out;
}

const char* AirDataErrorMessage(AirDataError e) {
  switch (e) {
    case AirDataError::kNotFinite:
      return "input is not a finite number";
    case AirDataError::kStaticPressureOutOfRange:
      return "static pressure must be positive and within the standard atmosphere (-5 km .. 84 km)";
    case AirDataError::kTemperatureOutOfRange:
      return "temperature outside 150..350 K";
    case AirDataError::kHumidityOutOfRange:
      return "relative humidity outside 0..100 % (or vapour pressure >= static)";
    case AirDataError::kQnhOutOfRange:
      return "QNH outside 800..1100 hPa";
    case AirDataError::kSupersonic:
      return "differential pressure implies supersonic flow (Mach >= max); not subsonic";
    case AirDataError::kBadPositionErrorTable:
      return "position-error table not strictly increasing or not finite";
    case AirDataError::kBadParams:
      return "bad air-data parameters";
  }
  return "unknown air-data error";
}

#define TN_AIR_INSTANTIATE(T)                                                               \
  template T MachFromQc<T>(T, T);                                                           \
  template T QcFromMach_Pa<T>(T, T);                                                        \
  template T CasFromQc_mps<T>(T);                                                           \
  template T QcFromCas_Pa<T>(T);                                                            \
  template T OatFromTat_K<T>(T, T, T);                                                      \
  template bool ValidatePositionErrorTable<T>(const PositionErrorTable<T>&);                \
  template T ApplyPositionError_mps<T>(const PositionErrorTable<T>*, T, bool*);             \
  template Result<AirDataOutput<T>, AirDataError> ComputeAirData<T>(const AirDataInput<T>&, \
                                                                    const AirDataParams<T>&);

TN_AIR_INSTANTIATE(float)
TN_AIR_INSTANTIATE(double)
#undef TN_AIR_INSTANTIATE

}  // namespace tn::math::air
