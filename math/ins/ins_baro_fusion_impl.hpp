// Barometer fusion: the barometric height against the height plus the barometer bias state.
// Part of InsFilter (contract: math/ins/ins_filter.hpp); instantiated in ins_filter_{float,double,scale}.cpp
// through ins_filter_impl.hpp.
#pragma once

#include "math/ins/ins_filter.hpp"

namespace tn::math::ins {

template <typename T, int N, int S>
void InsFilter<T, N, S>::FuseBaro(const BaroSample<T>& b) {
  if (!baro_init_) {
    baro_bias_m_ = b.height_m - nav_.alt_m();
    baro_init_ = true;
    baro_ref_m_ = baro_bias_m_;
    baro_ref_t_us_ = b.t_us;
    return;
  }
  MeasStats& st = stats_[kMeasBaro];
  const T nu = b.height_m - (nav_.alt_m() + baro_bias_m_);
  Row row;
  row.n = 2;
  row.idx[0] = kPos + 2;
  row.val[0] = T(-1);
  row.idx[1] = kBaroBias;
  row.val[1] = T(1);
  const T r = params_.baro_std_m * params_.baro_std_m;
  StateVec<T, S> dx;
  if (FuseVector(1, &row, &nu, &r, params_.gate_chi2_1, kMeasBaro, &dx)) {
    Inject(dx);
    flags_ &= ~static_cast<uint32_t>(kFlagBaroRejected);
    return;
  }
  flags_ |= kFlagBaroRejected;
  NoteRejection(kMeasBaro, b.t_us, Vec3<T>(T(0), T(0), nu));
  // The overconfidence rule (ins_recovery_impl.hpp): a GNSS height that agrees with the barometer says the
  // state moved; while it does, or the GNSS position is rejected too, no re-reference.
  const int vote = GnssHeightVote(b.t_us, nu);
  if (st.consecutive_rejected >= static_cast<uint32_t>(params_.common_cause_rejections) && vote > 0) {
    ResetHeightToBaro(nu);
    return;
  }
  if (vote > 0 || (RejectingToo(kMeasGnssPos, b.t_us, 1u) && params_.common_cause_rejections > 0)) return;
  if (st.consecutive_rejected >= static_cast<uint32_t>(params_.reset_after_rejections)) {
    baro_bias_m_ += nu;  // the barometer's datum moved (weather, a door): re-reference it
    baro_ref_m_ = baro_bias_m_;
    baro_ref_t_us_ = b.t_us;
    ++st.resets;
    st.consecutive_rejected = 0;
  }
}

}  // namespace tn::math::ins
