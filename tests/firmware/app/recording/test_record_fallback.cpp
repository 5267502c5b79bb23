// A stored record that passes its CRC but does not decode (here: a record of a later record version, as a
// newer firmware would leave it) must not silently reset the calibration to identity: the other slot is
// tried, and the boot banner and CAL SHOW say so.
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "firmware/app/app.hpp"
#include "firmware/app/calibration/calibration_set.hpp"
#include "firmware/app/ram_storage.hpp"
#include "firmware/app/record_store.hpp"
#include "tests/firmware/gyro_cal_set.hpp"
#include "tests/support/app_rig.hpp"

namespace cal = tn::app::calibration;
using tn::app::Status;
using DriverStatus = tn::drivers::Status;  // the storage's own results

namespace {

using Rig = tn::test::AppRig<1024>;  // tests/support/app_rig.hpp

using tn::settings_test::GyroSet;

// Stores `set` as the next record, with its record-version field replaced by `version` (the store's CRC is
// computed over the changed bytes, so the record passes its CRC).
void StoreWithVersion(tn::app::RecordStore& store, const cal::CalibrationSet& set, std::uint16_t version) {
  std::uint8_t buf[cal::kRecordSize];
  ASSERT_TRUE(cal::EncodeRecord(set, buf, sizeof buf));
  buf[4] = static_cast<std::uint8_t>(version);
  buf[5] = static_cast<std::uint8_t>(version >> 8);
  ASSERT_EQ(store.Save(buf, sizeof buf), Status::kOk);
}

TEST(RecordFallback, UndecodableNewerRecordFallsBackToTheOtherSlot) {
  Rig r;
  tn::app::RecordStore store(r.a, r.b);
  StoreWithVersion(store, GyroSet(0.01f), cal::kRecordVersion);      // record 1, slot A: this firmware's
  StoreWithVersion(store, GyroSet(0.02f), cal::kRecordVersion + 1);  // record 2, slot B: a later version
  ASSERT_EQ(store.NewestSequence(), 2u);

  r.app.Start();
  const std::string boot = r.uart.tx;
  EXPECT_NE(
      boot.find("CAL store record 2 (slot B) passes its CRC but cannot be decoded (record version 2, this "
                "firmware reads 1): using record 1 (slot A)\r\n"),
      std::string::npos)
      << boot;
  EXPECT_EQ(cal::Active(r.app).valid_mask, 1u << cal::kGyro);
  EXPECT_FLOAT_EQ(cal::Active(r.app).model[cal::kGyro].bias.x(), 0.01f);
  const std::string show = r.Execute("CAL SHOW");
  EXPECT_NE(show.find("passes its CRC but cannot be decoded"), std::string::npos) << show;
  EXPECT_NE(show.find("gyro calibrated poses 12"), std::string::npos) << show;

  // A new save replaces the undecodable record (slot B), never the one in use; its sequence is above both.
  ASSERT_EQ(cal::SaveAndActivate(r.app, GyroSet(0.03f)), Status::kOk);
  EXPECT_EQ(store.NewestSequence(), 3u);
  EXPECT_NE(r.Execute("CAL SHOW").find("CAL store using record 3 (slot B)\r\n"), std::string::npos);
  ASSERT_EQ(cal::Reload(r.app), Status::kOk);
  EXPECT_FLOAT_EQ(cal::Active(r.app).model[cal::kGyro].bias.x(), 0.03f);
}

TEST(RecordFallback, NoDecodableRecordSaysSoAndKeepsIdentity) {
  Rig r;
  tn::app::RecordStore store(r.a, r.b);
  StoreWithVersion(store, GyroSet(0.02f), 7);
  r.app.Start();
  EXPECT_NE(
      r.uart.tx.find("CAL store record 1 (slot A) passes its CRC but cannot be decoded (record version 7, "
                     "this firmware reads 1): no usable record, identity calibration\r\n"),
      std::string::npos)
      << r.uart.tx;
  EXPECT_EQ(cal::Active(r.app).valid_mask, 0u);
  // The later-version record is kept when this firmware stores its own (slot B).
  ASSERT_EQ(cal::SaveAndActivate(r.app, GyroSet(0.04f)), Status::kOk);
  std::uint8_t hdr[20];
  ASSERT_EQ(r.a.Read(tn::app::RecordStore::kHeaderSize, hdr, sizeof hdr), DriverStatus::kOk);
  EXPECT_EQ(hdr[4], 7);  // still the version-7 record in slot A
}

TEST(RecordFallback, NormalBootNamesTheRecordInUse) {
  Rig r;
  r.app.Start();
  EXPECT_NE(r.uart.tx.find("CAL store no record stored, identity calibration\r\n"), std::string::npos)
      << r.uart.tx;
  ASSERT_EQ(cal::SaveAndActivate(r.app, GyroSet(0.01f)), Status::kOk);
  EXPECT_NE(r.Execute("CAL SHOW").find("CAL store using record 1 (slot A)\r\n"), std::string::npos);
}

}  // namespace
