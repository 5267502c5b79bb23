// General Sensor Model: the calibrated output of a 3-axis sensor as a function of its raw reading and
// temperature.
//
//   calibrated = k(T) A (raw - b(T)),   k(T) = 1 + c (T - T_cal),   b(T) = b0 + b1 (T - T_cal)
//
// A (3x3) carries per-axis scale, cross-axis coupling and the sensor-to-body rotation; b0 is the bias at
// T_cal; c is the original design's first-order scalar scale-factor drift; b1 is the per-axis bias drift. The
// quadratic bias term is not modelled: the H48C/LISY300/HMC5883L drifts over a bench session are first order,
// and a quadratic needs poses at three well separated temperatures that no practical procedure provides.
#pragma once

#include <Eigen/Core>

#include "math/rotation.hpp"

namespace tn::calib {

using math::Mat3;  // math's vector and matrix aliases, one definition for every library
using math::Vec3;

/// One sensor's calibration. Units: `matrix` is output unit per raw unit (m/s^2, nT or rad/s per count);
/// `bias*` are in raw units. Default: identity (raw passes through), no temperature terms.
template <typename S>
struct SensorModel {
  Mat3<S> matrix = Mat3<S>::Identity();        ///< A: output unit per raw unit, sensor raw axes -> body frame
  Vec3<S> bias = Vec3<S>::Zero();              ///< b0: raw units, at t_cal_c
  Vec3<S> bias_drift_per_c = Vec3<S>::Zero();  ///< b1: raw units per degC
  S scale_drift_per_c = S(0);                  ///< c: fractional scale change per degC
  S t_cal_c = S(25);                           ///< T_cal: temperature the model is referenced to, degC
  bool has_temperature = false;                ///< false: temperature terms are ignored (not fitted)

  /// The same model in another scalar type (e.g. a host double fit stored as float on the target).
  template <typename U>
  SensorModel<U> Cast() const {
    SensorModel<U> m;
    m.matrix = matrix.template cast<U>();
    m.bias = bias.template cast<U>();
    m.bias_drift_per_c = bias_drift_per_c.template cast<U>();
    m.scale_drift_per_c = static_cast<U>(scale_drift_per_c);
    m.t_cal_c = static_cast<U>(t_cal_c);
    m.has_temperature = has_temperature;
    return m;
  }
};

/// Calibrated output (output unit, body frame) of `raw` (raw units) at temperature `temp_c` (degC; ignored
/// when the model has no temperature terms). Pure arithmetic: 15 multiply-adds, runs every sample on target.
template <typename S>
Vec3<S> Apply(const SensorModel<S>& m, const Vec3<S>& raw, S temp_c) {
  const S dt_c = m.has_temperature ? temp_c - m.t_cal_c : S(0);
  const S k = S(1) + m.scale_drift_per_c * dt_c;
  return k * (m.matrix * (raw - m.bias - m.bias_drift_per_c * dt_c));
}

}  // namespace tn::calib
