// RECORD: the console UART switches into the docs/formats.md binary stream. A scripted acquisition source
// logs every sample it hands out; the captured bytes are parsed with the tolerant reader
// (tn::drivers::recording::NextFrame) and must reproduce that input exactly, while the 200 Hz tasks keep
// every deadline.
#include <gtest/gtest.h>

#include <cstring>

#include "drivers/recording/format.hpp"
#include "firmware/app/recording/recorder.hpp"
#include "firmware/app/services.hpp"
#include "tests/firmware/selfcal_rig.hpp"

namespace {

using namespace tn::selfcal_test;
namespace rec = tn::drivers::recording;

struct Sample {
  std::uint64_t t_us;
  tn::app::ImuRaw raw;
};

// Known sequence: every value depends on the sample index, sensor and axis.
class SequenceImu final : public tn::app::ImuSource {
 public:
  std::vector<Sample> log;
  tn::app::Status Read(std::uint64_t t_us, tn::app::ImuRaw& out) override {
    const float k = static_cast<float>(log.size());
    out.t_us = t_us;
    for (int s = 0; s < 4; ++s)
      for (int i = 0; i < 3; ++i)
        out.accel_sensor_mps2[s][i] = 0.001f * k + static_cast<float>(s) - 0.25f * i;
    for (int i = 0; i < 3; ++i) out.gyro_axis_radps[i] = -0.0005f * k + 0.1f * i;
    out.imu_temp_c = 25.0f + 0.001f * k;  // a warming plate
    out.valid = true;
    log.push_back({t_us, out});
    return tn::app::Status::kOk;
  }
};

class SequenceMag final : public tn::app::PeriodicHook {
 public:
  std::vector<std::pair<std::uint64_t, std::array<float, 3>>> log;
  tn::app::Status Step(tn::app::UnitContext& unit, std::uint64_t now_us) override {
    const float k = static_cast<float>(log.size());
    const std::array<float, 3> m = {20000.0f + k, -3000.0f - k, 41000.5f};
    FeedMag(unit, now_us, m.data());
    log.push_back({now_us, m});
    return tn::app::Status::kOk;
  }
};

struct Parsed {
  rec::FileHeader header;
  std::vector<rec::Frame> frames;
  rec::ScanStats stats;
  std::size_t start = 0;  // offset of the header in the capture
};

// Finds the header after the announcement line and scans every frame.
Parsed Parse(const std::string& tx) {
  Parsed p;
  const std::size_t at = tx.find(std::string(reinterpret_cast<const char*>(rec::kMagic), 5));
  EXPECT_NE(at, std::string::npos);
  if (at == std::string::npos) return p;
  p.start = at;
  const auto* data = reinterpret_cast<const std::uint8_t*>(tx.data());
  EXPECT_EQ(rec::DecodeHeader(data + at, tx.size() - at, p.header), rec::HeaderError::kOk);
  std::size_t pos = at + rec::kHeaderSize;
  rec::Frame f;
  while (rec::NextFrame(data, tx.size(), pos, true, f, p.stats)) p.frames.push_back(f);
  return p;
}

TEST(Record, StreamReproducesTheInputAnd200HzTasksKeepRunning) {
  Rig r;
  SequenceImu imu;
  SequenceMag mag;
  r.app.hooks().imu_source = &imu;
  r.app.hooks().magnetometer = &mag;
  r.RunFor(100000);
  const std::size_t log0 = imu.log.size();
  const std::size_t mag0 = mag.log.size();
  const std::string out = r.Type("RECORD 2 1\r", 3000000);
  ASSERT_EQ(out.rfind("RECORD 2 s at 200 Hz: binary stream follows, stop with Ctrl-C x3\r\n", 0), 0u) << out;
  const Parsed p = Parse(out);
  EXPECT_EQ(p.header.array_sensor_count, 4);
  EXPECT_EQ(p.header.accel_rate_hz, 200);
  EXPECT_NE(p.header.sensor_set & rec::kSensorAccelArray, 0u);
  EXPECT_NE(p.header.sensor_set & rec::kSensorGyro, 0u);
  EXPECT_EQ(p.header.calibration_id, 0u);
  EXPECT_EQ(p.stats.crc_errors + p.stats.bad_length + p.stats.truncated + p.stats.unknown_type, 0u);

  // Expected: every sample from the first one after the command until 2 s later (inclusive).
  std::vector<Sample> want;
  std::uint64_t t0 = 0;
  for (std::size_t i = log0; i < imu.log.size(); ++i) {
    if (want.empty() && imu.log[i].t_us < 40000 + 100000) continue;  // before the console ran the command
    if (want.empty()) t0 = imu.log[i].t_us;
    if (imu.log[i].t_us - t0 > 2000000) break;
    want.push_back(imu.log[i]);
  }
  std::vector<const rec::Frame*> arr, gyr, mags, ev, temps;
  for (const rec::Frame& f : p.frames) {
    if (f.type == rec::FrameType::kImuTemp) temps.push_back(&f);
    if (f.type == rec::FrameType::kAccelArray) arr.push_back(&f);
    if (f.type == rec::FrameType::kGyro) gyr.push_back(&f);
    if (f.type == rec::FrameType::kMag) mags.push_back(&f);
    if (f.type == rec::FrameType::kEvent) ev.push_back(&f);
  }
  ASSERT_EQ(arr.size(), 401u);
  ASSERT_EQ(gyr.size(), 401u);
  // The first recorded sample is the first one after the command: find its offset in the log.
  std::size_t first = log0;
  while (first < imu.log.size() && !(imu.log[first].raw.accel_sensor_mps2[0][0] == arr[0]->values[0]))
    ++first;
  ASSERT_LT(first, imu.log.size());
  t0 = imu.log[first].t_us;
  for (std::size_t k = 0; k < arr.size(); ++k) {
    const Sample& s = imu.log[first + k];
    EXPECT_EQ(arr[k]->t_us, s.t_us - t0) << k;
    EXPECT_EQ(arr[k]->value_count, 12);
    for (int j = 0; j < 12; ++j)
      EXPECT_EQ(arr[k]->values[j], s.raw.accel_sensor_mps2[j / 3][j % 3]) << k << " " << j;
    EXPECT_EQ(gyr[k]->t_us, s.t_us - t0);
    for (int j = 0; j < 3; ++j) EXPECT_EQ(gyr[k]->values[j], s.raw.gyro_axis_radps[j]) << k;
  }
  EXPECT_EQ(arr.back()->t_us, 2000000u);
  // The plate temperature: with the first sample, then once a second, each equal to its sample's reading.
  EXPECT_NE(p.header.sensor_set & rec::kSensorImuTemp, 0u);
  ASSERT_EQ(temps.size(), 3u);  // t = 0, 1 and 2 s
  for (std::size_t k = 0; k < temps.size(); ++k) {
    EXPECT_EQ(temps[k]->t_us, 1000000u * k);
    EXPECT_EQ(temps[k]->value_count, 1);
    EXPECT_EQ(temps[k]->values[0], imu.log[first + 200 * k].raw.imu_temp_c) << k;
  }
  // Magnetometer readings published during the recording (50 Hz: 100 in 2 s, give or take the edges).
  EXPECT_GE(mags.size(), 99u);
  EXPECT_LE(mags.size(), 101u);
  for (const rec::Frame* f : mags) {
    bool found = false;
    for (std::size_t i = mag0; i < mag.log.size(); ++i) {
      if (mag.log[i].first - t0 == f->t_us) {
        found = true;
        for (int j = 0; j < 3; ++j) EXPECT_EQ(f->values[j], mag.log[i].second[j]);
      }
    }
    EXPECT_TRUE(found) << f->t_us;
  }
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(std::string(ev[0]->text, ev[0]->text_len).rfind("RECORD end", 0), 0u);
  EXPECT_EQ(p.frames.back().type, rec::FrameType::kEvent);

  // Summary line after the stream, in text mode, with the frame and byte counts.
  const std::size_t done = out.find("\r\nRECORD done frames ");
  ASSERT_NE(done, std::string::npos);
  const std::uint32_t n_frames = static_cast<std::uint32_t>(p.frames.size());
  const std::size_t bin_bytes = done - p.start;
  EXPECT_NE(out.find("RECORD done frames " + std::to_string(n_frames) + " dropped 0 bytes " +
                     std::to_string(bin_bytes) + " seconds 2.000 time elapsed\r\n"),
            std::string::npos)
      << out.substr(done);
  EXPECT_FALSE(tn::app::recording::Active(r.app));
  EXPECT_EQ(r.app.hooks().imu_source, &imu);

  // 200 Hz chain: every release ran, no misses.
  EXPECT_EQ(r.Stats("accel_gyro").misses + r.Stats("array_decoder").misses + r.Stats("mechanization").misses,
            0u);
  EXPECT_EQ(r.Stats("accel_gyro").runs, imu.log.size());
  EXPECT_NEAR(static_cast<double>(imu.log.size() - log0), 3.0 * 200, 2.0);  // Type() ran 3 s

  // The console is back.
  EXPECT_NE(r.Type("VERSION\r").find("tetranav "), std::string::npos);
}

TEST(Record, StopSequenceEndsTheStream) {
  Rig r;
  SequenceImu imu;
  r.app.hooks().imu_source = &imu;
  r.Type("RECORD 100\r", 500000);
  ASSERT_TRUE(tn::app::recording::Active(r.app));
  r.uart.rx += "\x03\x03x\x03";  // interrupted: not a stop
  r.RunFor(100000);
  EXPECT_TRUE(tn::app::recording::Active(r.app));
  r.uart.rx += "\x03\x03\x03";
  r.RunFor(100000);
  EXPECT_FALSE(tn::app::recording::Active(r.app));
  const std::string all = r.uart.tx;  // everything since the command (RunFor appends)
  EXPECT_NE(all.find(" stopped by host\r\n"), std::string::npos);
  const Parsed p = Parse(all);
  EXPECT_EQ(p.stats.crc_errors + p.stats.bad_length + p.stats.truncated, 0u);
  const auto& sum = r.app.services().recorder.summary();
  EXPECT_EQ(sum.reason, tn::app::recording::StopReason::kStopSequence);
  EXPECT_EQ(sum.frames, p.frames.size());
  EXPECT_GT(sum.duration_us, 400000u);
  EXPECT_LT(sum.duration_us, 800000u);
  // Decimation 2 by default: 100 Hz.
  EXPECT_EQ(p.header.accel_rate_hz, 100);
  EXPECT_EQ(p.frames[1].t_us - p.frames[0].t_us, 0u);      // array + gyro of one cycle
  EXPECT_EQ(p.frames[2].type, rec::FrameType::kImuTemp);   // and the first plate temperature
  EXPECT_EQ(p.frames[3].t_us - p.frames[0].t_us, 10000u);  // every second cycle
  EXPECT_NE(r.Type("VERSION\r").find("tetranav "), std::string::npos);
}

TEST(Record, SlowLinkDropsWholeFramesOnly) {
  for (const std::uint32_t decimation : {1u, 2u}) {
    Rig r;
    SequenceImu imu;
    r.app.hooks().imu_source = &imu;
    r.RunFor(50000);
    r.uart.tx.clear();
    r.app.console().Execute(decimation == 1 ? "RECORD 2 1" : "RECORD 2 2");
    r.uart.max_per_write = 57;  // 115200 baud: 11.5 bytes per ms, 57 per 5 ms acquisition cycle
    r.RunFor(4000000);
    ASSERT_FALSE(tn::app::recording::Active(r.app));
    const Parsed p = Parse(r.uart.tx);
    const auto& sum = r.app.services().recorder.summary();
    EXPECT_EQ(p.stats.crc_errors + p.stats.bad_length + p.stats.truncated, 0u) << decimation;
    EXPECT_EQ(sum.frames, p.frames.size());
    const std::uint32_t cycles = decimation == 1 ? 401u : 201u;
    EXPECT_EQ(sum.frames + sum.dropped, 2 * cycles + 3 + 1) << decimation;  // + imu_temp at 0, 1, 2 s, + end
    if (decimation == 1) {
      EXPECT_GT(sum.dropped, 100u);  // 18.4 KB/s does not fit 11.5 KB/s
    } else {
      EXPECT_EQ(sum.dropped, 0u);  // 9.2 KB/s fits
    }
    EXPECT_EQ(r.Stats("accel_gyro").misses, 0u);
  }
}

TEST(Record, BadArgumentsAreRejected) {
  Rig r;
  tn::app::ImuSource* src = r.app.hooks().imu_source;
  for (const char* line : {"RECORD 0", "RECORD x", "RECORD 10 0", "RECORD 1 2 3", "RECORD 99999999",
                           "RECORD 5 201", "RECORD -1", "RECORD 1.5"}) {
    const std::string out = r.Type(std::string(line) + "\r");
    EXPECT_EQ(CountOf(out, "\r\n"), 1) << line << ": " << out;
    EXPECT_EQ(out.rfind("ERROR", 0), 0u) << line << ": " << out;
    EXPECT_FALSE(tn::app::recording::Active(r.app)) << line;
    EXPECT_EQ(r.app.hooks().imu_source, src) << line;
  }
  // Busy while a calibration session collects.
  r.Type("SELF_CALIBRATE GYRO\r");
  const std::string out = r.Type("RECORD 5\r");
  EXPECT_NE(out.find("ERROR RECORD: busy"), std::string::npos) << out;
  EXPECT_FALSE(tn::app::recording::Active(r.app));
  r.Type("SELF_CALIBRATE ABORT\r");
}

}  // namespace
