// What one platform (board main, the QEMU images, tetranav-sim, the test rigs) hands the application: its
// interface implementations and a few facts. Built by the platform, it outlives the App and every part.
#pragma once

#include "drivers/bus/interfaces.hpp"

namespace tn::app {

class SettingsWriter;

/// Interfaces and facts one platform provides (all references outlive the App).
struct Platform {
  const char* name;               ///< "stm32f405", "qemu-netduinoplus2", "host-sim"
  drivers::Clock& clock;          ///< release times
  drivers::CycleCounter& cycles;  ///< execution times
  drivers::Uart& console_uart;    ///< console byte stream
  drivers::NvStorage* storage_a;  ///< record slot A (may be null)
  drivers::NvStorage* storage_b;  ///< record slot B (may be null)
  bool console_echo;              ///< echo typed characters (interactive terminals)
  /// Settings on an EEPROM (firmware/app/settings_store.hpp): saves run in the background and storage_a/b are
  /// its read views. Null: storage_a/b are written directly.
  SettingsWriter* settings_writer = nullptr;
  /// Writing storage_a/b stalls the CPU (the board's internal flash: 1-2 s per sector erase): they are then
  /// written only while the unit is not navigating (docs/calibration.md "Where the calibration is stored").
  bool storage_stalls_cpu = false;
};

}  // namespace tn::app
