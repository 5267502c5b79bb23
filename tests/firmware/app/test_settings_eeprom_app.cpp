// The application with its settings on the EEPROM: a save runs in the background task one
// bus transaction per slice and is reported when done; the next start loads it from the EEPROM; CAL SHOW
// reports the wear. With only the stalling internal flash, a save is refused while the unit navigates.
#include <gtest/gtest.h>

#include <string>

#include "drivers/eeprom24/eeprom24.hpp"
#include "firmware/app/app.hpp"
#include "firmware/app/calibration/calibration_set.hpp"
#include "firmware/app/nav/nav_system.hpp"
#include "firmware/app/nav/stationary_feed.hpp"
#include "firmware/app/ram_storage.hpp"
#include "firmware/app/settings_store.hpp"
#include "host_sim/models/eeprom24_model.hpp"
#include "tests/firmware/gyro_cal_set.hpp"
#include "tests/support/app_rig.hpp"

namespace cal = tn::app::calibration;
using tn::app::Status;

namespace {

struct EepromRig {
  tn::host::Eeprom24Model& chip;
  tn::drivers::Eeprom24 eeprom{chip, tn::drivers::Eeprom24Part::k24lc256};
  tn::app::SettingsWriter writer{eeprom, 1024};
  tn::test::StepClock clock;
  tn::test::UsCounter counter{clock};
  tn::test::CaptureUart uart;
  tn::app::OwnedServices owned;
  tn::app::App app;
  explicit EepromRig(tn::host::Eeprom24Model& m)
      : chip(m),
        app(tn::app::Platform{"test-rig", clock, counter, uart, &writer.slot_a(), &writer.slot_b(), false,
                              &writer, false},
            owned.services) {}
  void RunFor(std::uint64_t us) {
    const std::uint64_t end = clock.now_us + us;
    while (clock.now_us < end) {
      while (app.Poll()) {
      }
      clock.now_us += 1000;
      chip_clock().AdvanceUs(1000);  // the EEPROM's write cycle runs on the same time base
    }
  }
  tn::host::ModelClock& chip_clock();
  std::string Run(const char* line) {
    uart.tx.clear();
    app.console().Execute(line);
    return uart.tx;
  }
};

tn::host::ModelClock g_chip_clock;
tn::host::ModelClock& EepromRig::chip_clock() { return g_chip_clock; }

using tn::settings_test::GyroSet;

TEST(SettingsEepromApp, SaveRunsInTheBackgroundAndSurvivesARestart) {
  tn::host::Eeprom24Model chip(g_chip_clock, 32768, 64);
  {
    EepromRig r(chip);
    r.app.Start();
    EXPECT_NE(r.uart.tx.find("CAL store no record stored"), std::string::npos) << r.uart.tx;
    ASSERT_EQ(cal::SaveAndActivate(r.app, GyroSet(0.05f)), Status::kOk);  // returns at once
    EXPECT_TRUE(r.writer.Busy());
    EXPECT_EQ(chip.page_cycles[0], 0u);         // nothing written yet: the caller did not wait for the bus
    EXPECT_EQ(cal::StoredSequence(r.app), 1u);  // the record being written
    EXPECT_FLOAT_EQ(cal::Active(r.app).model[cal::kGyro].bias.x(), 0.05f);
    r.uart.tx.clear();
    r.RunFor(200000);
    EXPECT_FALSE(r.writer.Busy());
    // 16 + 492 bytes from address 0: 8 payload page writes and the header's = 9.
    EXPECT_NE(r.uart.tx.find("CAL store record 1 written (EEPROM, 9 page writes since start-up)\r\n"),
              std::string::npos)
        << r.uart.tx;
    const std::string show = r.Run("CAL SHOW");
    EXPECT_NE(show.find("CAL store using record 1 (slot A)"), std::string::npos) << show;
    EXPECT_NE(
        show.find("CAL wear eeprom: saves 1 -> 1 write cycles per slot page of 1000000 (0.0001 %); since "
                  "start-up: page writes 9"),
        std::string::npos)
        << show;
    EXPECT_TRUE(chip.violations.empty());
  }
  EepromRig again(chip);  // power cycle: a new App on the same chip
  again.app.Start();
  EXPECT_NE(again.uart.tx.find("CAL store using record 1 (slot A)"), std::string::npos) << again.uart.tx;
  EXPECT_FLOAT_EQ(cal::Active(again.app).model[cal::kGyro].bias.x(), 0.05f);
}

TEST(SettingsFlashFallback, NotWrittenWhileNavigating) {
  tn::test::StepClock clock;
  tn::test::UsCounter counter{clock};
  tn::test::CaptureUart uart;
  tn::app::RamStorage<1024> a, b;
  tn::app::OwnedServices owned;
  tn::app::App app{tn::app::Platform{"test-rig", clock, counter, uart, &a, &b, false, nullptr, true},
                   owned.services};
  tn::app::nav::StationaryFeed feed;
  tn::app::nav::NavSystem nav(feed);
  ASSERT_EQ(nav.Install(app), Status::kOk);
  app.Start();
  EXPECT_EQ(cal::SaveAndActivate(app, GyroSet(0.01f)), Status::kOk);  // still aligning: not navigating yet
  for (; clock.now_us < 40000000; clock.now_us += 1000) {
    while (app.Poll()) {
    }
  }
  ASSERT_TRUE(nav.state().aligned);
  EXPECT_EQ(cal::SaveAndActivate(app, GyroSet(0.02f)), Status::kBusy);  // would stall the 200 Hz tasks
  EXPECT_FLOAT_EQ(cal::Active(app).model[cal::kGyro].bias.x(), 0.01f);  // nothing changed
  EXPECT_EQ(cal::StoredSequence(app), 1u);
}

}  // namespace
