// The recording is read as a stream (memory bounded by design, a bad CSV rejected
// at its first line without reading the rest), a concatenated or restarted recording is detected and refused
// by the replay, and a header with one or two flipped bits is repaired instead of rejecting the whole file.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "drivers/recording/crc32.hpp"
#include "drivers/recording/format.hpp"
#include "host_sim/recording_io.hpp"
#include "host_sim/replay_feed.hpp"
#include "host_sim/synth_recording.hpp"
#include "tests/host_sim/tool_run.hpp"

namespace {

namespace rec = tn::drivers::recording;

const std::string kTnav = std::string(TETRANAV_BIN_DIR) + "/tnav";
const std::string kSim = std::string(TETRANAV_BIN_DIR) + "/tetranav-sim";

tn::host::Recording Synth(double seconds) {
  tn::host::SynthParams p;
  p.duration_s = seconds;
  tn::host::Recording r;
  std::vector<tn::host::SynthTruth> truth;
  std::string err;
  EXPECT_TRUE(tn::host::GenerateSynthRecording(p, r, truth, err)) << err;
  return r;
}

std::vector<std::uint8_t> Bytes(const tn::host::Recording& r) {
  std::vector<std::uint8_t> b;
  std::string err;
  EXPECT_TRUE(tn::host::SerializeRecording(r, b, err)) << err;
  return b;
}

void WriteBytes(const std::string& path, const std::vector<std::uint8_t>& b) {
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

// --- item 10: header repair
// ---------------------------------------------------------------------------------

TEST(HeaderRepair, EverySingleBitFlipIsRepaired) {
  rec::FileHeader h;
  h.sensor_set = 0xFB;
  h.array_sensor_count = 4;
  h.array_cube_side_m = 0.1f;
  h.accel_rate_hz = h.gyro_rate_hz = 100;
  h.gps_baud = 4800;
  h.start_unix_s = 1780308000u;
  std::strcpy(h.description, "flight 7");
  std::uint8_t good[rec::kHeaderSize];
  ASSERT_TRUE(rec::EncodeHeader(h, good, sizeof good));
  for (std::size_t bit = 0; bit < rec::kHeaderSize * 8; ++bit) {
    std::uint8_t b[rec::kHeaderSize];
    std::memcpy(b, good, sizeof b);
    b[bit / 8] = static_cast<std::uint8_t>(b[bit / 8] ^ (1u << (bit % 8)));
    rec::FileHeader out;
    EXPECT_NE(rec::DecodeHeader(b, sizeof b, out), rec::HeaderError::kOk) << bit;  // the damage is seen
    ASSERT_EQ(rec::RepairHeader(b), 1) << "bit " << bit;
    EXPECT_EQ(std::memcmp(b, good, sizeof b), 0) << "bit " << bit;
  }
  std::uint8_t intact[rec::kHeaderSize];
  std::memcpy(intact, good, sizeof intact);
  EXPECT_EQ(rec::RepairHeader(intact), 0);
}

TEST(HeaderRepair, TwoBitFlipsAreRepairedThreeAreNotTakenForGood) {
  rec::FileHeader h;
  h.array_sensor_count = 4;
  h.array_cube_side_m = 0.1f;
  std::uint8_t good[rec::kHeaderSize];
  ASSERT_TRUE(rec::EncodeHeader(h, good, sizeof good));
  std::mt19937 rng(13);
  std::uniform_int_distribution<int> pick(0, rec::kHeaderSize * 8 - 1);
  int repaired = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int a = pick(rng);
    int b = pick(rng);
    while (b == a) b = pick(rng);
    std::uint8_t d[rec::kHeaderSize];
    std::memcpy(d, good, sizeof d);
    d[a / 8] = static_cast<std::uint8_t>(d[a / 8] ^ (1u << (a % 8)));
    d[b / 8] = static_cast<std::uint8_t>(d[b / 8] ^ (1u << (b % 8)));
    // Distance 5 (CRC-32 over 480 bits, Koopman's tables) means every 2-bit error has one unique correction.
    if (rec::RepairHeader(d) == 2 && std::memcmp(d, good, sizeof d) == 0) ++repaired;
  }
  EXPECT_EQ(repaired, 300);
  // Text that merely starts like a header is not "repaired" into one.
  std::uint8_t text[rec::kHeaderSize];
  std::memset(text, 'x', sizeof text);
  std::memcpy(text, "TNREC", 5);
  EXPECT_EQ(rec::RepairHeader(text), 0);
}

TEST(HeaderRepair, ToolsReadAFileWithAFlippedHeaderBit) {
  auto bytes = Bytes(Synth(40.0));
  bytes[17] = static_cast<std::uint8_t>(bytes[17] ^ 0x08);  // a bit of array_cube_side_m
  const std::string path = tn::test::TempPath("flipped.tnr");
  WriteBytes(path, bytes);
  tn::test::ToolResult r = tn::test::RunCommand(kTnav + " log info " + path);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("1 flipped bit repaired"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("cube side 0.1 m"), std::string::npos) << r.out;
  r = tn::test::RunCommand(kSim + " --replay " + path + " < /dev/null");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("where it was: t_s=40.000"), std::string::npos) << r.out;
}

// --- item 5: concatenated and restarted recordings
// -----------------------------------------------------------

TEST(Segments, ConcatenatedFilesAreDetectedAndRefusedByTheReplay) {
  const auto a = Bytes(Synth(3.0));
  std::vector<std::uint8_t> cat = a;
  cat.insert(cat.end(), a.begin(), a.end());
  const std::string path = tn::test::TempPath("cat.tnr");
  WriteBytes(path, cat);
  tn::test::ToolResult r = tn::test::RunCommand(kTnav + " log info " + path + " --json");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"segments\":2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"headers\":1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"stream_reversals\":0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("{\"byte\":" + std::to_string(a.size() + rec::kHeaderSize) +
                       ",\"t_s\":0.000000,\"cause\":\"header\"}"),
            std::string::npos)
      << r.out;
  r = tn::test::RunCommand(kSim + " --replay " + path + " < /dev/null");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("holds 2 recordings"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("byte " + std::to_string(a.size() + rec::kHeaderSize)), std::string::npos) << r.err;
}

TEST(Segments, ARestartWithoutHeaderIsDetected) {
  const auto a = Bytes(Synth(3.0));
  std::vector<std::uint8_t> restart = a;
  restart.insert(restart.end(), a.begin() + rec::kHeaderSize, a.end());  // time starts again at 0, no header
  const std::string path = tn::test::TempPath("restart.tnr");
  WriteBytes(path, restart);
  tn::test::ToolResult r = tn::test::RunCommand(kTnav + " log info " + path + " --json");
  EXPECT_NE(r.out.find("\"segments\":2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"stream_reversals\":1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"cause\":\"time_back\""), std::string::npos) << r.out;
  r = tn::test::RunCommand(kSim + " --replay " + path + " < /dev/null");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("holds 2 recordings"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("time goes back"), std::string::npos) << r.err;
  // The in-memory replay refuses it too.
  tn::host::Recording twice = Synth(3.0);
  const auto frames = twice.frames;
  twice.frames.insert(twice.frames.end(), frames.begin(), frames.end());
  tn::host::ReplayFeed feed;
  std::string err;
  EXPECT_FALSE(feed.Load(twice, err));
  EXPECT_NE(err.find("time goes back"), std::string::npos) << err;
}

TEST(Segments, InfoExplainsTimeReversals) {
  const std::string path = tn::test::TempPath("healthy.tnr");
  WriteBytes(path, Bytes(Synth(2.0)));
  const tn::test::ToolResult r = tn::test::RunCommand(kTnav + " log info " + path);
  EXPECT_NE(r.out.find("time reversals 0: frames older than the frame before them; normal"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("stream reversals 0"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("WARNING"), std::string::npos) << r.out;
}

// --- item 4: streaming
// ----------------------------------------------------------------------------------------

// A GPS sentence written 140 ms after its stamp (as the unit's RECORD does when the sentence arrives after
// later IMU frames): the replay reads ahead by exactly that much and still hands the sentence out at its
// time, and the streams it holds stay bounded whatever the length.
TEST(ReplayStream, ReadsAheadOnlyAsFarAsTheStreamsInterleave) {
  tn::host::Recording r = Synth(60.0);
  // Move every NMEA frame 140 ms later in the file order (its t_us unchanged).
  std::vector<rec::Frame> moved;
  std::vector<rec::Frame> nmea;
  for (const rec::Frame& f : r.frames) {
    while (!nmea.empty() && nmea.front().t_us + 140000 <= f.t_us) {
      moved.push_back(nmea.front());
      nmea.erase(nmea.begin());
    }
    if (f.type == rec::FrameType::kGpsNmea)
      nmea.push_back(f);
    else
      moved.push_back(f);
  }
  moved.insert(moved.end(), nmea.begin(), nmea.end());
  r.frames = moved;
  const std::string path = tn::test::TempPath("late_gps.tnr");
  WriteBytes(path, Bytes(r));
  tn::host::ReplayFeed feed;
  std::string err;
  ASSERT_TRUE(feed.Open(path, err)) << err;
  EXPECT_GE(feed.lookahead_us(), 135000u);
  EXPECT_LE(feed.lookahead_us(), 145000u);
  std::size_t nmea_served = 0, inertial = 0;
  char line[160];
  for (std::uint64_t now = 0; now <= feed.EndUs(); now += 1000) {
    tn::app::nav::InertialFrame in;
    while (feed.ReadInertial(now, in)) ++inertial;
    std::uint64_t t = 0;
    while (feed.ReadNmea(now, line, sizeof line, t) > 0) {
      EXPECT_LE(t, now);
      EXPECT_GT(t + 1000, now) << "a sentence came late: stamped " << t << " served at " << now;
      ++nmea_served;
    }
    tn::app::nav::MagFrame m;
    while (feed.ReadMag(now, m)) {
    }
    tn::app::nav::AirFrame a;
    while (feed.ReadAir(now, a)) {
    }
    tn::app::nav::HumidityFrame hf;
    while (feed.ReadHumidity(now, hf)) {
    }
    float temp = 0;
    while (feed.ReadImuTemp(now, temp)) {
    }
  }
  EXPECT_EQ(inertial, 12001u);
  EXPECT_EQ(nmea_served, 3u * 61u);
  EXPECT_EQ(feed.Remaining(), 0u);
  EXPECT_EQ(feed.dropped(), 0u);
}

TEST(ReplayStream, QueuesAreBoundedForAStreamNobodyReads) {
  const std::string path = tn::test::TempPath("q.tnr");
  WriteBytes(path, Bytes(Synth(30.0)));  // 6000 triad frames
  tn::host::ReplayFeed feed;
  std::string err;
  ASSERT_TRUE(feed.Open(path, err)) << err;
  // Read only the magnetometer: the 200 Hz streams pile up in their queues, which hold at most kMaxQueued.
  tn::app::nav::MagFrame m;
  std::size_t mags = 0;
  for (std::uint64_t now = 0; now <= feed.EndUs(); now += 1000) {
    while (feed.ReadMag(now, m)) ++mags;
  }
  EXPECT_EQ(mags, 1501u);
  EXPECT_GT(feed.dropped(), 0u);
  EXPECT_LE(feed.Remaining(), 8 * tn::host::ReplayFeed::kMaxQueued);
}

// A bad CSV is rejected at its first bad line, before the rest is read: the writer of the pipe is still
// running (sleeping) when tnav has already failed. Before, tnav read everything first (200 MB, or forever).
TEST(LogConvertStream, RejectsAtTheFirstBadLineWithoutReadingTheRest) {
  const std::string fifo = tn::test::TempPath("pipe.csv");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const pid_t writer = ::fork();
  ASSERT_GE(writer, 0);
  if (writer == 0) {
    std::FILE* f = std::fopen(fifo.c_str(), "w");
    if (f == nullptr) _exit(1);
    std::fputs("# array_sensor_count=4\nt_s,sensor,bad,columns\n", f);
    std::fflush(f);
    ::sleep(30);
    _exit(0);
  }
  const tn::test::ToolResult r =
      tn::test::RunCommand(kTnav + " log convert " + fifo + " " + tn::test::TempPath("pipe.tnr"));
  int status = 0;
  const bool writer_still_running = ::waitpid(writer, &status, WNOHANG) == 0;
  ::kill(writer, SIGKILL);
  ::waitpid(writer, &status, 0);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("line 2"), std::string::npos) << r.err;
  EXPECT_TRUE(writer_still_running) << "tnav waited for the end of the input before rejecting line 2";
}

}  // namespace
