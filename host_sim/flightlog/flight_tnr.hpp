// A flight log re-encoded into the unit's own recording (`tnav log import FLIGHT --tnr OUT.tnr`): the logged
// motion and sensor noise as the unit's seed sensors would have delivered them (docs/formats.md "A flight as
// a recording" says what is measured and what is modelled). Streams the log (twice: once to choose the
// sources, once to encode); memory does not grow with its length.
#pragma once

#include <cstdint>
#include <string>

#include "firmware/app/task_rates.hpp"
#include "host_sim/flightlog/flight_import.hpp"
#include "host_sim/sensor_encode.hpp"

namespace tn::flightlog {

/// The unit's acquisition rate, to which the logged IMU is interpolated [Hz] (firmware/app/task_rates.hpp).
inline constexpr int kTnrImuRate_hz = static_cast<int>(tn::app::kImuRate_hz);
/// Cut-off of the first-order low-pass on the differenced logged rate that gives the angular acceleration of
/// the array's lever-arm term [Hz].
inline constexpr double kTnrAlphaCutoff_hz = 10.0;
/// Side of the cube of the synthesised tetrahedral array [m] (the unit's array, docs/accel_array.md).
inline constexpr double kTnrCubeSide_m = 0.1;

struct TnrResult {
  ImportResult sources;           // instances chosen, summary of the log
  std::uint64_t imu_samples = 0;  // 200 Hz sets written (array + gyro + triad)
  std::uint64_t mag_frames = 0, gps_fixes = 0, air_frames = 0;
  std::uint64_t imu_gaps = 0;  // logged IMU intervals longer than 0.05 s (interpolated across)
  tn::host::SensorQuantiser h48c, lisy300, hmc5883l, scp1000, mpxv7002;  // values encoded and clipped
  double t0_s = 0;  // log time of the recording's t = 0 (the first IMU record)
  double t1_s = 0;  // log time of the last 200 Hz set
};

/// Re-encodes the log at `path` into the recording `out_tnr` (written through tn::host::OutputFile: it
/// appears only when complete). `max_duration_s` > 0 keeps only the first that many seconds from the first
/// IMU record (0: the whole log). False with *err: the errors of ChooseImportSources (no IMU, a bad
/// --imu/--mag/--baro), an IMU instance without rates or increments, a write error.
bool ExportFlightTnr(const std::string& path, const std::string& out_tnr, const ImportOptions& opts,
                     double max_duration_s, TnrResult* result, std::string* err);

}  // namespace tn::flightlog
