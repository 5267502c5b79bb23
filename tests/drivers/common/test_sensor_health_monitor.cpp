// SignalMonitor (drivers/common/sensor_health.hpp): the conditions a sensor's own readings reveal, with the
// time each began. Thresholds are the caller's (here round numbers); the times are those of the fed samples.
#include <gtest/gtest.h>

#include <cmath>

#include "drivers/common/sensor_health.hpp"

using tn::drivers::SensorState;
using tn::drivers::SignalLimits;
using tn::drivers::SignalMonitor;

namespace {

// 200 Hz samples: t_k = 5000 k us; value varies with k unless frozen.
void Feed(SignalMonitor& m, int from, int to, bool frozen, float base = 1.0f) {
  for (int k = from; k < to; ++k) {
    const float x = frozen ? base : base + 0.001f * static_cast<float>(k % 7);
    const float v[3] = {x, -x, 9.8f};
    m.Sample(v, 3, static_cast<std::uint64_t>(k) * 5000u);
  }
}

TEST(SignalMonitor, StuckAfterLimitIdenticalSamplesSinceTheFirstOfThem) {
  SignalMonitor m(SignalLimits{29.0f, 200, 50000});
  EXPECT_EQ(m.State(0), SensorState::kUninitialised);
  Feed(m, 0, 100, false);
  EXPECT_EQ(m.State(495000), SensorState::kOk);
  // Frozen from sample 100 (t = 0.500 s): the 200th identical sample is k = 299.
  Feed(m, 100, 299, true, 2.0f);
  EXPECT_EQ(m.State(1490000), SensorState::kOk);
  Feed(m, 299, 300, true, 2.0f);
  EXPECT_EQ(m.State(1495000), SensorState::kStuck);
  EXPECT_EQ(m.SinceUs(1495000), 500000u);
  Feed(m, 300, 301, false);  // moves again
  EXPECT_EQ(m.State(1500000), SensorState::kOk);
  EXPECT_EQ(m.SinceUs(1500000), 0u);
}

TEST(SignalMonitor, ConstantFromTheStartIsNotStuck) {
  SignalMonitor m(SignalLimits{29.0f, 200, 50000});
  Feed(m, 0, 1000, true);  // a noiseless synthetic feed
  EXPECT_EQ(m.State(4995000), SensorState::kOk);
}

TEST(SignalMonitor, SaturatedCorruptAndSilent) {
  SignalMonitor m(SignalLimits{29.0f, 200, 50000});
  Feed(m, 0, 10, false);
  const float sat[3] = {0.0f, -29.0f, 9.8f};
  m.Sample(sat, 3, 50000);
  EXPECT_EQ(m.State(50000), SensorState::kSaturated);
  EXPECT_EQ(m.SinceUs(50000), 50000u);
  const float nan[3] = {std::nanf(""), 0.0f, 0.0f};
  m.Sample(nan, 3, 55000);
  EXPECT_EQ(m.State(55000), SensorState::kCorrupt);
  Feed(m, 12, 13, false);  // t = 60 ms, good again
  EXPECT_EQ(m.State(60000), SensorState::kOk);
  EXPECT_EQ(m.State(110000), SensorState::kOk);     // 50 ms gap: still normal
  EXPECT_EQ(m.State(110001), SensorState::kStale);  // silent
  EXPECT_EQ(m.SinceUs(110001), 60000u);             // since its last sample
}

}  // namespace
