// ARRAY DECODER FILTER: the array_decoder task's full four-sensor decode with the array filter
// (math::ArrayRateFilter, the unit's form of math/array_filter.hpp) instead of the algebraic decode. The
// readings give W = (F - a_c) P with the algebraic decoder's pseudo-inverse P (same arithmetic as
// AccelArrayDecoder::Decode), the filter gives omega (its sign from the dynamics) and alpha; the specific
// force is the mean of the readings as in the algebraic decode, so the estimator's inertial samples do not
// change with the setting. docs/accel_array.md "The array filter on the unit".
#include "firmware/app/nav/array_filter_memory.hpp"
#include "firmware/app/nav/nav_system.hpp"
#include "math/rotation.hpp"

namespace tn::app::nav {

using Vec3f = math::Vec3<float>;

// ARRAY DECODER's set-up (off the 200 Hz path, but -O2: ArrayRateFilter::Create instantiates Eigen
// templates that the -O2 decoder (math/accel_array.cpp) shares; toolchain/check_size_optimized.py).
void NavSystem::InstallArrayFilter(const math::AccelArrayDecoder<float, 4>& array) {
  if (array_filter_ == nullptr) return;
  ArrayFilterMemory& m = *array_filter_;
  math::ArrayFilterParams<float> p;  // the library's defaults suit the 100 mm cube (5 mg, hand-held motion)
  p.accel_noise_mps2 = params_.array_accel_noise_mps2;
  const auto f = math::ArrayRateFilter<float>::Create<4>(array.P(), p);
  m.ready = f.ok();
  if (m.ready) m.filter = *f;
  m.have_time = false;
  if (!m.ready) m.on = false;
}

Status NavSystem::DecodeFiltered(const ImuRaw& raw, const std::array<Vec3f, 4>& arr, const Vec3f& g,
                                 ImuSample& out) {
  ArrayFilterMemory& fm = *array_filter_;
  const math::AccelArrayDecoder<float, 4>& dec = gyro_array_.array();
  const auto w_gyro = gyro_array_.gyros().Rate(g);
  float F[3][4];
  for (std::size_t i = 0; i < 4; ++i) {
    const Vec3f f = dec.has_rotations() ? Vec3f(dec.rotations()[i] * arr[i]) : arr[i];
    for (int j = 0; j < 3; ++j) F[j][i] = f(j);
  }
  float ac[3];
  math::Mat3<float> W;
  for (int j = 0; j < 3; ++j) {
    ac[j] = 0.25f * (F[j][0] + F[j][1] + F[j][2] + F[j][3]);
    for (int i = 0; i < 4; ++i) F[j][i] -= ac[j];
    for (int k = 0; k < 3; ++k) {
      W(j, k) = F[j][0] * dec.P()(0, k) + F[j][1] * dec.P()(1, k) + F[j][2] * dec.P()(2, k) +
                F[j][3] * dec.P()(3, k);
    }
  }
  // The filter's own step: across a degraded or refused sample it propagates over the whole gap; the first
  // sample after switching on is not propagated (the filter starts at rest).
  const float dt =
      fm.have_time && raw.t_us > fm.last_us ? static_cast<float>(raw.t_us - fm.last_us) * 1e-6f : 0.0f;
  if (!w_gyro.ok()) {
    ++state_.decode_errors;
    return Status::kInvalidArgument;
  }
  // One part of W per sample, cycling (a third of the update's work: the 200 Hz cycle's budget;
  // docs/accel_array.md "The array filter on the unit").
  using Part = math::ArrayRateFilter<float>::Part;
  static constexpr Part kCycle[3] = {Part::kAlpha, Part::kDiagonal, Part::kOffDiagonal};
  const auto r = fm.filter.Update(W, dt, kCycle[fm.next_part % 3]);  // non-finite: refused, unchanged
  if (!r.ok()) {
    ++state_.decode_errors;
    return Status::kInvalidArgument;
  }
  fm.next_part = static_cast<std::uint8_t>((fm.next_part + 1) % 3);
  fm.last_us = raw.t_us;
  fm.have_time = true;
  last_decode_us_ = raw.t_us;
  have_decode_time_ = true;
  const Vec3f w = r->omega_radps;
  out.has_omega_outer = !Faulty(static_cast<drivers::SensorState>(state_.health.state[kGyros]));
  const float outer[6] = {w(0) * w(0), w(1) * w(1), w(2) * w(2), w(0) * w(1), w(0) * w(2), w(1) * w(2)};
  for (int i = 0; i < 6; ++i) out.omega_outer_radps2[i] = outer[i];
  for (int k = 0; k < 3; ++k) {
    out.specific_force_body_mps2[k] = ac[k];
    out.omega_body_radps[k] = (*w_gyro)(k);
    state_.omega_gyro_radps[k] = (*w_gyro)(k)-state_.gyro_bias_radps[k];
    state_.omega_array_radps[k] = w(k);
    state_.alpha_array_radps2[k] = r->alpha_radps2(k);
    state_.triad_mps2[k] = triad_[k];
    last_f_[k] = ac[k];
  }
  out.t_us = raw.t_us;
  out.valid = true;
  return Status::kOk;
}

}  // namespace tn::app::nav
