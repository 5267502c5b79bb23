// Release rates of the task table (firmware/app/task_table.cpp builds its rows from these), for the glue that
// needs to know how often a task runs: recording headers, sample periods, nominal time steps. Change a rate
// here and every user follows. Pure math/ and calib/ never see them: they take dt_s with each sample.
#pragma once

#include <cstdint>

namespace tn::app {

inline constexpr std::uint32_t kImuRate_hz = 200;  ///< accel_gyro -> array_decoder -> mechanization chain
inline constexpr std::uint32_t kMagRate_hz = 50;   ///< magnetometer task
inline constexpr std::uint32_t kGpsRate_hz = 20;   ///< gps task (NMEA sentences from the feed)
inline constexpr std::uint32_t kAirRate_hz = 25;   ///< air_data task
inline constexpr std::uint32_t kConsoleRate_hz = 50;
inline constexpr std::uint32_t kTelemetryRate_hz = 50;

inline constexpr std::uint32_t kImuPeriod_us = 1000000u / kImuRate_hz;     ///< 5000 us
inline constexpr float kImuDt_s = 1.0f / static_cast<float>(kImuRate_hz);  ///< nominal IMU step, 0.005 s

/// The nominal IMU step in the caller's precision (1 / kImuRate_hz rounded once; kImuDt_s for float).
template <typename T>
constexpr T ImuDt_s() {
  return T(1) / static_cast<T>(kImuRate_hz);
}

}  // namespace tn::app
