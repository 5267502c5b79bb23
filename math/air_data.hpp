// Air-data computer: altitudes and airspeeds from static pressure, pitot-static differential (impact)
// pressure and outside air temperature, with optional humidity. Compressible subsonic (Saint-Venant) flow
// throughout:
//
//   qc / p = (1 + (gamma-1)/2 M^2)^(gamma/(gamma-1)) - 1                      (isentropic impact pressure)
//   CAS    = a0 sqrt(5 ((qc/p0 + 1)^(2/7) - 1))                               (the same at ISA sea level)
//   TAS    = M a,  a = sqrt(gamma p / rho)  (= sqrt(gamma R T) for dry air; humid density when RH is known)
//   EAS    = TAS sqrt(rho / rho0)
//   OAT    = TAT / (1 + r (gamma-1)/2 M^2)                                    (probe recovery factor r)
//
// References: NASA RP-1046 (W. Gracey, "Measurement of Aircraft Speed and Altitude", 1980), eqs. for qc, Vc,
// M; NACA Report 1135 for the isentropic relations. Constants: US-1976 (math/atmosphere.hpp).
//
// IAS is the airspeed computed from the measured qc; CAS is IAS corrected by an optional user-supplied
// position-error table (IAS -> CAS - IAS, linear interpolation, clamped at the ends). Mach, TAS and EAS use
// the impact pressure that corresponds to CAS.
#pragma once

#include <cstddef>
#include <cstdint>

#include "math/result.hpp"

namespace tn::math::air {

enum class AirDataError : uint8_t {
  kNotFinite = 1,  // an input is NaN or infinite
  kStaticPressureOutOfRange =
      2,                       // static pressure not positive or outside the standard atmosphere (-5..84 km)
  kTemperatureOutOfRange = 3,  // OAT/TAT outside 150..350 K
  kHumidityOutOfRange = 4,     // RH outside 0..100 %, or the vapour pressure would reach the static pressure
  kQnhOutOfRange = 5,          // altimeter setting outside 800..1100 hPa
  kSupersonic = 6,             // qc/p implies Mach >= max_mach: the subsonic relations do not apply
  kBadPositionErrorTable = 7,  // table not strictly increasing in IAS, too long, or not finite
  kBadParams = 8,              // recovery factor outside 0..1, negative minimum qc, max_mach outside (0, 1]
};

/// Warning bits in AirDataOutput::warnings.
enum AirDataWarning : uint32_t {
  kWarnNone = 0,
  kWarnAirspeedBelowMinimum = 1u << 0,  // qc below min_qc_Pa: airspeeds are 0 and marked invalid
  kWarnNegativeDiffPressure = 1u << 1,  // qc < 0 (sensor noise or offset): treated as 0
  kWarnPositionErrorClamped = 1u << 2,  // IAS outside the position-error table: end value used
  kWarnHumidityUnknown = 1u << 3,       // no RH given: dry air assumed
};

/// Position-error correction table: CAS = IAS + delta_mps(IAS), linear interpolation.
template <typename T>
struct PositionErrorTable {
  static constexpr size_t kMaxPoints = 16;
  T ias_mps[kMaxPoints];    // strictly increasing, m/s
  T delta_mps[kMaxPoints];  // CAS - IAS at each point, m/s
  size_t count = 0;         // 0 = no correction
};

template <typename T>
struct AirDataParams {
  T min_qc_Pa = T(10);       // below this impact pressure (about 4 m/s CAS) airspeed is marked invalid, Pa
  T recovery_factor = T(1);  // total-temperature probe recovery factor r (1 = ideal stagnation probe)
  T max_mach = T(0.99);      // qc implying a higher Mach is rejected as kSupersonic
  const PositionErrorTable<T>* position_error = nullptr;  // optional IAS->CAS correction
};

template <typename T>
struct AirDataInput {
  T static_Pa;      // static pressure, Pa
  T diff_Pa;        // pitot - static differential pressure (impact pressure qc), Pa, zero-offset corrected
  T temperature_K;  // probe temperature, K: static (OAT) or total (TAT) per temperature_is_total
  bool temperature_is_total = false;
  bool has_rh = false;
  T rh_pct = T(0);       // relative humidity w.r.t. water, %, used when has_rh
  T qnh_Pa = T(101325);  // altimeter setting, Pa
};

template <typename T>
struct AirDataOutput {
  T pressure_alt_m;      // standard-atmosphere geopotential height of static_Pa, m
  T baro_alt_m;          // altitude for the QNH setting, m
  T density_alt_m;       // density altitude from the (humid if RH known) density, m
  T density_alt_dry_m;   // density altitude from the dry-air density p/(R T), m
  T ias_mps;             // indicated airspeed (before position-error correction), m/s
  T cas_mps;             // calibrated airspeed, m/s
  T eas_mps;             // equivalent airspeed, m/s
  T tas_mps;             // true airspeed, m/s
  T mach;                // Mach number
  T rho_kgpm3;           // air density (humid if RH known), kg/m^3
  T oat_K;               // outside (static) air temperature, K
  T vapour_pressure_Pa;  // water-vapour partial pressure (0 if RH unknown), Pa
  T virtual_temp_K;      // virtual temperature, K
  bool airspeed_valid;   // false below min_qc_Pa
  uint32_t warnings;     // AirDataWarning bits
};

/// Mach number from impact pressure and static pressure (subsonic). qc is clamped at 0; p must be > 0.
template <typename T>
T MachFromQc(T qc_Pa, T static_Pa);

/// Impact pressure for Mach `mach` at static pressure `static_Pa` (subsonic inverse of MachFromQc).
template <typename T>
T QcFromMach_Pa(T mach, T static_Pa);

/// Calibrated airspeed (m/s) from impact pressure (Pa): MachFromQc at p0, times a0. qc clamped at 0.
template <typename T>
T CasFromQc_mps(T qc_Pa);

/// Impact pressure (Pa) for calibrated airspeed `cas_mps` (inverse of CasFromQc_mps).
template <typename T>
T QcFromCas_Pa(T cas_mps);

/// Static (outside) air temperature from total temperature `tat_K` at Mach `mach` with recovery factor `r`.
template <typename T>
T OatFromTat_K(T tat_K, T mach, T recovery_factor);

/// Position-error correction: CAS for `ias_mps` by `table` (nullptr or empty: CAS = IAS). Sets *clamped when
/// IAS is outside the table. Precondition: ValidatePositionErrorTable(table) succeeded.
template <typename T>
T ApplyPositionError_mps(const PositionErrorTable<T>* table, T ias_mps, bool* clamped);

/// true if the table is usable (count <= kMaxPoints, finite, strictly increasing IAS).
template <typename T>
bool ValidatePositionErrorTable(const PositionErrorTable<T>& table);

/// One full air-data update. Errors (outputs untouched on error): every AirDataError above. Negative qc never
/// gives NaN: it is clamped to 0 with kWarnNegativeDiffPressure; qc < min_qc_Pa gives airspeed_valid = false
/// and zero airspeeds (Mach 0), with altitudes, density and OAT still valid.
template <typename T>
Result<AirDataOutput<T>, AirDataError> ComputeAirData(const AirDataInput<T>& in,
                                                      const AirDataParams<T>& params);

/// Short English text for an error (for consoles and the host tool).
const char* AirDataErrorMessage(AirDataError e);

}  // namespace tn::math::air
