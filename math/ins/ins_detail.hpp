// Small helpers shared by the estimator's implementation files (math/ins/*_impl.hpp, output_predictor.hpp).
// Internal: not part of the contract in ins_filter.hpp.
#pragma once

#include <cmath>
#include <cstdint>

#include "math/geodesy.hpp"
#include "math/numeric.hpp"
#include "math/rotation.hpp"
#include "math/units.hpp"

namespace tn::math::ins::detail {

template <typename T>
T Seconds(uint64_t later_us, uint64_t earlier_us) {
  const int64_t d = static_cast<int64_t>(later_us - earlier_us);
  return static_cast<T>(static_cast<double>(d) * 1e-6);
}

// The output history keeps latitude and longitude as a float pair value = hi - lo (the compensated sum of
// math/strapdown): its correction over the buffered states is then four float operations per angle instead
// of software double arithmetic on the M4F. In double, lo stays (nearly) zero.
template <typename T>
void SplitCompensated(double v, T* hi, T* lo) {
  *hi = static_cast<T>(v);
  *lo = static_cast<T>(static_cast<double>(*hi) - v);
}

template <typename T>
void AddCompensated(T* hi, T* lo, T delta) {
  const T y = delta - *lo;
  const T t = *hi + y;
  *lo = (t - *hi) - y;
  *hi = t;
}

// NED difference from point a to point b (north, east, down metres). Small differences only (fixes against
// the estimate): flat-Earth with the radii at a. The angle differences are formed in double (a float latitude
// quantises to 0.5 m); the radii and cos(lat) in T: their relative rounding in float (6e-8) is micrometres on
// the metres these differences are, and on the M4F a double sin/cos/sqrt is software (thousands of
// instructions each). In double this is the same computation as ever.
template <typename T>
Vec3<T> NedDelta(double lat_a, double lon_a, T h_a, double lat_b, double lon_b, T h_b) {
  const T lat = static_cast<T>(lat_a);
  const T sl = std::sin(lat);
  const T rm = MeridianRadiusFromSin_m<T>(sl) + h_a;
  const T rn = PrimeVerticalRadiusFromSin_m<T>(sl) + h_a;
  double dlon = lon_b - lon_a;
  if (dlon > kPi) {
    dlon -= 2 * kPi;
  } else if (dlon < -kPi) {
    dlon += 2 * kPi;
  }
  return Vec3<T>(static_cast<T>(lat_b - lat_a) * rm, static_cast<T>(dlon) * (rn * std::cos(lat)),
                 -(h_b - h_a));
}

// Used only by InsFilter's implementation files (each instantiation in one translation unit): internal
// linkage, as they had beside the filter's code, so that the compiler inlines them the same way (the unit's
// image depends on it). Unused templates generate nothing in the files that include this header.
namespace {

// Driving-noise PSD of a first-order Gauss-Markov bias with steady-state std sigma and correlation time tau:
// q = 2 sigma^2 / tau. tau <= 0 selects a random walk of sigma per sqrt(hour).
template <typename T>
T BiasPsd(T sigma, T tau) {
  return tau > T(0) ? T(2) * sigma * sigma / tau : sigma * sigma / T(3600);
}

}  // namespace

}  // namespace tn::math::ins::detail
