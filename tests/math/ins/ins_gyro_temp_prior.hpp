// The temperature priors of the gyro bias measured in test_ins_gyro_temp.cpp (docs/estimator.md, "Gyro bias
// and the plate temperature"). Not used by the unit: the prior that helps, the calibration's temperature
// line, is already applied at every sample by calib/ (ApplyImu with the DS1620 plate temperature), and the
// on-line learned slope learned spurious slopes on the unit's replay (the measurement commit b8a6ae7 on
// branch ds1620).
//
// Glue at the estimator's input: between two plate readings c += k (T_new - T_old), and every IMU increment
// gets dtheta -= c dt before InsFilter::AddImu. The filter's bias state then estimates b_true - c, and the
// total bias is b_est + c. Only temperature *changes* move c, so a constant offset stays with the filter and
// a change of k does not step the input.
//
// k per axis [rad/s/degC]: given (the calibration's line) or learned on line (`Learn`): an exponentially
// weighted least-squares line of the filter's total bias (b_est + c) against the plate temperature, over the
// samples where the filter knows the bias (GNSS fused, bias sigma small), used once the weighted temperature
// spread exceeds `min_temp_std_c`, clamped to +-max_k.
#pragma once

#include <cmath>

#include "math/ins/ins_filter.hpp"

namespace tn::test::ins {

using tn::math::Vec3;
using tn::math::ins::ImuSample;
using tn::math::ins::InsOutput;
using tn::math::ins::kFlagPositionValid;

template <typename T>
struct GyroTempPriorParams {
  Vec3<T> k_radps_per_c = Vec3<T>::Zero();  ///< initial/given slope of the bias over temperature
  bool learn = false;                       ///< learn k from the filter's bias estimates (Learn)
  T forget_s = T(900);                      ///< memory of the learned line [s of Learn samples at 1 Hz]
  T min_temp_std_c = T(1.0);                ///< weighted temperature spread needed before k is learned
  T max_k_radps_per_c = T(0.2 * 3.14159265358979323846 / 180.0);    ///< |k| bound (physical)
  T max_bias_std_radps = T(0.05 * 3.14159265358979323846 / 180.0);  ///< learn only a well-known bias
};

template <typename T>
class GyroTempPrior {
 public:
  explicit GyroTempPrior(const GyroTempPriorParams<T>& p = GyroTempPriorParams<T>{})
      : p_(p), k_(p.k_radps_per_c) {}

  /// A plate temperature reading [degC]. Non-finite readings are ignored (false).
  bool SetTemperature(T temp_c) {
    if (!std::isfinite(temp_c)) return false;
    if (have_temp_) c_ += k_ * (temp_c - temp_c_);
    temp_c_ = temp_c;
    have_temp_ = true;
    return true;
  }

  /// Removes the correction from one IMU increment (call before InsFilter::AddImu).
  void Correct(ImuSample<T>* s) const { s->dtheta_body_rad -= c_ * s->dt_s; }

  /// One learning sample from the filter's output (call at e.g. 1 Hz): the total bias b_est + c against the
  /// current temperature, used when a fix is fused (kFlagPositionValid) and the bias sigma is small.
  void Learn(const InsOutput<T>& o) {
    if (!p_.learn || !have_temp_) return;
    if ((o.flags & kFlagPositionValid) == 0u) return;
    if (!(o.gyro_bias_std_radps.maxCoeff() < p_.max_bias_std_radps)) return;
    const Vec3<T> b = o.gyro_bias_radps + c_;
    if (!b.allFinite()) return;
    const T lam = T(1) - T(1) / p_.forget_s;
    w_ = lam * w_ + T(1);
    st_ = lam * st_ + temp_c_;
    stt_ = lam * stt_ + temp_c_ * temp_c_;
    sb_ = lam * sb_ + b;
    stb_ = lam * stb_ + temp_c_ * b;
    const T mt = st_ / w_;
    const T vt = stt_ / w_ - mt * mt;
    if (w_ < T(30) || !(vt > p_.min_temp_std_c * p_.min_temp_std_c)) return;
    const Vec3<T> cov = stb_ / w_ - (sb_ / w_) * mt;
    k_ = (cov / vt).cwiseMax(-p_.max_k_radps_per_c).cwiseMin(p_.max_k_radps_per_c);
  }

  const Vec3<T>& k_radps_per_c() const { return k_; }
  const Vec3<T>& correction_radps() const { return c_; }

 private:
  GyroTempPriorParams<T> p_;
  Vec3<T> k_;
  Vec3<T> c_ = Vec3<T>::Zero();
  T temp_c_ = T(0);
  bool have_temp_ = false;
  T w_ = T(0), st_ = T(0), stt_ = T(0);
  Vec3<T> sb_ = Vec3<T>::Zero(), stb_ = Vec3<T>::Zero();
};

}  // namespace tn::test::ins
