// Board main: platform init, the shared application with its navigation hooks, and the idle loop (sleep until
// the next interrupt). The stm32f405 image reads the real sensors (BoardFeed, TETRANAV_BOARD_SENSORS); the
// QEMU image, whose machine models no sensors, runs the same navigation on the stationary synthetic feed.
#include "firmware/app/app.hpp"
#include "firmware/app/memory_placement.hpp"
#include "firmware/app/nav/array_filter_memory.hpp"
#include "firmware/app/nav/nav_system.hpp"
#include "firmware/app/services.hpp"
#include "firmware/app/settings_store.hpp"
#include "firmware/app/telemetry/output.hpp"
#include "firmware/boards/stm32f405/board.hpp"
#include "firmware/boards/stm32f405/stack_paint.hpp"
#if defined(TETRANAV_BOARD_SENSORS)
#include "firmware/boards/stm32f405/buses/board_sensors.hpp"
#include "firmware/boards/stm32f405/feed/board_feed.hpp"
#else
#include "firmware/app/nav/stationary_feed.hpp"
#endif

namespace {
constexpr std::size_t kSettingsSlotBytes = 1024;  // slot A at 0x0000, slot B at 0x0400 (16 pages each)
}  // namespace

int main() {
  tn::board::Init();
  // Constructed after Init (the platform objects exist); static storage, not stack, and no heap. This is the
  // unit: the services (SELF_CALIBRATE, RECORD, calibration, telemetry, ...) and the App in the main SRAM,
  // the SELF_CALIBRATE pose memory and the NavSystem in CCM (docs/architecture.md "Who owns what").
  TN_CCM_BSS static tn::app::calibration::PoseMemory pose_memory;
  static tn::app::Services services(pose_memory);
  services.stack_probe = tn::board::BoardStackProbe();
#if defined(TETRANAV_BOARD_SENSORS)
  static tn::board::BoardSensors sensors(tn::board::SystemClock());
  // Settings store: the 24LC256 on I2C1 (docs/wiring.md) when it answers; otherwise the internal flash
  // sectors, which stall the CPU while erasing and are therefore written only while the unit is not
  // navigating.
  static tn::drivers::Eeprom24 eeprom(sensors.i2c1, tn::drivers::Eeprom24Part::k24lc256);
  static tn::app::SettingsWriter settings(eeprom, kSettingsSlotBytes);
  std::uint8_t probe = 0;
  const bool have_eeprom = eeprom.Read(0, &probe, 1) == tn::drivers::Status::kOk;
  static tn::app::App app(tn::app::Platform{tn::board::PlatformName(), tn::board::SystemClock(),
                                            tn::board::Cycles(), tn::board::ConsoleUsart(),
                                            have_eeprom ? &settings.slot_a() : &tn::board::StorageSlot(0),
                                            have_eeprom ? &settings.slot_b() : &tn::board::StorageSlot(1),
                                            true, have_eeprom ? &settings : nullptr, !have_eeprom},
                          services);
  static tn::board::BoardFeed feed(sensors, tn::board::SystemClock(), &tn::board::StartGpsUsart(4800));
  static_cast<void>(feed.Init());
#else
  // QEMU: RAM slots (no stall, nothing survives a reset).
  static tn::app::App app(tn::app::Platform{tn::board::PlatformName(), tn::board::SystemClock(),
                                            tn::board::Cycles(), tn::board::ConsoleUsart(),
                                            &tn::board::StorageSlot(0), &tn::board::StorageSlot(1), true},
                          services);
  static tn::app::nav::StationaryFeed feed;
#endif
  static tn::app::nav::ArrayFilterMemory array_filter;  // main SRAM: CCM has no room left for it
  TN_CCM_BSS static tn::app::nav::NavSystem nav(feed, tn::app::nav::NavParams{},
                                                &array_filter);  // CCM on the board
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
