// Board main: platform init, the shared application with its navigation hooks, and the idle loop (sleep until
// the next interrupt). The stm32f405 image reads the real sensors (BoardFeed, TETRANAV_BOARD_SENSORS); the
// QEMU image, whose machine models no sensors, runs the same navigation on the stationary synthetic feed.
#include "firmware/app/app.hpp"
#include "firmware/app/memory_placement.hpp"
#include "firmware/app/nav/nav_system.hpp"
#include "firmware/app/telemetry/output.hpp"
#include "firmware/boards/stm32f405/board.hpp"
#include "firmware/boards/stm32f405/stack_paint.hpp"
#if defined(TETRANAV_BOARD_SENSORS)
#include "firmware/boards/stm32f405/buses/board_sensors.hpp"
#include "firmware/boards/stm32f405/feed/board_feed.hpp"
#else
#include "firmware/app/nav/stationary_feed.hpp"
#endif

int main() {
  tn::board::Init();
  tn::board::InstallStackProbe();
  // Constructed after Init (the platform objects exist); static storage, not stack, and no heap.
  TN_CCM_BSS static tn::app::App app(tn::app::Platform{tn::board::PlatformName(), tn::board::SystemClock(),
                                            tn::board::Cycles(), tn::board::ConsoleUsart(),
                                            &tn::board::StorageSlot(0), &tn::board::StorageSlot(1), true});
#if defined(TETRANAV_BOARD_SENSORS)
  static tn::board::BoardSensors sensors(tn::board::SystemClock());
  static tn::board::BoardFeed feed(sensors, tn::board::SystemClock(), &tn::board::StartGpsUsart(4800));
  static_cast<void>(feed.Init());
#else
  static tn::app::nav::StationaryFeed feed;
#endif
  TN_CCM_BSS static tn::app::nav::NavSystem nav(feed);  // CCM on the board (no DMA touches it)
  static_cast<void>(nav.Install(app));  // on failure the App keeps its built-in default hooks
  tn::app::telemetry::SetPort(app, &tn::board::TelemetryUsart());  // OUTPUT NMEA|MAVLINK (docs/telemetry.md)
  app.Start();
  for (;;) {
    const std::uint64_t tick = tn::board::WakeTicks();
    while (app.Poll()) {
    }
    tn::board::Idle(tick);
  }
}
