// Spherical-harmonic synthesis of the geomagnetic main field (WMM2025 technical report, section 1.2).
#include "math/magnetic_model.hpp"

#include <cmath>

#include "math/numeric.hpp"
#include "math/units.hpp"
#include "math/wgs84.hpp"

namespace tn::math {
namespace {

constexpr int kMaxDegree = 13;
// Geomagnetic reference radius a = 6371.2 km (WMM report eq. 4; IGRF uses the same).
constexpr double kReferenceRadius_km = 6371.2;

// --- Coefficient tables (generated at build time from math/data/*.COF/*.SHC)
// --------------------------------
template <typename T>
struct WmmRow {
  T g, h, gd, hd;
};
#define TN_WMM_ROW(n, m, g, h, gd, hd) {T(g), T(h), T(gd), T(hd)},
template <typename T>
constexpr WmmRow<T> kWmm2025[] = {
#include "wmm2025_coefficients.inc"
};
#undef TN_WMM_ROW
constexpr double kWmmEpoch = 2025.0;
constexpr int kWmmDegree = 12;
static_assert(sizeof(kWmm2025<float>) / sizeof(kWmm2025<float>[0]) == 90, "WMM2025 has 90 rows (n = 1..12)");

constexpr int kIgrfEpochs = 27;  // 1900, 1905, ..., 2030
constexpr double kIgrfFirstEpoch = 1900.0;
constexpr double kIgrfEpochStep = 5.0;
struct IgrfRow {
  int8_t n, m, kind;  // kind 0 = g, 1 = h
  double v[kIgrfEpochs];
};
#define TN_IGRF_ROW(n, m, kind, ...) {n, m, kind, {__VA_ARGS__}},
constexpr IgrfRow kIgrf14[] = {
#include "igrf14_coefficients.inc"
};
#undef TN_IGRF_ROW
static_assert(sizeof(kIgrf14) / sizeof(kIgrf14[0]) == 195, "IGRF-14 has 195 rows (n = 1..13)");

// Row of g(n, m) in file order n = 1.., m = 0..n.
constexpr int WmmIndex(int n, int m) { return n * (n + 1) / 2 + m - 1; }
// SHC order: for each n, g(n,0), then g(n,m), h(n,m) for m = 1..n.
constexpr int IgrfGIndex(int n, int m) { return n * n - 1 + (m == 0 ? 0 : 2 * m - 1); }
constexpr int IgrfHIndex(int n, int m) { return n * n - 1 + 2 * m; }

// --- Schmidt semi-normalised Legendre recursion coefficients (compile time) -------------------------------
// For n > m:  P(n,m) = a(n,m) t P(n-1,m) - b(n,m) P(n-2,m),  a = (2n-1)/sqrt(n^2-m^2),
//             b = sqrt((n-1)^2-m^2)/sqrt(n^2-m^2);   sectorial P(m,m) = s(m) u P(m-1,m-1), s(1) = 1,
//             s(m) = sqrt((2m-1)/(2m)); t = sin(geocentric lat), u = cos(geocentric lat). (Langel 1987,
// "The main field", eq. 27-28, in Schmidt normalisation.)
constexpr double ConstSqrt(double x) {
  if (x <= 0.0) return 0.0;
  double r = x > 1.0 ? x : 1.0;
  for (int i = 0; i < 60; ++i) r = 0.5 * (r + x / r);
  return r;
}
struct RecursionTable {
  double a[kMaxDegree + 1][kMaxDegree + 1];
  double b[kMaxDegree + 1][kMaxDegree + 1];
  double s[kMaxDegree + 1];
};
constexpr RecursionTable MakeRecursionTable() {
  RecursionTable r{};
  for (int m = 0; m <= kMaxDegree; ++m) {
    r.s[m] = m <= 1 ? 1.0 : ConstSqrt(double(2 * m - 1) / double(2 * m));
    for (int n = m + 1; n <= kMaxDegree; ++n) {
      const double d = ConstSqrt(double(n * n - m * m));
      r.a[n][m] = double(2 * n - 1) / d;
      r.b[n][m] = ConstSqrt(double((n - 1) * (n - 1) - m * m)) / d;
    }
  }
  return r;
}
template <typename T>
struct Recursion {
  T a[kMaxDegree + 1][kMaxDegree + 1];
  T b[kMaxDegree + 1][kMaxDegree + 1];
  T s[kMaxDegree + 1];
};
template <typename T>
constexpr Recursion<T> CastRecursion(const RecursionTable& d) {
  Recursion<T> r{};
  for (int i = 0; i <= kMaxDegree; ++i) {
    r.s[i] = T(d.s[i]);
    for (int j = 0; j <= kMaxDegree; ++j) {
      r.a[i][j] = T(d.a[i][j]);
      r.b[i][j] = T(d.b[i][j]);
    }
  }
  return r;
}
template <typename T>
constexpr Recursion<T> kRecursion = CastRecursion<T>(MakeRecursionTable());

// --- Coefficient sources: give g, h, gdot, hdot at the evaluation date ------------------------------------
template <typename T>
struct WmmSource {
  T dt_yr;  // t - epoch
  void Get(int n, int m, T* g, T* h, T* gd, T* hd) const {
    const WmmRow<T>& row = kWmm2025<T>[WmmIndex(n, m)];
    *gd = row.gd;
    *hd = row.hd;
    *g = row.g + dt_yr * row.gd;
    *h = row.h + dt_yr * row.hd;
  }
};

template <typename T>
struct IgrfSource {
  int i;        // lower epoch index 0..25
  double frac;  // years past epoch i (may be < 0 or > 5 when extrapolating)
  void Get(int n, int m, T* g, T* h, T* gd, T* hd) const {
    const double* vg = kIgrf14[IgrfGIndex(n, m)].v;
    const double sg = (vg[i + 1] - vg[i]) / kIgrfEpochStep;
    *g = T(vg[i] + frac * sg);
    *gd = T(sg);
    if (m == 0) {
      *h = T(0);
      *hd = T(0);
      return;
    }
    const double* vh = kIgrf14[IgrfHIndex(n, m)].v;
    const double sh = (vh[i + 1] - vh[i]) / kIgrfEpochStep;
    *h = T(vh[i] + frac * sh);
    *hd = T(sh);
  }
};

// Field and secular variation in geodetic NED from a coefficient source.
template <typename T, typename Source>
MagneticElements<T> Synthesize(const Source& src, int nmax, T lat_rad, T lon_rad, T height_m) {
  const Recursion<T>& rec = kRecursion<T>;
  // Geodetic -> geocentric spherical (WMM report eq. 7-8), in km to keep float magnitudes moderate.
  const T sin_lat = std::sin(lat_rad);
  T cos_lat = std::cos(lat_rad);
  if (cos_lat < T(0)) cos_lat = T(0);  // float(pi/2) is a hair beyond the pole
  const T a_km = T(wgs84::kSemiMajorAxis_m / 1000.0);
  const T e2 = T(wgs84::kEccentricitySquared);
  const T h_km = height_m / T(1000);
  const T rc_km = a_km / std::sqrt(T(1) - e2 * sin_lat * sin_lat);
  const T p_km = (rc_km + h_km) * cos_lat;
  const T z_km = (rc_km * (T(1) - e2) + h_km) * sin_lat;
  const T r_km = std::sqrt(p_km * p_km + z_km * z_km);
  const T t = z_km / r_km;  // sin(geocentric latitude)
  const T u = p_km / r_km;  // cos(geocentric latitude) >= 0, zero at the poles

  // (a/r)^(n+2), n = 0..nmax
  T ratio_pow[kMaxDegree + 1];
  const T ar = T(kReferenceRadius_km) / r_km;
  ratio_pow[0] = ar * ar;
  for (int n = 1; n <= nmax; ++n) ratio_pow[n] = ratio_pow[n - 1] * ar;

  const T cos_lon = std::cos(lon_rad);
  const T sin_lon = std::sin(lon_rad);
  T cos_m = T(1);
  T sin_m = T(0);

  // Geocentric north/east/down sums of the field (X', Y', Z') and of the secular variation.
  T bx = T(0), by = T(0), bz = T(0), sx = T(0), sy = T(0), sz = T(0);
  // Sectorial terms carried from m-1 to m: P(m,m), dP(m,m)/dtheta, and R(m,m) = P(m,m)/u (m >= 1).
  T p_mm = T(1), dp_mm = T(0), r_mm = T(1);
  for (int m = 0; m <= nmax; ++m) {
    if (m > 0) {
      const T c = cos_m * cos_lon - sin_m * sin_lon;
      sin_m = sin_m * cos_lon + cos_m * sin_lon;
      cos_m = c;
      const T s = rec.s[m];
      if (m == 1) {
        p_mm = u;
        dp_mm = t;
        r_mm = T(1);
      } else {
        const T p_prev = p_mm;
        p_mm = s * u * p_prev;
        dp_mm = s * (t * p_prev + u * dp_mm);
        r_mm = s * u * r_mm;
      }
    }
    // Column recursion in n for this m. P(n-1), P(n-2) and the same for dP and R.
    T p1 = p_mm, p2 = T(0), d1 = dp_mm, d2 = T(0), r1 = r_mm, r2 = T(0);
    for (int n = m; n <= nmax; ++n) {
      T p = p_mm, dp = dp_mm, rr = r_mm;
      if (n > m) {
        const T a = rec.a[n][m];
        const T b = rec.b[n][m];
        p = a * t * p1 - b * p2;
        dp = a * (t * d1 - u * p1) - b * d2;
        rr = a * t * r1 - b * r2;
        p2 = p1;
        p1 = p;
        d2 = d1;
        d1 = dp;
        r2 = r1;
        r1 = rr;
      }
      if (n == 0) continue;  // no monopole
      T g, h, gd, hd;
      src.Get(n, m, &g, &h, &gd, &hd);
      const T k = ratio_pow[n];
      const T kn1 = k * T(n + 1);
      const T mm = T(m);
      const T cos_part = g * cos_m + h * sin_m;
      const T cos_part_sv = gd * cos_m + hd * sin_m;
      // X' = -sum k A dP/dphi = +sum k A dP/dtheta; Y' = sum k m B P/cos(phi); Z' = -sum (n+1) k A P.
      bx += k * cos_part * dp;
      sx += k * cos_part_sv * dp;
      if (m > 0) {
        by += k * mm * (g * sin_m - h * cos_m) * rr;
        sy += k * mm * (gd * sin_m - hd * cos_m) * rr;
      }
      bz -= kn1 * cos_part * p;
      sz -= kn1 * cos_part_sv * p;
    }
  }

  // Rotate from geocentric to geodetic NED by psi = geocentric lat - geodetic lat (report eq. 17).
  const T cos_psi = u * cos_lat + t * sin_lat;
  const T sin_psi = t * cos_lat - u * sin_lat;
  MagneticElements<T> e;
  e.x_nt = bx * cos_psi - bz * sin_psi;
  e.y_nt = by;
  e.z_nt = bx * sin_psi + bz * cos_psi;
  e.x_dot_ntpy = sx * cos_psi - sz * sin_psi;
  e.y_dot_ntpy = sy;
  e.z_dot_ntpy = sx * sin_psi + sz * cos_psi;

  // Derived elements and their rates (report eq. 19 and table 1).
  e.h_nt = std::sqrt(e.x_nt * e.x_nt + e.y_nt * e.y_nt);
  e.f_nt = std::sqrt(e.h_nt * e.h_nt + e.z_nt * e.z_nt);
  e.decl_rad = std::atan2(e.y_nt, e.x_nt);
  e.incl_rad = std::atan2(e.z_nt, e.h_nt);
  const T h2 = e.h_nt * e.h_nt;
  const T f2 = e.f_nt * e.f_nt;
  if (e.h_nt > T(0)) {
    e.h_dot_ntpy = (e.x_nt * e.x_dot_ntpy + e.y_nt * e.y_dot_ntpy) / e.h_nt;
    e.decl_dot_radpy = (e.x_nt * e.y_dot_ntpy - e.y_nt * e.x_dot_ntpy) / h2;
  }
  if (e.f_nt > T(0)) {
    e.f_dot_ntpy = (e.x_nt * e.x_dot_ntpy + e.y_nt * e.y_dot_ntpy + e.z_nt * e.z_dot_ntpy) / e.f_nt;
    e.incl_dot_radpy = (e.h_nt * e.z_dot_ntpy - e.z_nt * e.h_dot_ntpy) / f2;
  }
  const T gv_lat = T(kGridVariationMinLat_rad);
  if (lat_rad >= gv_lat) {
    e.gv_defined = true;
    e.gv_rad = WrapPi(e.decl_rad - lon_rad);
  } else if (lat_rad <= -gv_lat) {
    e.gv_defined = true;
    e.gv_rad = WrapPi(e.decl_rad + lon_rad);
  }
  if (e.h_nt < T(kBlackoutH_nt)) {
    e.warnings |= magnetic_warning::kHorizontalFieldBlackout | magnetic_warning::kHorizontalFieldWeak;
  } else if (e.h_nt < T(kCautionH_nt)) {
    e.warnings |= magnetic_warning::kHorizontalFieldWeak;
  }
  return e;
}

}  // namespace

namespace {

// Shared argument checks; on success clamps lat_rad to [-pi/2, pi/2] (float(pi/2) is a hair beyond).
template <typename T>
bool CheckInputs(T* lat_rad, T lon_rad, T height_m, T decimal_year, MagneticError* err) {
  if (!std::isfinite(*lat_rad) || !std::isfinite(lon_rad) || !std::isfinite(height_m) ||
      !std::isfinite(decimal_year)) {
    *err = MagneticError::kNonFiniteInput;
  } else if (std::fabs(*lat_rad) > T(kPi / 2.0 * (1.0 + 1e-6))) {
    *err = MagneticError::kLatitudeOutOfRange;
  } else if (std::fabs(lon_rad) > T(2.0 * kPi * (1.0 + 1e-6))) {
    *err = MagneticError::kLongitudeOutOfRange;
  } else if (height_m < T(kMinHeightHard_m) || height_m > T(kMaxHeightHard_m)) {
    *err = MagneticError::kHeightOutOfRange;
  } else if (decimal_year < T(kMinYearHard) || decimal_year > T(kMaxYearHard)) {
    *err = MagneticError::kDateOutOfRange;
  } else {
    if (*lat_rad > T(kPi / 2.0)) *lat_rad = T(kPi / 2.0);
    if (*lat_rad < -T(kPi / 2.0)) *lat_rad = -T(kPi / 2.0);
    return true;
  }
  return false;
}

template <typename T>
void AddValidityWarnings(MagneticElements<T>* e, T height_m, T decimal_year, double valid_from,
                         double valid_to) {
  if (double(decimal_year) < valid_from || double(decimal_year) > valid_to) {
    e->warnings |= magnetic_warning::kDateOutsideValidity;
  }
  if (height_m < T(kMinHeightValid_m) || height_m > T(kMaxHeightValid_m)) {
    e->warnings |= magnetic_warning::kHeightOutsideValidity;
  }
}

}  // namespace

template <typename T>
Result<MagneticElements<T>, MagneticError> EvaluateWmm2025(T lat_rad, T lon_rad, T height_m, T decimal_year) {
  MagneticError err{};
  if (!CheckInputs(&lat_rad, lon_rad, height_m, decimal_year, &err)) return err;
  const WmmSource<T> src{decimal_year - T(kWmmEpoch)};
  MagneticElements<T> e = Synthesize<T>(src, kWmmDegree, lat_rad, lon_rad, height_m);
  AddValidityWarnings(&e, height_m, decimal_year, kWmmValidFromYear, kWmmValidToYear);
  return e;
}

template <typename T>
Result<MagneticElements<T>, MagneticError> EvaluateIgrf14(T lat_rad, T lon_rad, T height_m, T decimal_year) {
  MagneticError err{};
  if (!CheckInputs(&lat_rad, lon_rad, height_m, decimal_year, &err)) return err;
  const double years = double(decimal_year) - kIgrfFirstEpoch;
  int i = int(std::floor(years / kIgrfEpochStep));
  if (i < 0) i = 0;
  if (i > kIgrfEpochs - 2) i = kIgrfEpochs - 2;
  const IgrfSource<T> src{i, years - kIgrfEpochStep * double(i)};
  MagneticElements<T> e = Synthesize<T>(src, kMaxDegree, lat_rad, lon_rad, height_m);
  AddValidityWarnings(&e, height_m, decimal_year, kIgrfValidFromYear, kIgrfValidToYear);
  return e;
}

template <typename T>
Result<MagneticElements<T>, MagneticError> EvaluateMagneticModel(MagneticModelId model, T lat_rad, T lon_rad,
                                                                 T height_m, T decimal_year) {
  switch (model) {
    case MagneticModelId::kWmm2025:
      return EvaluateWmm2025<T>(lat_rad, lon_rad, height_m, decimal_year);
    case MagneticModelId::kIgrf14:
      return EvaluateIgrf14<T>(lat_rad, lon_rad, height_m, decimal_year);
  }
  return MagneticError::kUnknownModel;
}

#define TN_MAG_INSTANTIATE(T)                                                         \
  template Result<MagneticElements<T>, MagneticError> EvaluateWmm2025<T>(T, T, T, T); \
  template Result<MagneticElements<T>, MagneticError> EvaluateIgrf14<T>(T, T, T, T);  \
  template Result<MagneticElements<T>, MagneticError> EvaluateMagneticModel<T>(MagneticModelId, T, T, T, T);
TN_MAG_INSTANTIATE(float)
TN_MAG_INSTANTIATE(double)
#undef TN_MAG_INSTANTIATE

template <typename T>
Result<MagneticElements<T>, MagneticError> MagneticFieldCache<T>::Update(T lat_rad, T lon_rad, T height_m,
                                                                         T decimal_year, T t_s) {
  MagneticError err{};
  T lat_checked = lat_rad;
  if (!std::isfinite(t_s)) return MagneticError::kNonFiniteInput;
  if (!CheckInputs(&lat_checked, lon_rad, height_m, decimal_year, &err)) return err;
  if (valid_) {
    const T age_s = t_s - t_s_;
    // Small-distance approximation on a sphere of the Earth's mean radius: plenty for a 200 m threshold.
    const T r = T(wgs84::kMeanRadius_m);
    const T dn = (lat_rad - lat_rad_) * r;
    const T de = WrapPi(lon_rad - lon_rad_) * r * std::cos(lat_rad);
    const T du = height_m - height_m_;
    const T moved2 = dn * dn + de * de + du * du;
    const bool moved = moved2 > params_.min_move_m * params_.min_move_m;
    const bool due = age_s >= params_.max_age_s || (moved && age_s >= params_.min_interval_s) || age_s < T(0);
    if (!due) return elements_;
  }
  const auto r = EvaluateWmm2025<T>(lat_rad, lon_rad, height_m, decimal_year);
  if (!r.ok()) return r.error();
  ++evaluations_;
  elements_ = *r;
  lat_rad_ = lat_rad;
  lon_rad_ = lon_rad;
  height_m_ = height_m;
  t_s_ = t_s;
  valid_ = true;
  return elements_;
}

template class MagneticFieldCache<float>;
template class MagneticFieldCache<double>;

Result<double, MagneticError> MagneticFieldStrength_nT(double lat_deg, double lon_deg, double alt_km,
                                                       double decimal_year, MagneticModelId model) {
  const auto r = EvaluateMagneticModel<double>(model, lat_deg * kRadPerDeg, lon_deg * kRadPerDeg,
                                               alt_km * 1000.0, decimal_year);
  if (!r.ok()) return r.error();
  return r->f_nt;
}

Result<double, DateError> DecimalYear(int year, int month, int day) {
  if (year < 1 || year > 9999 || month < 1 || month > 12 || day < 1) return DateError::kInvalidDate;
  const bool leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
  static constexpr int kDays[12] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  const int month_days = kDays[month - 1] + (month == 2 && leap ? 1 : 0);
  if (day > month_days) return DateError::kInvalidDate;
  int day_of_year = day;
  for (int i = 0; i < month - 1; ++i) day_of_year += kDays[i] + (i == 1 && leap ? 1 : 0);
  return double(year) + double(day_of_year - 1) / (leap ? 366.0 : 365.0);
}

MagneticModelInfo GetMagneticModelInfo(MagneticModelId model) {
  if (model == MagneticModelId::kIgrf14) return {"IGRF-14", kMaxDegree, kIgrfValidFromYear, kIgrfValidToYear};
  return {"WMM-2025", kWmmDegree, kWmmValidFromYear, kWmmValidToYear};
}

bool Wmm2025Coefficient(int n, int m, GaussCoefficient* out) {
  if (out == nullptr || n < 1 || n > kWmmDegree || m < 0 || m > n) return false;
  const WmmRow<double>& row = kWmm2025<double>[WmmIndex(n, m)];
  *out = {row.g, row.h, row.gd, row.hd};
  return true;
}

bool Igrf14Coefficient(int n, int m, int epoch_index, GaussCoefficient* out) {
  if (out == nullptr || n < 1 || n > kMaxDegree || m < 0 || m > n || epoch_index < 0 ||
      epoch_index >= kIgrfEpochs) {
    return false;
  }
  const double* vg = kIgrf14[IgrfGIndex(n, m)].v;
  const double* vh = m == 0 ? nullptr : kIgrf14[IgrfHIndex(n, m)].v;
  const int j = epoch_index;
  const bool last = j == kIgrfEpochs - 1;
  out->g_nt = vg[j];
  out->h_nt = vh ? vh[j] : 0.0;
  out->g_dot_ntpy = last ? 0.0 : (vg[j + 1] - vg[j]) / kIgrfEpochStep;
  out->h_dot_ntpy = (last || !vh) ? 0.0 : (vh[j + 1] - vh[j]) / kIgrfEpochStep;
  return true;
}

}  // namespace tn::math
