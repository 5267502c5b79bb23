// Geomagnetic main-field models: the World Magnetic Model 2025 (NOAA/NCEI + BGS, epoch 2025.0, valid
// 2025.0-2030.0, degree 12) and the International Geomagnetic Reference Field, 14th generation (IAGA,
// 1900-2030, degree 13). Spherical-harmonic synthesis as in "The US/UK World Magnetic Model for 2025-2030:
// Technical Report" (NOAA NCEI, 2024), section 1.2, equations 7-19.
//
// Frames and units: geodetic WGS84 latitude/longitude (rad) and height above the ellipsoid (m) in; field in
// the local geodetic north-east-down frame (X north, Y east, Z down) in nanotesla out; rates per year.
//
// Target use: `EvaluateWmm2025<float>(...)` runs without heap, with a stack of a
// few hundred bytes (no arrays proportional to the number of coefficients: the Legendre functions are
// produced column by column) and reads its coefficients from a const table in flash (90 rows x 4 floats =
// 1440 bytes). The IGRF table (195 rows x 27 epochs, doubles, 43 KB) is meant for host tools; it is linked
// only if EvaluateIgrf14() or EvaluateMagneticModel() is called.
#pragma once

#include <cstdint>

#include "math/result.hpp"
#include "math/units.hpp"

namespace tn::math {

enum class MagneticModelId : uint8_t {
  kWmm2025,  ///< World Magnetic Model 2025, degree 12, valid 2025.0-2030.0.
  kIgrf14,   ///< IGRF-14, degree 13 (10 before 2000), 1900.0-2030.0 (2025-2030 is the predictive part).
};

enum class MagneticError : uint8_t {
  kNonFiniteInput,       ///< latitude, longitude, height or date is NaN or infinite.
  kLatitudeOutOfRange,   ///< |latitude| > 90 degrees.
  kLongitudeOutOfRange,  ///< |longitude| > 360 degrees.
  kHeightOutOfRange,  ///< height outside kMinHeightHard_m..kMaxHeightHard_m (the model means nothing there).
  kDateOutOfRange,    ///< decimal year outside kMinYearHard..kMaxYearHard.
  kUnknownModel,      ///< MagneticModelId value not in the enum.
};

/// Warning bits in MagneticElements::warnings. The field is still computed when any of them is set.
namespace magnetic_warning {
inline constexpr uint32_t kDateOutsideValidity = 1u << 0;    ///< outside the model's validity interval.
inline constexpr uint32_t kHeightOutsideValidity = 1u << 1;  ///< outside -1 km .. 850 km (WMM report 1.1).
/// H below 6000 nT: WMM "caution zone" around the magnetic dip poles, compass heading degraded (report 3.2).
inline constexpr uint32_t kHorizontalFieldWeak = 1u << 2;
/// H below 2000 nT: WMM "blackout zone", a magnetic compass is unreliable (report 3.2).
inline constexpr uint32_t kHorizontalFieldBlackout = 1u << 3;
}  // namespace magnetic_warning

/// Validity limits (warnings) and hard limits (errors).
inline constexpr double kWmmValidFromYear = 2025.0;
inline constexpr double kWmmValidToYear = 2030.0;
inline constexpr double kIgrfValidFromYear = 1900.0;
inline constexpr double kIgrfValidToYear = 2030.0;
inline constexpr double kMinHeightValid_m = -1000.0;
inline constexpr double kMaxHeightValid_m = 850000.0;
inline constexpr double kMinHeightHard_m = -1000000.0;  // 1000 km below the ellipsoid
inline constexpr double kMaxHeightHard_m = 40000000.0;  // beyond geostationary orbit
inline constexpr double kMinYearHard = 1900.0;
inline constexpr double kMaxYearHard = 2100.0;
/// Grid variation is defined poleward of 55 degrees (polar stereographic grid, WMM report 1.2 eq. 19 and the
/// NOAA Geomagnetism library's MAG_PS_MAX_LAT_DEGREE).
inline constexpr double kGridVariationMinLat_rad = 55.0 * kPi / 180.0;
/// WMM report section 3.2: blackout and caution zones of the horizontal intensity.
inline constexpr double kBlackoutH_nt = 2000.0;
inline constexpr double kCautionH_nt = 6000.0;

/// The seven field elements, the grid variation and their secular variation at one point and date.
template <typename T>
struct MagneticElements {
  T x_nt{};      ///< north component, geodetic NED (nT)
  T y_nt{};      ///< east component (nT)
  T z_nt{};      ///< down component (nT)
  T h_nt{};      ///< horizontal intensity sqrt(X^2+Y^2) (nT)
  T f_nt{};      ///< total intensity (nT)
  T incl_rad{};  ///< inclination (dip) I = atan2(Z, H), positive down (rad)
  T decl_rad{};  ///< declination D = atan2(Y, X), positive east of true north, (-pi, pi] (rad)
  /// Grid variation: D - lon north of +55 deg, D + lon south of -55 deg, wrapped to (-pi, pi] (rad). At the
  /// geographic poles D itself depends on the longitude given (the meridian that defines "north"); GV does
  /// not.
  T gv_rad{};
  bool gv_defined{false};  ///< |lat| >= 55 deg; elsewhere gv_rad is 0 and meaningless.
  T x_dot_ntpy{};          ///< dX/dt (nT/yr)
  T y_dot_ntpy{};          ///< dY/dt (nT/yr)
  T z_dot_ntpy{};          ///< dZ/dt (nT/yr)
  T h_dot_ntpy{};          ///< dH/dt (nT/yr)
  T f_dot_ntpy{};          ///< dF/dt (nT/yr)
  T incl_dot_radpy{};      ///< dI/dt (rad/yr)
  T decl_dot_radpy{};      ///< dD/dt (rad/yr); 0 where H = 0
  uint32_t warnings{0};    ///< magnetic_warning bits
};

/// Evaluates a model at geodetic WGS84 `lat_rad`, `lon_rad`, height `height_m` above the ellipsoid and
/// `decimal_year` (e.g. 2025.5 = 2 July 2025; see DecimalYear()).
/// T = double on the host, float on the board (within 5 nT / 0.02 deg of double).
/// Errors: kNonFiniteInput, kLatitudeOutOfRange (|lat| > pi/2 plus float rounding), kLongitudeOutOfRange
/// (|lon| > 2 pi), kHeightOutOfRange, kDateOutOfRange, kUnknownModel. Warnings (result still valid): see
/// magnetic_warning.
template <typename T>
[[nodiscard]] Result<MagneticElements<T>, MagneticError> EvaluateMagneticModel(MagneticModelId model,
                                                                               T lat_rad, T lon_rad,
                                                                               T height_m, T decimal_year);

/// WMM2025 only: the entry point for the board. EvaluateMagneticModel() also references the 43 KB IGRF table,
/// so calling it on the target links that table into flash; EvaluateWmm2025() links only the 1.4 KB WMM
/// table.
template <typename T>
[[nodiscard]] Result<MagneticElements<T>, MagneticError> EvaluateWmm2025(T lat_rad, T lon_rad, T height_m,
                                                                         T decimal_year);

/// IGRF-14 only (host tools, old recordings). Same contract as EvaluateMagneticModel().
template <typename T>
[[nodiscard]] Result<MagneticElements<T>, MagneticError> EvaluateIgrf14(T lat_rad, T lon_rad, T height_m,
                                                                        T decimal_year);

/// Total field strength F (nT) at geodetic latitude/longitude in degrees, height above the WGS84 ellipsoid in
/// km and decimal year: the reference field for magnetometer calibration (the user gives only the position).
/// Same errors as EvaluateMagneticModel; warnings are dropped (call EvaluateMagneticModel to see them).
[[nodiscard]] Result<double, MagneticError> MagneticFieldStrength_nT(
    double lat_deg, double lon_deg, double alt_km, double decimal_year,
    MagneticModelId model = MagneticModelId::kWmm2025);

enum class DateError : uint8_t { kInvalidDate };

/// Decimal year of a Gregorian calendar date at 00:00 UTC, as NOAA's software counts it:
/// year + (day_of_year - 1) / days_in_year (365 or 366). Errors: kInvalidDate (month or day out of range,
/// year outside 1..9999).
[[nodiscard]] Result<double, DateError> DecimalYear(int year, int month, int day);

/// Model degree (12 for WMM2025, 13 for IGRF-14) and validity interval, for tools and documentation.
struct MagneticModelInfo {
  const char* name;
  int degree;
  double valid_from_year;
  double valid_to_year;
};
[[nodiscard]] MagneticModelInfo GetMagneticModelInfo(MagneticModelId model);

/// Keeps the WMM2025 field for the current position so the 1 Hz navigation loop calls the model only when the
/// unit has moved (or the result is old). Time and position arrive as arguments (no clock here).
template <typename T>
class MagneticFieldCache {
 public:
  struct Params {
    T min_interval_s = T(1);  ///< never re-evaluate more often than this (s): the 1 Hz budget
    T min_move_m = T(200);    ///< re-evaluate after moving this far (m); the field changes < 1 nT per 200 m
                              ///< away from anomalies, and D by < 0.01 deg except within ~100 km of the poles
    T max_age_s = T(60);      ///< re-evaluate at least this often even when still (s), for the date
  };
  MagneticFieldCache() = default;
  explicit MagneticFieldCache(const Params& params) : params_(params) {}

  /// Returns the cached elements, re-evaluating EvaluateWmm2025() when due. `t_s` is a monotonic time (s).
  /// On an evaluation error the previous good value is kept and the error returned; the cache is unchanged.
  [[nodiscard]] Result<MagneticElements<T>, MagneticError> Update(T lat_rad, T lon_rad, T height_m,
                                                                  T decimal_year, T t_s);
  bool valid() const { return valid_; }
  uint32_t evaluations() const { return evaluations_; }  ///< how many times the model ran

 private:
  Params params_{};
  MagneticElements<T> elements_{};
  T lat_rad_{}, lon_rad_{}, height_m_{}, t_s_{};
  bool valid_ = false;
  uint32_t evaluations_ = 0;
};

/// The compiled coefficient tables, for checking them against the published files.
struct GaussCoefficient {
  double g_nt;        ///< g(n, m) at the epoch (nT)
  double h_nt;        ///< h(n, m) (nT)
  double g_dot_ntpy;  ///< secular variation of g (nT/yr); for IGRF the slope to the next epoch
  double h_dot_ntpy;  ///< secular variation of h (nT/yr)
};
/// WMM2025 coefficient of degree n (1..12) and order m (0..n). Returns false if out of range.
[[nodiscard]] bool Wmm2025Coefficient(int n, int m, GaussCoefficient* out);
/// IGRF-14 coefficient at epoch 1900 + 5 * epoch_index (0..26) (g_dot/h_dot: slope to the next epoch, 0 for
/// the last). Returns false if out of range.
[[nodiscard]] bool Igrf14Coefficient(int n, int m, int epoch_index, GaussCoefficient* out);

}  // namespace tn::math
