// OUTPUT's words when the setting cannot be stored: a record that cannot be read is never overwritten, and
// the console says "corrupt data", as docs/telemetry.md writes it.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>

#include "firmware/app/calibration/calibration_set.hpp"
#include "firmware/app/record_store.hpp"
#include "firmware/app/telemetry/output.hpp"
#include "tests/support/host_app_rig.hpp"

namespace {

TEST(CmdOutputStatus, UnreadableRecordIsReportedAsCorruptDataAndKept) {
  tn::test::HostAppRig rig;
  rig.app.Start();
  // GIVEN the only stored record behind a valid CRC, in a form this firmware cannot decode (a wrong version)
  std::uint8_t bad[tn::app::calibration::kRecordSize] = {};
  bad[0] = 'T';
  tn::app::RecordStore store(rig.a, rig.b);
  ASSERT_EQ(store.Save(bad, sizeof bad), tn::app::Status::kOk);
  const std::string a(reinterpret_cast<const char*>(rig.a.raw()), 1024);
  const std::string b(reinterpret_cast<const char*>(rig.b.raw()), 1024);
  // WHEN the output is set, THEN it runs, is not stored, and the record is left as it was.
  const std::string out = rig.Execute("OUTPUT NMEA 5");
  EXPECT_NE(out.find("OUTPUT NMEA 5 Hz (active, not stored: corrupt data)"), std::string::npos) << out;
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(rig.a.raw()), 1024), a);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(rig.b.raw()), 1024), b);
  EXPECT_EQ(tn::app::telemetry::OutputFor(rig.app).settings().profile, tn::app::telemetry::Profile::kNmea);
}

}  // namespace
