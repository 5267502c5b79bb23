// A small stored calibration for the settings-store tests: only the gyro model, with bias x = `bias_x` rad/s.
#pragma once

#include "firmware/app/calibration/calibration_set.hpp"

namespace tn::settings_test {

inline app::calibration::CalibrationSet GyroSet(float bias_x) {
  namespace cal = app::calibration;
  cal::CalibrationSet set;
  set.model[cal::kGyro].bias = calib::Vec3<float>(bias_x, 0.0f, 0.0f);
  set.valid_mask = 1u << cal::kGyro;
  set.poses[cal::kGyro] = 12;
  set.parameters[cal::kGyro] = 3;
  return set;
}

}  // namespace tn::settings_test
