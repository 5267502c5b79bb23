// The input of the array benches (bench_decoder.cpp, bench_array_filter.cpp): the 100 mm cube of four
// accelerometers in a 360 deg/s spin about body z with some angular acceleration, the readings precomputed
// by the forward model (math/accel_array.hpp) so that no measured call pays for them.
#pragma once

#include <array>

#include "math/accel_array.hpp"

namespace tn::bench {

struct ArraySpin {
  using Vec3f = Eigen::Vector3f;
  std::array<Vec3f, 4> r_m = math::CubeArrayPositions<float>(0.1f);  ///< positions, body frame [m]
  Vec3f omega_radps{0.3f, -0.4f, 6.28f};                             ///< body rate [rad/s]
  std::array<Vec3f, 4> f_mps2 = math::AccelArrayForward<float, 4>(   ///< readings [m/s^2]
      r_m, Vec3f(0.1f, -0.2f, -9.8f), Vec3f(0.5f, -1.0f, 2.0f), omega_radps);
};

}  // namespace tn::bench
