// The whole App (real task table and scheduler) on a stepped clock, with a capturing UART and two RAM record
// slots: the one App test rig of tests/firmware (console, SELF_CALIBRATE, RECORD, record fallback, STATUS
// faults). tests/support/host_app_rig.hpp is the same App on the host's simulated platform (stdio UART).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "firmware/app/app.hpp"
#include "firmware/app/ram_storage.hpp"
#include "firmware/app/services.hpp"

namespace tn::test {

/// A UART that keeps what the App sends (tx) and feeds it what a test types (rx).
class CaptureUart final : public drivers::Uart {
 public:
  std::string tx;
  std::string rx;
  std::size_t max_per_write = static_cast<std::size_t>(-1);  // bytes accepted per Write (link-speed model)
  drivers::UartRxErrors rx_errors;  // receive errors the port reports (as a USART driver counts them)

 private:
  std::size_t DoWrite(const std::uint8_t* d, std::size_t n) override {
    const std::size_t k = n < max_per_write ? n : max_per_write;
    tx.append(reinterpret_cast<const char*>(d), k);
    return k;
  }
  std::size_t DoRead(std::uint8_t* out, std::size_t max) override {
    const std::size_t n = rx.size() < max ? rx.size() : max;
    for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<std::uint8_t>(rx[i]);
    rx.erase(0, n);
    return n;
  }
  drivers::Status DoSetBaud(std::uint32_t) override { return drivers::Status::kOk; }
  std::uint32_t DoErrorCount() const override {
    return rx_errors.overruns + rx_errors.line_errors + rx_errors.ring_dropped;
  }
  drivers::UartRxErrors DoRxErrors() const override { return rx_errors; }
};

/// A clock the test steps by hand.
class StepClock final : public drivers::Clock {
 public:
  std::uint64_t now_us = 0;

 private:
  std::uint64_t DoNowUs() const override { return now_us; }
  void DoDelayUs(std::uint32_t us) override { now_us += us; }
};

/// Execution time = simulated time (a task costs what it advances the clock by).
class UsCounter final : public drivers::CycleCounter {
 public:
  explicit UsCounter(const StepClock& c) : c_(c) {}

 private:
  std::uint32_t DoNow() const override { return static_cast<std::uint32_t>(c_.NowUs()); }
  std::uint32_t DoHz() const override { return 1000000u; }
  const StepClock& c_;
};

/// The App on a StepClock; not started (call app.Start(), or use a rig that does). kSlotBytes: each record
/// slot.
template <std::size_t kSlotBytes = 1024>
struct AppRig {
  StepClock clock;
  UsCounter counter{clock};
  CaptureUart uart;
  app::RamStorage<kSlotBytes> a, b;
  app::OwnedServices owned;  // the unit's services (SELF_CALIBRATE, RECORD, ...): owned.services
  app::App app{app::Platform{"test-rig", clock, counter, uart, &a, &b, false}, owned.services};

  AppRig() = default;
  AppRig(const AppRig&) = delete;
  AppRig& operator=(const AppRig&) = delete;

  /// Types `text` and lets the console task pick it up (runs the scheduler for run_us); returns what was
  /// sent.
  std::string Type(const std::string& text, std::uint64_t run_us = 40000) {
    uart.tx.clear();
    uart.rx += text;
    RunFor(run_us);
    return uart.tx;
  }
  /// Polls the App until idle, then steps the clock 1 ms, for `us`.
  void RunFor(std::uint64_t us) { RunTo(clock.now_us + us); }
  void RunTo(std::uint64_t end_us) {
    while (clock.now_us < end_us) {
      while (app.Poll()) {
      }
      clock.now_us += 1000;
    }
  }
  /// Runs one console command line at once (Console::Execute) and returns what it printed.
  std::string Execute(const char* line) {
    uart.tx.clear();
    app.console().Execute(line);
    return uart.tx;
  }
  const app::TaskStats& Stats(const char* name) const {
    for (std::size_t i = 0; i < app.scheduler().TaskCount(); ++i) {
      if (std::string(app.scheduler().Spec(i).name) == name) return app.scheduler().Stats(i);
    }
    static app::TaskStats none;
    return none;
  }
};

}  // namespace tn::test
