// The navigation inputs' health (firmware/app/nav/nav_health.hpp): a magnetometer or barometer reading beyond
// what the part can output is saturated, not stuck. Limits from the datasheets: HMC5883L 2048 counts at
// 230 LSB/Ga (table 9) = 890,435 nT; SCP1000 measuring range up to 120 kPa (table 1).
#include <gtest/gtest.h>

#include <cstdint>

#include "drivers/common/sensor_health.hpp"
#include "firmware/app/nav/nav_health.hpp"

namespace {

using tn::app::nav::NavHealth;
using tn::drivers::SensorState;

SensorState MagState(float reading_nt, int repeats) {
  NavHealth h;
  tn::app::nav::MagFrame m;
  std::uint64_t t = 0;
  for (int k = 0; k < 10; ++k, t += 20000) {  // a live sensor first: noise changes the reading
    m.t_us = t;
    m.mag_sensor_nt[0] = 18000.0f + static_cast<float>(k);
    m.mag_sensor_nt[1] = 1500.0f;
    m.mag_sensor_nt[2] = 46000.0f;
    h.OnMag(m);
  }
  for (int k = 0; k < repeats; ++k, t += 20000) {
    m.t_us = t;
    m.mag_sensor_nt[1] = reading_nt;
    h.OnMag(m);
  }
  return static_cast<SensorState>(h.Snapshot(t).state[tn::app::nav::kMagnetometer]);
}

SensorState BaroState(float static_pa, int repeats) {
  NavHealth h;
  tn::app::nav::AirFrame a;
  std::uint64_t t = 0;
  for (int k = 0; k < 10; ++k, t += 50000) {
    a.t_us = t;
    a.static_pa = 101325.0f + static_cast<float>(k);
    a.diff_pa = 10.0f;
    h.OnAir(a);
  }
  for (int k = 0; k < repeats; ++k, t += 50000) {
    a.t_us = t;
    a.static_pa = static_pa;
    h.OnAir(a);
  }
  return static_cast<SensorState>(h.Snapshot(t).state[tn::app::nav::kBarometer]);
}

// Before: a 1e38 reading held for 2 s was "stuck" (the identical-samples rule), never "saturated".
TEST(NavHealth, HugeMagAndBaroReadingsAreSaturatedNotStuck) {
  EXPECT_EQ(MagState(1e38f, 1), SensorState::kSaturated);
  EXPECT_EQ(MagState(1e38f, 100), SensorState::kSaturated);
  EXPECT_EQ(MagState(-1e38f, 100), SensorState::kSaturated);
  EXPECT_EQ(MagState(890500.0f, 1), SensorState::kSaturated);  // just beyond 2048 / 230 Ga
  EXPECT_EQ(MagState(800000.0f, 1), SensorState::kOk);         // within the +-8.1 Ga range
  EXPECT_EQ(BaroState(1e38f, 1), SensorState::kSaturated);
  EXPECT_EQ(BaroState(1e38f, 100), SensorState::kSaturated);
  EXPECT_EQ(BaroState(120000.0f, 1), SensorState::kSaturated);
  EXPECT_EQ(BaroState(101300.0f, 1), SensorState::kOk);
  // A frozen reading within range is still stuck (1 s at the sensor's rate).
  EXPECT_EQ(MagState(1400.0f, 100), SensorState::kStuck);
  EXPECT_EQ(BaroState(101300.0f, 40), SensorState::kStuck);
}

}  // namespace
