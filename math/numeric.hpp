// Small numeric helpers, once for the whole codebase (target, host tools and tests): finiteness checks and
// the one angle-wrapping convention. Constants and unit conversions are in math/units.hpp.
//
// The helpers are always inlined: they are a few instructions, and no out-of-line copy can then be shared
// between objects built at different optimisation levels (toolchain/check_size_optimized.py).
//
// Angle convention (docs/conventions.md "Angles"): an angle difference or heading wrapped to one turn lies in
// (-pi, pi]: -pi itself is written +pi, so a heading due south is +180 deg everywhere.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <type_traits>

#include "math/units.hpp"

namespace tn::math {

/// True when every argument is finite (neither NaN nor infinite); any mix of arithmetic types (integers are
/// always finite).
template <typename... T, typename = std::enable_if_t<(std::is_arithmetic_v<T> && ...)>>
[[gnu::always_inline]] constexpr bool AllFinite(T... v) {
  return (std::isfinite(static_cast<double>(v)) && ...);
}

/// True when every coefficient of a fixed-size Eigen vector or matrix is finite.
template <typename Derived>
[[gnu::always_inline]] inline bool AllFinite(const Eigen::MatrixBase<Derived>& m) {
  for (Eigen::Index i = 0; i < m.size(); ++i) {
    if (!std::isfinite(m(i))) return false;
  }
  return true;
}

/// True when the first n entries of a plain array are finite.
template <typename T>
[[gnu::always_inline]] inline bool AllFiniteN(const T* v, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

/// `a` wrapped to (-pi, pi] in the caller's precision (one exact std::remainder, so any finite input works in
/// bounded time). NaN and infinities come back unchanged as NaN.
template <typename T>
[[gnu::always_inline]] inline T WrapPi(T a) {
  const T two_pi = static_cast<T>(kTwoPi);
  T r = std::remainder(a, two_pi);
  if (r <= -static_cast<T>(kPi)) r += two_pi;
  return r;
}

/// `a_deg` wrapped to (-180, 180] degrees (the same rule as WrapPi, for angles kept in degrees: host tools'
/// differences of headings and longitudes). NaN comes back as NaN.
template <typename T>
[[gnu::always_inline]] inline T Wrap180Deg(T a_deg) {
  T r = std::remainder(a_deg, static_cast<T>(360));
  if (r <= static_cast<T>(-180)) r += static_cast<T>(360);
  return r;
}

/// `a_deg` wrapped to [0, 360) degrees (compass headings and tracks as NMEA and MAVLink print them).
template <typename T>
[[gnu::always_inline]] inline T Wrap360Deg(T a_deg) {
  T h = std::fmod(a_deg, static_cast<T>(360));
  if (h < static_cast<T>(0)) h += static_cast<T>(360);
  if (h >= static_cast<T>(360)) h -= static_cast<T>(360);  // a tiny negative h rounds up to 360 above
  return h;
}

}  // namespace tn::math
