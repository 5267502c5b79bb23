// Task bodies of the const task table (firmware/app/task_table.cpp). Each takes the App as `ctx`.
// Periodic tasks return false; the background calibration task returns true while work remains.
#pragma once

#include "firmware/app/hooks.hpp"

namespace tn::app::tasks {

bool AccelGyroAcquisition(void* ctx);  ///< tasks/acquisition.cpp   (Propeller: H48C/LISY300 sampling COG)
bool ArrayDecoder(void* ctx);   ///< tasks/array_decoder.cpp (Propeller: accelerometer-array decoder COG)
bool Mechanization(void* ctx);  ///< tasks/mechanization.cpp (Propeller: strapdown mechanization COG)
/// tasks/sensor_task.cpp: the magnetometer, gps and air_data tasks, one body running the AppHooks member
/// `kHook` (Propeller: the HMC5883L, PMB-648 NMEA and SCP1000/MPXV7002DP/SHT11 COGs).
template <PeriodicHook* AppHooks::*kHook>
bool PeriodicSensor(void* ctx);
extern template bool PeriodicSensor<&AppHooks::magnetometer>(void* ctx);
extern template bool PeriodicSensor<&AppHooks::gps>(void* ctx);
extern template bool PeriodicSensor<&AppHooks::air_data>(void* ctx);
bool ConsoleTask(void* ctx);           ///< tasks/console_task.cpp  (Propeller: serial terminal COG)
bool Telemetry(void* ctx);             ///< tasks/telemetry.cpp     (NMEA 0183 / MAVLink 2 output; new)
bool CalibrationOptimizer(void* ctx);  ///< tasks/calibration.cpp   (Propeller: calibration COG), background

}  // namespace tn::app::tasks
