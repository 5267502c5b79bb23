// The application shared by the board image, the QEMU image and tetranav-sim: one task table, one scheduler,
// one console. A platform (board main, host_sim) builds the Platform with its interface implementations and
// calls App::Start() then App::Poll() from its main loop. The App is the composition root of the unit, as
// `main` owns the Platform and the Services: it hands its parts (navigation, calibration, recording,
// telemetry, the front end) the UnitContext (unit_context.hpp) and the console commands a CommandUnit
// (console.hpp), so none of them includes this header; only the task bodies, which run the parts from the
// scheduler, sit above it (docs/architecture.md, "Inside firmware/app").
#pragma once

#include <cstddef>
#include <cstdint>

#include "drivers/bus/interfaces.hpp"
#include "firmware/app/console.hpp"
#include "firmware/app/format.hpp"
#include "firmware/app/hooks.hpp"
#include "firmware/app/platform.hpp"
#include "firmware/app/scheduler.hpp"
#include "firmware/app/unit_context.hpp"

namespace tn::app {

struct Services;

/// TextOut into a Uart. Bytes that do not fit the transmit buffer are dropped and counted in `dropped` (a
/// console task never blocks the 200 Hz chain waiting for the line; STATUS shows the count).
class UartTextOut final : public TextOut {
 public:
  UartTextOut(drivers::Uart& uart, std::uint32_t& dropped) : uart_(uart), dropped_(dropped) {}
  std::uint32_t Dropped() const { return dropped_; }

 private:
  void DoWrite(const char* data, std::size_t len) override;
  drivers::Uart& uart_;
  std::uint32_t& dropped_;
};

/// The const task table (firmware/app/task_table.cpp), in priority order.
extern const TaskSpec kTaskTable[];
extern const std::size_t kTaskCount;

class App {
 public:
  /// `services`: the unit's services (firmware/app/services.hpp), built by the same owner and outliving the
  /// App.
  App(const Platform& platform, Services& services);
  App(const App&) = delete;
  App& operator=(const App&) = delete;

  /// Prints the banner and task table, starts the scheduler, then prints READY.
  void Start();
  /// One scheduler step (see Scheduler::Poll); false when idle.
  bool Poll() { return scheduler_.Poll(); }

  const Platform& platform() const { return unit_.platform; }
  Scheduler& scheduler() { return scheduler_; }
  const Scheduler& scheduler() const { return scheduler_; }
  Console& console() { return console_; }
  TextOut& out() { return out_; }
  UartTextOut& uart_out() { return out_; }
  AppHooks& hooks() { return hooks_; }
  AppData& data() { return data_; }
  /// The services of this unit (SELF_CALIBRATE session, recorder, ...): the tasks reach them through here,
  /// the commands through their CommandContext.
  Services& services() { return services_; }
  const Services& services() const { return services_; }
  /// The context the parts take (unit_context.hpp). An App stands for its unit wherever a part asks for the
  /// context (the tasks and the tests pass the App; the commands get it in their CommandContext).
  UnitContext& unit() { return unit_; }
  operator UnitContext&() { return unit_; }  // NOLINT(google-explicit-constructor): the App is its unit

 private:
  /// The context the parts take: the Platform (by value) and references into the members below and
  /// services_ (bound before those are built; nothing reads them until Start).
  UnitContext unit_;
  UartTextOut out_;
  Scheduler scheduler_;
  Console console_;
  AppHooks hooks_;
  AppData data_;
  Services& services_;
};

}  // namespace tn::app
