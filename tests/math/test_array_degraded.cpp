// Degraded array decode (math/array_degraded.hpp) against the rigid-body forward model
// f_i = a + alpha x r_i + w x (w x r_i) at the tetrahedral positions of a 100 mm cube: every choice of the
// left-out sensor recovers a and alpha to rounding, and a collinear remainder is reported singular.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "math/accel_array.hpp"
#include "math/array_degraded.hpp"

namespace {

using V = Eigen::Vector3d;

TEST(ArrayDegraded, RecoversSpecificForceAndAlphaWithoutAnyOneSensor) {
  const auto pos = tn::math::CubeArrayPositions<double>(0.1);
  Eigen::Matrix<double, 3, 4> r;
  V c = V::Zero();
  for (int i = 0; i < 4; ++i) c += pos[static_cast<std::size_t>(i)] / 4.0;
  for (int i = 0; i < 4; ++i) r.col(i) = pos[static_cast<std::size_t>(i)] - c;
  const V a(1.5, -0.7, -9.81), alpha(3.0, -8.0, 12.0), w(0.8, -1.9, 2.7);
  std::array<V, 4> f;
  for (int i = 0; i < 4; ++i) {
    const V ri = r.col(i);
    f[static_cast<std::size_t>(i)] = a + alpha.cross(ri) + w.cross(w.cross(ri));
  }
  for (int skip = 0; skip < 4; ++skip) {
    std::array<V, 4> g = f;
    g[static_cast<std::size_t>(skip)] = V::Constant(std::nan(""));  // the bad sensor's reading is not used
    const auto out = tn::math::DecodeArrayWithout<double, 4>(r, g, skip, w);
    ASSERT_TRUE(out.ok()) << skip;
    EXPECT_LT((out->a_c_mps2 - a).norm(), 1e-9) << skip;
    EXPECT_LT((out->alpha_radps2 - alpha).norm(), 1e-6) << skip;
  }
}

TEST(ArrayDegraded, CollinearOrBadInputIsAnError) {
  Eigen::Matrix<double, 3, 4> r;
  r.col(0) = V(0, 0, 0);
  r.col(1) = V(0.1, 0, 0);
  r.col(2) = V(0.2, 0, 0);
  r.col(3) = V(0, 0.1, 0);
  const std::array<V, 4> f = {V(0, 0, -9.8), V(0, 0, -9.8), V(0, 0, -9.8), V(0, 0, -9.8)};
  const auto decode = [&](int skip, const V& w) {
    return tn::math::DecodeArrayWithout<double, 4>(r, f, skip, w);
  };
  EXPECT_EQ(decode(3, V::Zero()).error(), tn::math::DegradedArrayError::kSingular);
  EXPECT_TRUE(decode(0, V::Zero()).ok());
  EXPECT_EQ(decode(4, V::Zero()).error(), tn::math::DegradedArrayError::kBadIndex);
  EXPECT_EQ(decode(0, V::Constant(std::nan(""))).error(), tn::math::DegradedArrayError::kNonFinite);
}

}  // namespace
