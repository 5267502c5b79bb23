// What tnav calibrate's two sources share: tnav_calibrate.cpp (accel, mag, gyro; the subcommand) and
// tnav_calibrate_array.cpp (array, reached through RunCalibrateArray).
#pragma once

#include <cstdio>
#include <string>

namespace tn::host::tools {

/// `tnav calibrate array ...` (argv[1] == "array").
int RunCalibrateArray(int argc, char** argv);

namespace calibrate {

/// Prints "tnav calibrate: error: <msg>" on stderr; returns the exit code 2 (bad arguments).
inline int ArgError(const std::string& msg) {
  std::fprintf(stderr, "tnav calibrate: error: %s\n", msg.c_str());
  return 2;
}
/// The same for bad data or an unusable fit: exit code 1.
inline int DataError(const std::string& msg) {
  std::fprintf(stderr, "tnav calibrate: error: %s\n", msg.c_str());
  return 1;
}

}  // namespace calibrate
}  // namespace tn::host::tools
