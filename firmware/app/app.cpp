#include "firmware/app/app.hpp"

#include "firmware/app/calibration/calibration_set.hpp"
#include "firmware/app/services.hpp"

namespace tn::app {

#ifndef TETRANAV_VERSION
#define TETRANAV_VERSION "0.0.0"
#endif

const char* VersionString() { return TETRANAV_VERSION; }

void UartTextOut::DoWrite(const char* data, std::size_t len) {
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(data);
  const std::size_t n = uart_.Write(bytes, len);
  if (n < len) dropped_ += static_cast<std::uint32_t>(len - n);
}

App::App(const Platform& platform, Services& services)
    : unit_{platform,
            out_,
            hooks_,
            scheduler_,
            services.front_end,
            services.calibration,
            services.session,
            services.recorder,
            services.telemetry,
            services.nav},
      out_(platform.console_uart),
      scheduler_(kTaskTable, kTaskCount, platform.clock, platform.cycles, this),
      console_(out_, BuiltinCommands(), this, &services, platform.console_echo),
      services_(services) {}

void App::Start() {
  out_.Line().Str("tetranav ").Str(VersionString()).Str(" on ").Str(unit_.platform.name).Line();
  out_.Str("cycle counter ").Uint(unit_.platform.cycles.HzValue()).Str(" Hz").Line();
  PrintTaskTable(out_);
  calibration::PrintStoreReport(*this, out_);  // which stored calibration is in use, or why none
  scheduler_.Start();
  console_.PrintReady();
}

void App::PrintTaskTable(TextOut& out) const {
  out.Left("task", 16).Str(" rate_hz budget_us").Line();
  for (std::size_t i = 0; i < scheduler_.TaskCount(); ++i) {
    const TaskSpec& t = scheduler_.Spec(i);
    out.Left(t.name, 16);
    if (t.rate_hz == 0) {
      out.Str("      bg");
    } else {
      out.Uint(t.rate_hz, 8);
    }
    out.Uint(t.budget_us, 10).Line();
  }
}

void App::PrintStatus(TextOut& out) const {
  const Scheduler& s = scheduler_;
  const std::uint32_t hz = unit_.platform.cycles.HzValue();
  const auto to_us = [hz](std::uint64_t counts) {
    return hz == 0 ? 0.0f : static_cast<float>(counts) * (1.0e6f / static_cast<float>(hz));
  };
  out.Str("uptime_us ")
      .Uint(s.UptimeUs())
      .Str(" counter_us ")
      .Uint(s.CountsToUs(s.CounterTotal()))
      .Str(" cpu_load_pct ")
      .Fixed(static_cast<float>(s.LoadPermille()) * 0.1f, 1)
      .Str(" tx_dropped ")
      .Uint(out_.Dropped())
      .Line();
  out.Left("task", 14)
      .Str(" rate_hz meas_hz budget_us       runs   misses overruns  worst_us   mean_us load_pct")
      .Line();
  for (std::size_t i = 0; i < s.TaskCount(); ++i) {
    const TaskSpec& t = s.Spec(i);
    const TaskStats& st = s.Stats(i);
    out.Left(t.name, 14);
    if (t.rate_hz == 0) {
      out.Str("      bg");
    } else {
      out.Uint(t.rate_hz, 8);
    }
    out.Uint(st.window_runs, 8)
        .Uint(t.budget_us, 10)
        .Uint(st.runs, 11)
        .Uint(st.misses, 9)
        .Uint(st.overruns, 9)
        .Fixed(to_us(st.worst_counts), 2, 10)
        .Fixed(to_us(s.MeanCounts(i)), 2, 10)
        .Fixed(static_cast<float>(st.load_permille) * 0.1f, 1, 9)
        .Line();
  }
}

}  // namespace tn::app
