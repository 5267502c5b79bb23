// The non-holonomic constraint: no lateral or vertical velocity in the body frame (wheeled vehicles).
// Part of InsFilter (contract: math/ins/ins_filter.hpp); instantiated in ins_filter_{float,double,scale}.cpp
// through ins_filter_impl.hpp.
#pragma once

#include "math/ins/ins_filter.hpp"

namespace tn::math::ins {

template <typename T, int N, int S>
void InsFilter<T, N, S>::FuseNhc() {
  const Vec3<T> v = nav_.vel_ned_mps();
  if (v.norm() < params_.nhc_min_speed_mps) return;
  const Mat3<T> c = nav_.q_ned_from_body().toRotationMatrix();
  const Mat3<T> ct = c.transpose();
  const Vec3<T> v_body = ct * v;
  const Mat3<T> h_att = ct * Skew<T>(v);  // d(v_body)/d(phi)
  Row rows[2];
  T innov[2], r[2];
  for (int k = 0; k < 2; ++k) {
    const int i = k + 1;  // body y and z
    rows[k].n = 6;
    for (int j = 0; j < 3; ++j) {
      rows[k].idx[j] = kVel + j;
      rows[k].val[j] = ct(i, j);
      rows[k].idx[3 + j] = kAtt + j;
      rows[k].val[3 + j] = h_att(i, j);
    }
    innov[k] = -v_body(i);
    r[k] = params_.nhc_std_mps * params_.nhc_std_mps;
  }
  StateVec<T, S> dx;
  if (FuseVector(2, rows, innov, r, params_.gate_chi2_2, kMeasNhc, &dx)) {
    Inject(dx);
    flags_ &= ~static_cast<uint32_t>(kFlagNhcRejected);
  } else {
    flags_ |= kFlagNhcRejected;
  }
}

}  // namespace tn::math::ins
