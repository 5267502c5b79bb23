// A level accelerometer/gyro source at rest for App tests that need a 200 Hz stream but no navigation: each
// of the four array accelerometers reads the specific force -g on its z axis (at rest and level the reaction
// to gravity points up, -z in FRD: docs/conventions.md), the gyros read zero.
#pragma once

#include <cstdint>

#include "firmware/app/hooks.hpp"
#include "math/units.hpp"

namespace tn::test {

class StationaryImu final : public app::ImuSource {
 public:
  std::uint32_t reads = 0;
  app::Status Read(std::uint64_t t_us, app::ImuRaw& out) override {
    out.t_us = t_us;
    for (auto& a : out.accel_sensor_mps2) {
      a[0] = 0.0f;
      a[1] = 0.0f;
      a[2] = -math::kStandardGravityF_mps2;
    }
    for (float& w : out.gyro_axis_radps) w = 0.0f;
    out.valid = true;
    ++reads;
    return app::Status::kOk;
  }
};

}  // namespace tn::test
