#include "firmware/app/app.hpp"

#include "firmware/app/calibration/calibration_set.hpp"
#include "firmware/app/services.hpp"

namespace tn::app {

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
      out_(platform.console_uart, data_.console_tx_dropped),
      scheduler_(kTaskTable, kTaskCount, platform.clock, platform.cycles, this),
      console_(out_, BuiltinCommands(), CommandUnit{&unit_, &services, &data_}, platform.console_echo),
      services_(services) {}

void App::Start() {
  out_.Line().Str("tetranav ").Str(VersionString()).Str(" on ").Str(unit_.platform.name).Line();
  out_.Str("cycle counter ").Uint(unit_.platform.cycles.HzValue()).Str(" Hz").Line();
  PrintTaskTable(scheduler_, out_);
  calibration::PrintStoreReport(*this, out_);  // which stored calibration is in use, or why none
  scheduler_.Start();
  console_.PrintReady();
}

}  // namespace tn::app
