// The unit's array filter (ARRAY DECODER FILTER, NavSystem::SetArrayFilter, firmware/app/nav/
// array_filter_decode.cpp) on the whole App (tests/support/app_rig.hpp):
// - a unit set to FILTER decodes a generated spin (closed-form motion: each rate component a sine started
//   from rest, alpha its derivative; readings from the rigid-body forward model written out here plus
//   seeded white noise of 5 mg per axis) with the right sign of omega and an error within the bound the
//   noise gives; and its float filter agrees with the host's double per-sensor filter (math::ArrayFilter,
//   what `tnav decode --filter` runs) fed the same readings;
// - the setting is shown, stored, comes back at the next install, is kept by ARRAY AIDING's store, and bad
//   values (and FILTER on a unit without the filter's memory) are refused with nothing changed.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "firmware/app/app.hpp"
#include "firmware/app/nav/array_aiding.hpp"
#include "firmware/app/nav/array_filter_memory.hpp"
#include "firmware/app/nav/nav_system.hpp"
#include "math/array_filter.hpp"
#include "tests/support/app_rig.hpp"
#include "tests/support/forwarding_feed.hpp"

namespace {

using Vec3d = Eigen::Vector3d;

constexpr double kPi = 3.14159265358979323846;
constexpr double kSigma_mps2 = 5e-3 * 9.80665;  // 5 mg per axis: the H48C at 200 Hz (NavParams)
constexpr double kStart_s = 1.0;                // at rest before, spinning after

// omega_k(t) = A_k sin(2 pi f_k (t - kStart_s)) after kStart_s (up to 720 deg/s), zero before.
struct Spin {
  Vec3d amp_radps{12.6, 8.0, 10.0}, freq_hz{0.5, 0.7, 0.3};
  Vec3d Omega(double t) const {
    Vec3d w = Vec3d::Zero();
    for (int k = 0; k < 3 && t > kStart_s; ++k)
      w(k) = amp_radps(k) * std::sin(2 * kPi * freq_hz(k) * (t - kStart_s));
    return w;
  }
  Vec3d Alpha(double t) const {
    Vec3d a = Vec3d::Zero();
    for (int k = 0; k < 3 && t > kStart_s; ++k)
      a(k) = amp_radps(k) * 2 * kPi * freq_hz(k) * std::cos(2 * kPi * freq_hz(k) * (t - kStart_s));
    return a;
  }
};

// The stationary feed's timing and configuration, with the array and the gyros reading the spin: f_i = a_c +
// alpha x r_i + omega x (omega x r_i) at the cube's corners (FeedConfig::array_cube_side_m, the unit's
// arrangement r1 = (-s,-s,s), r2 = (s,s,s), r3 = (s,-s,-s), r4 = (-s,s,-s), s = side / 2), a_c level gravity
// plus a slow sway. Every reading is kept for the host filter.
class SpinFeed final : public tn::test::ForwardingFeed {
 public:
  bool ReadInertial(std::uint64_t now_us, tn::app::nav::InertialFrame& out) override {
    if (!inner_.ReadInertial(now_us, out)) return false;
    const double t = static_cast<double>(out.t_us) * 1e-6, s = 0.5 * inner_.Config().array_cube_side_m;
    const std::array<Vec3d, 4> r = {Vec3d(-s, -s, s), Vec3d(s, s, s), Vec3d(s, -s, -s), Vec3d(-s, s, -s)};
    const Vec3d w = spin.Omega(t), al = spin.Alpha(t);
    const Vec3d a(0.3 * std::sin(t), -0.2 * std::cos(2 * t), -9.80665);
    std::array<Eigen::Vector3f, 4> f32;
    for (int i = 0; i < 4; ++i) {
      const Vec3d ri = r[static_cast<std::size_t>(i)];
      const Vec3d f = a + al.cross(ri) + w.cross(w.cross(ri));
      for (int k = 0; k < 3; ++k) {
        out.array_mps2[i][k] = static_cast<float>(f(k) + kSigma_mps2 * n01_(rng_));
        f32[static_cast<std::size_t>(i)](k) = out.array_mps2[i][k];
      }
    }
    for (int k = 0; k < 3; ++k) out.gyro_radps[k] = static_cast<float>(w(k));
    readings.push_back(f32);
    times_s.push_back(t);
    return true;
  }
  Spin spin;
  std::vector<std::array<Eigen::Vector3f, 4>> readings;
  std::vector<double> times_s;

 private:
  std::mt19937_64 rng_{23};
  std::normal_distribution<double> n01_;
};

struct Unit {
  tn::test::AppRig<1024> rig;
  SpinFeed feed;
  tn::app::nav::ArrayFilterMemory memory;
  tn::app::nav::NavSystem nav{feed, tn::app::nav::NavParams{}, &memory};
  void Start() {
    ASSERT_EQ(nav.Install(rig.app), tn::app::Status::kOk);
    rig.app.Start();
  }
};

// GIVEN a unit set to ARRAY DECODER FILTER and 10 s of the spin after 1 s at rest; THEN omega has the right
// sign in every sample faster than 0.5 rad/s and, above 2 rad/s, an RMS error within the single-sample bound
// of the noise: an entry of W = F P has sigma_W = sigma sqrt(sum_i P_ik^2) = 5 mg x 10 / m (the 100 mm cube)
// = 0.49 rad/s^2, and |omega|^2 from one sample's diagonal of W is off by sigma_W, so |omega| by sigma_W / (2
// |omega|) <= 0.12 rad/s at 2 rad/s; the filter, which also has the dynamics, must do no worse. The host's
// double per-sample filter on the same readings (all of W each sample; the unit corrects with one part per
// sample) agrees with it within half that bound (RMS).
TEST(NavArrayFilter, FilterDecodesAGeneratedSpin) {
  Unit u;
  ASSERT_NO_FATAL_FAILURE(u.Start());
  EXPECT_NE(u.rig.Execute("ARRAY DECODER FILTER").find("ARRAY decoder FILTER stored"), std::string::npos);
  ASSERT_TRUE(u.nav.array_filter());
  tn::math::ArrayFilterParams<double> hp;  // the unit's: the library's defaults with the H48C's noise
  hp.accel_noise_mps2 = static_cast<double>(tn::app::nav::NavParams{}.array_accel_noise_mps2);
  const double s = 0.5 * u.feed.Config().array_cube_side_m;
  const std::array<Vec3d, 4> r = {Vec3d(-s, -s, s), Vec3d(s, s, s), Vec3d(s, -s, -s), Vec3d(-s, s, -s)};
  auto host = tn::math::ArrayFilter<double, 4>::Create(r, nullptr, hp).value();
  const double bound_radps = 0.49 / (2 * 2.0);
  std::size_t fed = 0;
  double sq = 0, sq_host = 0, sq_diff = 0, worst_diff = 0;
  long n = 0, fast = 0, right = 0;
  for (int step = 0; step < 2200; ++step) {  // 11 s in 5 ms steps: one inertial sample each
    u.rig.RunFor(5000);
    if (u.feed.readings.empty()) continue;
    Eigen::Vector3d host_w = Vec3d::Zero();
    for (; fed < u.feed.readings.size(); ++fed) {
      std::array<Vec3d, 4> f;
      for (int i = 0; i < 4; ++i)
        f[static_cast<std::size_t>(i)] = u.feed.readings[fed][static_cast<std::size_t>(i)].cast<double>();
      const auto o = host.Update(f, nullptr, fed == 0 ? 0.0 : u.feed.times_s[fed] - u.feed.times_s[fed - 1]);
      ASSERT_TRUE(o.ok());
      host_w = o->omega_radps;
    }
    const double t = u.feed.times_s.back();
    const Vec3d w_true = u.feed.spin.Omega(t);
    const float* wa = u.nav.state().omega_array_radps;
    const Vec3d w_unit(wa[0], wa[1], wa[2]);
    worst_diff = std::max(worst_diff, (w_unit - host_w).norm());
    if (w_true.norm() > 0.5) {
      ++fast;
      if (w_unit.dot(w_true) > 0) ++right;
    }
    if (w_true.norm() > 2.0) {
      ++n;
      sq += (w_unit - w_true).squaredNorm();
      sq_host += (host_w - w_true).squaredNorm();
      sq_diff += (w_unit - host_w).squaredNorm();
    }
  }
  const double rms = std::sqrt(sq / static_cast<double>(n)),
               rms_host = std::sqrt(sq_host / static_cast<double>(n));
  std::printf(
      "unit filter omega RMS %.4f rad/s (host per-sensor filter %.4f, bound %.3f) over %ld samples, sign "
      "right %ld / %ld, unit - host RMS %.4f rad/s (worst %.4f)\n",
      rms, rms_host, bound_radps, n, right, fast, std::sqrt(sq_diff / static_cast<double>(n)), worst_diff);
  ASSERT_GT(n, 1500);
  EXPECT_EQ(right, fast);
  EXPECT_LT(rms, bound_radps);
  EXPECT_LT(std::sqrt(sq_diff / static_cast<double>(n)), 0.5 * bound_radps);
  EXPECT_EQ(u.nav.state().decode_errors, 0u);
}

// The setting: ALGEBRAIC by default; FILTER stored and back at the next install; ARRAY AIDING's store keeps
// it; bad values refused; a unit without the filter's memory refuses FILTER; the stored block's decoder byte
// checked.
TEST(NavArrayFilter, SettingIsStoredAndRefusedCorrectly) {
  Unit u;
  ASSERT_NO_FATAL_FAILURE(u.Start());
  tn::test::AppRig<1024>& rig = u.rig;
  EXPECT_FALSE(u.nav.array_filter());
  EXPECT_NE(rig.Execute("ARRAY DECODER").find("ARRAY decoder ALGEBRAIC"), std::string::npos);
  EXPECT_NE(rig.Execute("ARRAY DECODER filter").find("ARRAY decoder FILTER stored"), std::string::npos);
  EXPECT_TRUE(u.nav.array_filter());
  const std::string bad = rig.Execute("ARRAY DECODER KALMAN");
  EXPECT_NE(bad.find("ERROR bad arguments"), std::string::npos) << bad;  // usage, nothing changed
  EXPECT_NE(rig.Execute("ARRAY DECODER FILTER EXTRA").find("ERROR bad arguments"), std::string::npos);
  EXPECT_TRUE(u.nav.array_filter());
  EXPECT_NE(rig.Execute("ARRAY AIDING ON").find("stored"), std::string::npos);
  const tn::app::nav::ArraySettings stored = tn::app::nav::LoadArraySettings(rig.app);
  EXPECT_TRUE(stored.aiding);
  EXPECT_TRUE(stored.filter);

  // A unit installed again on the same storage starts with FILTER (and the aiding).
  SpinFeed feed2;
  tn::app::nav::ArrayFilterMemory memory2;
  tn::app::nav::NavSystem again(feed2, tn::app::nav::NavParams{}, &memory2);
  ASSERT_EQ(again.Install(rig.app), tn::app::Status::kOk);
  EXPECT_TRUE(again.array_filter());
  EXPECT_TRUE(again.array_aiding());
  EXPECT_NE(rig.Execute("ARRAY DECODER ALGEBRAIC").find("ARRAY decoder ALGEBRAIC stored"), std::string::npos);
  EXPECT_FALSE(tn::app::nav::LoadArraySettings(rig.app).filter);
  EXPECT_TRUE(tn::app::nav::LoadArraySettings(rig.app).aiding);

  // Without the filter's memory: FILTER refused, nothing stored; the stored FILTER of another unit is
  // ignored.
  tn::test::AppRig<1024> rig3;
  SpinFeed feed3;
  tn::app::nav::NavSystem bare(feed3);
  ASSERT_EQ(bare.Install(rig3.app), tn::app::Status::kOk);
  EXPECT_NE(rig3.Execute("ARRAY DECODER FILTER").find("unavailable"), std::string::npos);
  EXPECT_FALSE(bare.array_filter());
  EXPECT_FALSE(tn::app::nav::LoadArraySettings(rig3.app).filter);

  // The stored block: byte 6 the decoder (0 algebraic, 1 filter), other values refused.
  std::uint8_t b[8] = {};
  tn::app::nav::ArraySettings in;
  in.filter = true;
  ASSERT_TRUE(tn::app::nav::EncodeArraySettings(in, b, sizeof b));
  EXPECT_EQ(b[6], 1);
  tn::app::nav::ArraySettings out;
  ASSERT_TRUE(tn::app::nav::DecodeArraySettings(b, sizeof b, out));
  EXPECT_TRUE(out.filter);
  EXPECT_FALSE(out.aiding);
  b[6] = 2;
  EXPECT_FALSE(tn::app::nav::DecodeArraySettings(b, sizeof b, out));
}

}  // namespace
