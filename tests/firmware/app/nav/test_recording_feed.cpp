// The streamed recording feed of the QEMU replay image (app::nav::StreamedRecordingFeed: bounded queues fed
// block by block) against the host replay's in-memory feed (host::ReplayFeed): for the same calls on a
// synthetic drive (host_sim/synth_recording, an independent forward model) both serve the same samples, byte
// for byte, whatever the block boundaries; bad headers are refused with a reason.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "firmware/app/nav/recording_feed.hpp"
#include "host_sim/recording_io.hpp"
#include "host_sim/replay_feed.hpp"
#include "host_sim/synth_recording.hpp"

namespace {

using tn::app::nav::InertialFrame;

class MemorySource final : public tn::app::nav::ByteSource {
 public:
  MemorySource(const std::vector<std::uint8_t>& b, std::size_t chunk) : b_(b), chunk_(chunk) {}
  std::size_t Read(std::uint8_t* out, std::size_t cap) override {
    std::size_t n = b_.size() - pos_;
    if (n > cap) n = cap;
    if (n > chunk_) n = chunk_;
    std::memcpy(out, b_.data() + pos_, n);
    pos_ += n;
    return n;
  }

 private:
  const std::vector<std::uint8_t>& b_;
  std::size_t chunk_;
  std::size_t pos_ = 0;
};

struct Drive {
  tn::host::Recording rec;
  std::vector<std::uint8_t> bytes;
  Drive() {
    tn::host::SynthParams p;
    p.duration_s = 40.0;
    std::vector<tn::host::SynthTruth> truth;
    std::string err;
    EXPECT_TRUE(tn::host::GenerateSynthRecording(p, rec, truth, err)) << err;
    EXPECT_TRUE(tn::host::SerializeRecording(rec, bytes, err)) << err;
  }
};

const Drive& TheDrive() {
  static const Drive d;
  return d;
}

// Calls both feeds as the task table does (200 Hz inertial, 50 Hz mag, 20 Hz GPS, 25 Hz air) and compares.
void ExpectSameSamples(std::size_t chunk) {
  const Drive& d = TheDrive();
  tn::host::ReplayFeed host;
  std::string err;
  ASSERT_TRUE(host.Load(d.rec, err)) << err;
  MemorySource src(d.bytes, chunk);
  static tn::app::nav::StreamedRecordingFeed target;  // 20 KB: static, as on the target
  const char* why = "";
  ASSERT_EQ(target.Open(src, why), tn::app::Status::kOk) << why;
  EXPECT_FLOAT_EQ(target.Config().array_cube_side_m, host.Config().array_cube_side_m);
  EXPECT_EQ(target.Config().start_unix_s, host.Config().start_unix_s);
  std::size_t inertial = 0, nmea = 0, mag = 0, air = 0;
  for (std::uint64_t now = 0; now <= host.EndUs() + 5000; now += 1000) {
    if (now % 5000 == 0) {
      InertialFrame a{}, b{};
      const bool ha = host.ReadInertial(now, a), tb = target.ReadInertial(now, b);
      ASSERT_EQ(ha, tb) << now;
      if (ha) {
        ++inertial;
        ASSERT_EQ(std::memcmp(&a, &b, sizeof a), 0) << now;
      }
    }
    if (now % 20000 == 0) {
      tn::app::nav::MagFrame a, b;
      while (true) {
        const bool ha = host.ReadMag(now, a), tb = target.ReadMag(now, b);
        ASSERT_EQ(ha, tb) << now;
        if (!ha) break;
        ++mag;
        ASSERT_EQ(a.t_us, b.t_us);
        for (int k = 0; k < 3; ++k) ASSERT_EQ(a.mag_sensor_nt[k], b.mag_sensor_nt[k]);
      }
    }
    if (now % 50000 == 0) {
      for (;;) {
        char la[200], lb[200];
        std::uint64_t ta = 0, tb = 0;
        const std::size_t na = host.ReadNmea(now, la, sizeof la, ta),
                          nb = target.ReadNmea(now, lb, sizeof lb, tb);
        ASSERT_EQ(na, nb) << now;
        if (na == 0) break;
        ++nmea;
        ASSERT_EQ(std::string(la, na), std::string(lb, nb));
        ASSERT_EQ(ta, tb);
      }
    }
    if (now % 40000 == 0) {
      tn::app::nav::AirFrame a, b;
      tn::app::nav::HumidityFrame ha, hb;
      float ia = 0, ib = 0;
      while (host.ReadAir(now, a)) {
        ASSERT_TRUE(target.ReadAir(now, b));
        ASSERT_EQ(a.t_us, b.t_us);
        ASSERT_EQ(a.static_pa, b.static_pa);
        ASSERT_EQ(a.diff_pa, b.diff_pa);
        ASSERT_EQ(a.static_temp_c, b.static_temp_c);
        ++air;
      }
      EXPECT_FALSE(target.ReadAir(now, b));
      while (host.ReadHumidity(now, ha)) ASSERT_TRUE(target.ReadHumidity(now, hb));
      while (host.ReadImuTemp(now, ia)) {
        ASSERT_TRUE(target.ReadImuTemp(now, ib));
        ASSERT_EQ(ia, ib);
      }
    }
  }
  EXPECT_EQ(inertial, 8001u);  // 40 s at 200 Hz, t = 0 included
  EXPECT_GT(nmea, 100u);
  EXPECT_GT(mag, 1900u);
  EXPECT_EQ(air, 40u * d.rec.header.air_rate_hz + 1u);
  EXPECT_TRUE(target.Exhausted());
  EXPECT_EQ(target.stream_stats().dropped, 0u);
  EXPECT_EQ(target.scan_stats().crc_errors, 0u);
}

TEST(StreamedRecordingFeed, ServesWhatTheHostReplayServes) { ExpectSameSamples(1u << 20); }
TEST(StreamedRecordingFeed, BlockBoundariesDoNotMatter) { ExpectSameSamples(37); }

TEST(StreamedRecordingFeed, RefusesBadHeadersWithAReason) {
  std::vector<std::uint8_t> bytes = TheDrive().bytes;
  bytes[0] ^= 0xFF;  // magic
  MemorySource bad(bytes, 4096);
  static tn::app::nav::StreamedRecordingFeed feed;
  const char* why = "";
  EXPECT_EQ(feed.Open(bad, why), tn::app::Status::kDataLoss);
  EXPECT_NE(std::strstr(why, "magic"), nullptr) << why;
  std::vector<std::uint8_t> shortfile(TheDrive().bytes.begin(), TheDrive().bytes.begin() + 20);
  MemorySource trunc(shortfile, 4096);
  EXPECT_EQ(feed.Open(trunc, why), tn::app::Status::kDataLoss);
  InertialFrame f;
  EXPECT_FALSE(feed.ReadInertial(1000000, f));
}

}  // namespace
