// The application shared by the board image, the QEMU image and tetranav-sim: one task table, one scheduler,
// one console. A platform (board main, host_sim) builds the Platform with its interface implementations and
// calls App::Start() then App::Poll() from its main loop.
#pragma once

#include <cstddef>
#include <cstdint>

#include "drivers/bus/interfaces.hpp"
#include "firmware/app/console.hpp"
#include "firmware/app/format.hpp"
#include "firmware/app/scheduler.hpp"
#include "firmware/app/tasks/hooks.hpp"

namespace tn::app {

class SettingsWriter;
struct Services;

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

/// TextOut into a Uart. Bytes that do not fit the transmit buffer are dropped and counted (a console task
/// never blocks the 200 Hz chain waiting for the line).
class UartTextOut final : public TextOut {
 public:
  explicit UartTextOut(drivers::Uart& uart) : uart_(uart) {}
  std::uint32_t Dropped() const { return dropped_; }

 private:
  void DoWrite(const char* data, std::size_t len) override;
  drivers::Uart& uart_;
  std::uint32_t dropped_ = 0;
};

/// The const task table (firmware/app/task_table.cpp), in priority order.
extern const TaskSpec kTaskTable[];
extern const std::size_t kTaskCount;

/// Firmware version string ("0.1.0").
const char* VersionString();

class App {
 public:
  /// `services`: the unit's services (firmware/app/services.hpp), built by the same owner and outliving the
  /// App.
  App(const Platform& platform, Services& services);

  /// Prints the banner and task table, starts the scheduler, then prints READY.
  void Start();
  /// One scheduler step (see Scheduler::Poll); false when idle.
  bool Poll() { return scheduler_.Poll(); }

  const Platform& platform() const { return platform_; }
  Scheduler& scheduler() { return scheduler_; }
  const Scheduler& scheduler() const { return scheduler_; }
  Console& console() { return console_; }
  TextOut& out() { return out_; }
  UartTextOut& uart_out() { return out_; }
  AppHooks& hooks() { return hooks_; }
  AppData& data() { return data_; }
  /// The services of this unit (SELF_CALIBRATE session, recorder, ...): the commands reach them through here.
  Services& services() { return services_; }
  const Services& services() const { return services_; }

  /// Prints the task table (name, rate, budget) as shown at boot.
  void PrintTaskTable(TextOut& out) const;
  /// Prints the STATUS report.
  void PrintStatus(TextOut& out) const;

 private:
  Platform platform_;
  UartTextOut out_;
  Scheduler scheduler_;
  Console console_;
  AppHooks hooks_;
  AppData data_;
  Services& services_;
};

}  // namespace tn::app
