// The estimator's tuning on the unit, a template that depends on math/ins only, so that NavSystem
// (nav_system.hpp, float; instantiated once in unit_ins_params.cpp) and the studies of tests/math that model
// the unit (double, from this header alone: CMake target tn_app_unit_ins_params) read one copy.
#pragma once

#include "math/ins/ins_filter.hpp"
#include "math/units.hpp"

namespace tn::app::nav {

/// The estimator's tuning on the unit (LISY300 gyros + H48C array decode, SiRF III GPS, HMC magnetometer,
/// MPXA static port): the unit's own values, independent of the library defaults that tnav ins uses.
/// docs/estimator.md ("On the unit"). The unit runs InsFilter<float>; T = double gives the same tuning to
/// the double-precision studies (every value is the same decimal, rounded once to T).
template <typename T>
math::ins::InsParams<T> UnitInsParams() {
  math::ins::InsParams<T> p;
  // LISY300 white rate noise 0.002 rad/s per 200 Hz sample: ARW = 0.002 / sqrt(200) = 1.4e-4 rad/sqrt(s),
  // taken 1.4x. The array decode's specific force (four H48C at 5 mg) is ~0.025 m/s^2 per sample:
  // VRW = 0.025 / sqrt(200) = 1.8e-3 m/s/sqrt(s), taken 1.7x.
  p.arw_rad_rt_s = T(2.0e-4);
  p.vrw_mps_rt_s = T(3.0e-3);
  // LISY300 zero-rate offsets move with temperature by tenths of a deg/s: a loose Gauss-Markov bias.
  p.gyro_bias_std_radps = math::RadFromDeg(T(0.05));
  p.gyro_bias_tau_s = T(300);
  p.accel_bias_std_mps2 = T(0.002);
  p.accel_bias_tau_s = T(600);
  p.init_pos_std_m = T(5);
  p.init_vel_std_mps = T(0.2);
  p.init_tilt_std_rad = math::RadFromDeg(T(1));
  p.init_yaw_std_rad = math::RadFromDeg(T(5));
  p.init_gyro_bias_std_radps = math::RadFromDeg(T(1));  // zero-rate offsets up to ~1 deg/s
  p.init_accel_bias_std_mps2 = T(0.02);
  p.gnss_timeout_s = T(5);
  p.mag_heading_std_rad = math::RadFromDeg(T(3));
  p.zupt_std_mps = T(0.02);
  p.zaru_std_radps = T(0.003);
  // The unit's fusion delay, the one place it is set: 0.31 s = 62 of the 64 buffered samples at 200 Hz
  // (nav_system.hpp, kEkfBuffer). A fix handled up to 0.300 s after its epoch (nav_system.hpp) is then
  // queued and fused by the next 200 Hz step, not inside the GPS task (which would then run
  // for ~90,000 instructions and delay the 200 Hz chain).
  p.fusion_delay_s = T(0.31);
  p.gap_threshold_s = T(0.05);
  // The covariance prediction at 100 Hz (every 2nd 200 Hz step): halves the estimator's dominant cost on the
  // M4F (docs/performance.md, "200 Hz cycle in motion"); the mechanization stays at 200 Hz.
  p.cov_predict_every = 2;
  // A GNSS fix over several 200 Hz steps (velocity, position, output correction: math/ins/ins_filter.hpp),
  // so that no step carries all of it (the 200 Hz cycle's worst case, docs/performance.md).
  p.spread_gnss_update = true;
  p.spread_still_update = true;  // the still hint's two 3-dof updates in two slots (the cycle's worst step)
  return p;
}

// The unit's float tuning is compiled once, out of line (unit_ins_params.cpp): inlined into NavSystem's
// constructor it would cost the board image 56 B of flash.
extern template math::ins::InsParams<float> UnitInsParams<float>();

}  // namespace tn::app::nav
