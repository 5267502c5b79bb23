// Task bodies of the const task table (firmware/app/task_table.cpp). Each takes the App as `ctx`.
// Periodic tasks return false; the background calibration task returns true while work remains.
#pragma once

#include "firmware/app/tasks/hooks.hpp"

namespace tn::app::tasks {

/// The acquisition task's default source: a synthetic unit at rest, level (specific force -g on body z).
ImuSource& StationaryImuSource();
bool AccelGyroAcquisition(void* ctx);  ///< tasks/acquisition.cpp   (Propeller: H48C/LISY300 sampling COG)
bool ArrayDecoder(void* ctx);          ///< tasks/array_decoder.cpp (Propeller: accelerometer-array decoder COG)
bool Mechanization(void* ctx);         ///< tasks/mechanization.cpp (Propeller: strapdown mechanization COG)
bool Magnetometer(void* ctx);          ///< tasks/magnetometer.cpp  (Propeller: HMC5883L COG)
bool Gps(void* ctx);                   ///< tasks/gps.cpp           (Propeller: PMB-648 NMEA COG)
bool AirData(void* ctx);               ///< tasks/air_data.cpp      (Propeller: SCP1000/MPXV7002DP/SHT11 COG)
bool ConsoleTask(void* ctx);           ///< tasks/console_task.cpp  (Propeller: serial terminal COG)
bool Telemetry(void* ctx);             ///< tasks/telemetry.cpp     (NMEA 0183 / MAVLink 2 output; new)
bool CalibrationOptimizer(void* ctx);  ///< tasks/calibration.cpp   (Propeller: calibration COG), background

}  // namespace tn::app::tasks
