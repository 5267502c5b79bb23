// OUTPUT command, stored settings and the bounded queue (firmware/app/telemetry/output.hpp) on the host App.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "drivers/nmea/nmea.hpp"
#include "firmware/app/calibration/calibration_set.hpp"
#include "firmware/app/nav/nav_system.hpp"
#include "firmware/app/nav/stationary_feed.hpp"
#include "firmware/app/record_store.hpp"
#include "firmware/app/telemetry/output.hpp"
#include "tests/support/host_app_rig.hpp"

namespace tel = tn::app::telemetry;

namespace {

// A port that takes at most `per_call` bytes per Write and keeps them (0: a blocked line).
class SlowPort final : public tn::drivers::Uart {
 public:
  explicit SlowPort(std::size_t per_call) : per_call_(per_call) {}
  std::string bytes;

 private:
  std::size_t DoWrite(const std::uint8_t* d, std::size_t len) override {
    const std::size_t n = len < per_call_ ? len : per_call_;
    bytes.append(reinterpret_cast<const char*>(d), n);
    return n;
  }
  std::size_t DoRead(std::uint8_t*, std::size_t) override { return 0; }
  tn::drivers::Status DoSetBaud(std::uint32_t) override { return tn::drivers::Status::kOk; }
  std::size_t per_call_;
};

}  // namespace

TEST(TelemetryOutput, CommandValidatesAndStores) {
  tn::test::HostAppRig rig;
  rig.app.Start();
  EXPECT_NE(rig.Execute("OUTPUT").find("telemetry OFF"), std::string::npos);
  EXPECT_NE(rig.Execute("OUTPUT NMEA 11").find("ERROR OUTPUT: rate_hz must be 1..10"), std::string::npos);
  EXPECT_NE(rig.Execute("OUTPUT MAVLINK 0").find("ERROR"), std::string::npos);
  EXPECT_NE(rig.Execute("OUTPUT MAVLINK x").find("ERROR"), std::string::npos);
  EXPECT_NE(rig.Execute("OUTPUT SERIAL").find("ERROR"), std::string::npos);
  EXPECT_NE(rig.Execute("OUTPUT OFF 5").find("ERROR"), std::string::npos);
  EXPECT_EQ(tel::OutputFor(rig.app).settings().profile, tel::Profile::kOff);  // nothing changed
  EXPECT_EQ(tn::app::calibration::StoredSequence(rig.app), 0u);               // nothing stored
  EXPECT_NE(rig.Execute("output mavlink").find("OUTPUT MAVLINK 10 Hz stored"), std::string::npos);
  EXPECT_NE(rig.Execute("OUTPUT NMEA 2").find("OUTPUT NMEA 2 Hz stored"), std::string::npos);
  EXPECT_NE(rig.Execute("STATUS").find("telemetry NMEA 2 Hz port none"), std::string::npos);
}

TEST(TelemetryOutput, SettingsSurviveAResetAndTheCalibration) {
  tn::test::HostAppRig rig;
  rig.app.Start();
  ASSERT_NE(rig.Execute("OUTPUT MAVLINK 25").find("stored"), std::string::npos);
  // The calibration saved later keeps the output setting, and the output setting kept the calibration.
  tn::app::calibration::CalibrationSet set;
  set.valid_mask = 1u << tn::app::calibration::kGyro;
  set.model[tn::app::calibration::kGyro].bias(2) = 0.01f;
  ASSERT_EQ(tn::app::calibration::SaveAndActivate(rig.app, set), tn::app::Status::kOk);
  // A new unit on the same storage (a reset) loads both.
  tn::app::OwnedServices again_services;
  tn::app::App again(tn::app::Platform{"host-sim", rig.clock, rig.cycles, rig.uart, &rig.a, &rig.b, false},
                     again_services.services);
  EXPECT_EQ(tel::OutputFor(again).settings().profile, tel::Profile::kMavlink);
  EXPECT_EQ(tel::OutputFor(again).settings().rate_hz, 25u);
  EXPECT_EQ(tn::app::calibration::Active(again).valid_mask, 1u << tn::app::calibration::kGyro);
  EXPECT_FLOAT_EQ(tn::app::calibration::Active(again).model[tn::app::calibration::kGyro].bias(2), 0.01f);
}

TEST(TelemetryOutput, UndecodableRecordNeverReplacesTheRecordInUse) {
  tn::test::HostAppRig rig;
  rig.app.Start();
  ASSERT_NE(rig.Execute("OUTPUT NMEA 5").find("stored"), std::string::npos);
  // GIVEN a newer record behind a valid CRC that this firmware cannot decode (a wrong version), written to
  // the other slot: the NMEA record stays the one in use (docs/formats.md, stored settings).
  std::uint8_t bad[tn::app::calibration::kRecordSize] = {};
  bad[0] = 'T';
  tn::app::RecordStore store(rig.a, rig.b);
  ASSERT_EQ(store.Save(bad, sizeof bad), tn::app::Status::kOk);
  const std::vector<std::uint8_t> a(rig.a.raw(), rig.a.raw() + 1024), b(rig.b.raw(), rig.b.raw() + 1024);
  // WHEN the profile is changed, THEN the save replaces the undecodable record, never the one in use.
  const std::string out = rig.Execute("OUTPUT MAVLINK 5");
  EXPECT_NE(out.find("stored"), std::string::npos) << out;
  const bool a_same = std::vector<std::uint8_t>(rig.a.raw(), rig.a.raw() + 1024) == a;
  const bool b_same = std::vector<std::uint8_t>(rig.b.raw(), rig.b.raw() + 1024) == b;
  EXPECT_NE(a_same, b_same);  // exactly one slot written
  std::uint8_t rec[tn::app::calibration::kRecordSize + tn::app::calibration::kMaxTailSize];
  std::size_t len = 0;
  ASSERT_EQ(store.Load(rec, sizeof rec, len), tn::app::Status::kOk);  // the newest record now decodes
  tn::app::calibration::CalibrationSet set;
  EXPECT_TRUE(tn::app::calibration::DecodeRecord(rec, tn::app::calibration::kRecordSize, set));
  EXPECT_EQ(tel::OutputFor(rig.app).settings().profile, tel::Profile::kMavlink);
}

TEST(TelemetryOutput, BoundedQueueKeepsSentencesWhole) {
  tn::test::HostAppRig rig;
  tn::app::nav::StationaryFeed feed;
  tn::app::nav::NavSystem nav(feed);
  ASSERT_EQ(nav.Install(rig.app), tn::app::Status::kOk);
  SlowPort slow(7);  // 7 bytes per 20 ms task run: 350 B/s, far below the 10 Hz NMEA set
  tel::SetPort(rig.app, &slow);
  rig.app.Start();
  ASSERT_NE(rig.Execute("OUTPUT NMEA 10").find("stored"), std::string::npos);
  rig.RunTo(40000000);  // 40 s: aligned, with the stationary feed's GPS fix
  const tel::OutputCounters& c = tel::OutputFor(rig.app).counters();
  EXPECT_GT(c.dropped_bytes, 0u);
  EXPECT_GT(c.dropped_messages, 0u);
  EXPECT_LE(tel::OutputFor(rig.app).Queued(), tel::kQueueBytes + 64);
  EXPECT_EQ(c.sent_bytes, slow.bytes.size());
  // What left the unit is a sequence of complete sentences with good checksums (none cut by a drop).
  std::size_t start = 0, good = 0;
  for (std::size_t eol; (eol = slow.bytes.find("\r\n", start)) != std::string::npos; start = eol + 2) {
    tn::drivers::nmea::Sentence s;
    const auto e = tn::drivers::nmea::ParseSentence(slow.bytes.c_str() + start, eol - start, s);
    EXPECT_TRUE(e == tn::drivers::nmea::ParseError::kOk || e == tn::drivers::nmea::ParseError::kUnsupported)
        << slow.bytes.substr(start, eol - start);
    ++good;
  }
  EXPECT_GT(good, 100u);
  const std::string status = rig.Execute("STATUS");
  EXPECT_NE(status.find("dropped_bytes " + std::to_string(c.dropped_bytes)), std::string::npos) << status;
  // The 200 Hz chain never missed a deadline while the line was saturated.
  for (std::size_t i = 0; i < rig.app.scheduler().TaskCount(); ++i)
    EXPECT_EQ(rig.app.scheduler().Stats(i).misses, 0u);
}
