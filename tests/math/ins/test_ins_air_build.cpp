// The unit runs the estimator's air-data build (InsFilter<float, 64, kNumStatesAir>: 16 navigation states +
// wind north, east and the airspeed scale) whether or not its airspeed update is on
// (firmware/app/nav/nav_system.hpp). With the update off the unit must behave exactly as with the 16-state
// build: every navigation output bit for bit equal, sample after sample. The reference here is the 16-state
// float filter itself (InsFilter<float, 64>, the unit's filter before it had air states) flown on the same
// closed-form trajectory with the same GNSS (delayed by its latency), magnetometer, still hints, an outage
// and an IMU gap, with the unit's tuning (UnitInsParams: fusion delay, spread updates, 100 Hz covariance).
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "firmware/app/nav/unit_ins_params.hpp"
#include "math/ins/ins_filter.hpp"
#include "tests/math/ins/ins_test_sim.hpp"

// The unit's float tuning is compiled out of line in the application (unit_ins_params.cpp); this test links
// only the estimator, so it instantiates its own copy of the same header template.
template tn::math::ins::InsParams<float> tn::app::nav::UnitInsParams<float>();

namespace {

using namespace tn::test::ins;

using Filter16 = mi::InsFilter<float, 64>;
using FilterAir = mi::InsFilter<float, 64, mi::kNumStatesAir>;

SimConfig Drive() {
  SimConfig c;
  c.duration_s = 150.0;
  c.imu_dt = 0.005;  // the unit's 200 Hz
  c.gyro_bias = Eigen::Vector3d(0.05, -0.03, 0.04) * kDeg;
  c.accel_bias = Eigen::Vector3d(0.01, -0.02, 0.015);
  c.gnss_latency_s = 0.25;
  c.outage_start = 60.0;
  c.outage_end = 85.0;
  c.mag = true;
  c.gap_start = 100.0;
  c.gap_len = 0.2;
  c.seed = 3;
  return c;
}

// Every field of the output and the filter's counters, as raw bytes (a -0 against +0 or one ulp fails).
struct Snapshot {
  mi::InsOutput<float> out;
  mi::MeasStats stats[mi::kNumMeasKinds];
  std::uint32_t resets = 0, gaps = 0;
};

template <typename F>
Snapshot Take(const F& f) {
  Snapshot s;
  s.out = f.Output();
  for (int k = 0; k < mi::kNumMeasKinds; ++k) s.stats[k] = f.stats(static_cast<mi::MeasKind>(k));
  s.resets = f.covariance_resets();
  s.gaps = f.imu_gaps();
  return s;
}

bool SameBits(const mi::InsOutput<float>& a, const mi::InsOutput<float>& b) {
  auto same = [](const void* x, const void* y, std::size_t n) { return std::memcmp(x, y, n) == 0; };
  return a.t_us == b.t_us && same(&a.lat_rad, &b.lat_rad, sizeof a.lat_rad) &&
         same(&a.lon_rad, &b.lon_rad, sizeof a.lon_rad) && same(&a.h_m, &b.h_m, sizeof a.h_m) &&
         same(a.vel_ned_mps.data(), b.vel_ned_mps.data(), 3 * sizeof(float)) &&
         same(a.q_ned_from_body.coeffs().data(), b.q_ned_from_body.coeffs().data(), 4 * sizeof(float)) &&
         same(a.gyro_bias_radps.data(), b.gyro_bias_radps.data(), 3 * sizeof(float)) &&
         same(a.accel_bias_mps2.data(), b.accel_bias_mps2.data(), 3 * sizeof(float)) &&
         same(&a.baro_bias_m, &b.baro_bias_m, sizeof(float)) &&
         same(a.pos_std_ned_m.data(), b.pos_std_ned_m.data(), 3 * sizeof(float)) &&
         same(a.vel_std_ned_mps.data(), b.vel_std_ned_mps.data(), 3 * sizeof(float)) &&
         same(a.att_std_rad.data(), b.att_std_rad.data(), 3 * sizeof(float)) &&
         same(a.gyro_bias_std_radps.data(), b.gyro_bias_std_radps.data(), 3 * sizeof(float)) &&
         same(a.accel_bias_std_mps2.data(), b.accel_bias_std_mps2.data(), 3 * sizeof(float)) &&
         same(&a.baro_bias_std_m, &b.baro_bias_std_m, sizeof(float)) && a.flags == b.flags;
}

}  // namespace

TEST(InsAirBuild, WithoutAirspeedTheNavigationStatesMatchThe16StateBuildBitForBit) {
  const SimConfig c = Drive();
  const mi::InsParams<float> p = tn::app::nav::UnitInsParams<float>();
  std::vector<Snapshot> ref;
  Sim<float, Filter16> a(c, p);
  a.Run([&](const TruthState&, const Filter16& f) { ref.push_back(Take(f)); });
  ASSERT_GT(ref.size(), 25000u);

  Sim<float, FilterAir> b(c, p, mi::InsAirParams<float>{});
  std::size_t i = 0, first_diff = 0;
  bool differ = false;
  b.Run([&](const TruthState&, const FilterAir& f) {
    if (i < ref.size() && !differ) {
      const Snapshot s = Take(f);
      bool same = SameBits(s.out, ref[i].out) && s.resets == ref[i].resets && s.gaps == ref[i].gaps;
      for (int k = 0; k < mi::kNumMeasKinds && same; ++k) {
        const mi::MeasStats &x = s.stats[k], &y = ref[i].stats[k];
        same = x.used == y.used && x.rejected == y.rejected && x.resets == y.resets &&
               x.too_late == y.too_late && x.buffer_full == y.buffer_full &&
               std::memcmp(&x.test_ratio, &y.test_ratio, sizeof(float)) == 0;
      }
      if (!same) {
        differ = true;
        first_diff = i;
      }
    }
    ++i;
  });
  EXPECT_EQ(i, ref.size());
  EXPECT_FALSE(differ) << "the air build departs from the 16-state build at output " << first_diff;
  // The run exercised what it should: GNSS and magnetometer fused, the outage and the gap seen.
  const Snapshot last = Take(b.filter());
  EXPECT_GT(last.stats[mi::kMeasGnssPos].used, 400u);
  EXPECT_GT(last.stats[mi::kMeasMag].used, 1000u);
  EXPECT_GE(last.gaps, 1u);
  EXPECT_EQ(last.stats[mi::kMeasAirspeed].used, 0u);
}
