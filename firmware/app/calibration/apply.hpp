// Applying the stored calibration in the acquisition path: calibrated = k(T) A (raw - b(T)) per sensor
// (calib::Apply). One caller on the unit: the sensor front end (firmware/app/front_end.cpp), after it handed
// the raw reading to its observers: SensorFrontEnd::Imu (every accelerometer/gyro sample) and ::Mag.
// Uncalibrated sensors (no good fit stored) pass through unchanged, as does everything while a SELF_CALIBRATE
// session collects poses (it must see raw data). Cost: 15 multiply-adds per 3-axis sensor.
#pragma once

#include <cmath>

#include "firmware/app/calibration/calibration_set.hpp"
#include "firmware/app/hooks.hpp"

namespace tn::app::calibration {

/// Pure form: applies `set` to the four array accelerometers and the gyro triad of `raw` in place.
/// `temp_c`: IMU temperature [C], NaN when unknown (temperature terms are then not applied).
void ApplyImu(const CalibrationSet& set, ImuRaw& raw, float temp_c = NAN);
/// Pure form for the magnetometer (nT, in place).
void ApplyMag(const CalibrationSet& set, float mag_nt[3], float temp_c = NAN);

/// The same with `unit`'s active calibration (no-op while bypassed).
void ApplyImu(UnitContext& unit, ImuRaw& raw, float temp_c = NAN);
void ApplyMag(UnitContext& unit, float mag_nt[3], float temp_c = NAN);

}  // namespace tn::app::calibration
