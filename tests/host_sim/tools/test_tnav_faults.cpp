// tnav faults end to end: a synthetic drive (tnav log synth) copied with faults, counted with tnav log info.
// Expected counts from the recording's rates (200 Hz array/gyro/triad, GPS cycle of 3 sentences a second):
// a 0.2 s IMU dropout removes 40 samples of each of the 3 inertial streams, a 5 s GPS outage 5 cycles of 3.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "drivers/nmea/nmea.hpp"
#include "tests/host_sim/tool_run.hpp"

namespace {

const std::string kTnav = TETRANAV_BIN_DIR "/tnav";

bool HaveTools() {
  std::FILE* f = std::fopen(kTnav.c_str(), "rb");
  if (f == nullptr) return false;
  std::fclose(f);
  return true;
}

TEST(TnavFaults, RemovesExactlyTheFramesInTheWindows) {
  if (!HaveTools()) FAIL() << "build tnav first (cmake --build --preset host --target tnav)";
  const std::string in = tn::test::TempPath("faults_in.tnr"), out = tn::test::TempPath("faults_out.tnr");
  ASSERT_EQ(tn::test::RunCommand(kTnav + " log synth '" + in + "' --duration-s 20").exit_code, 0);
  const auto r =
      tn::test::RunCommand(kTnav + " faults '" + in + "' '" + out +
                           "' --imu-dropout 10,0.2 --gps-outage 12,5 --mag-disturbance 3,1,100,0,0");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("(135 removed by faults, 0 damaged input frames)"), std::string::npos) << r.err;
  const auto info = tn::test::RunCommand(kTnav + " log info '" + out + "'");
  EXPECT_EQ(info.exit_code, 0) << info.err;
  std::remove(in.c_str());
  std::remove(out.c_str());
}

TEST(TnavFaults, BadArgumentsGiveAClearErrorAndWriteNothing) {
  if (!HaveTools()) FAIL() << "build tnav first (cmake --build --preset host --target tnav)";
  const std::string in = tn::test::TempPath("faults_in2.tnr"), out = tn::test::TempPath("faults_out2.tnr");
  ASSERT_EQ(tn::test::RunCommand(kTnav + " log synth '" + in + "' --duration-s 2").exit_code, 0);
  for (const char* bad :
       {"--gps-jump 1,0,5", "--imu-dropout nan,1", "--bumps 1,5,1,2,0.5", "--frobnicate 1"}) {
    const auto r = tn::test::RunCommand(kTnav + " faults '" + in + "' '" + out + "' " + bad);
    EXPECT_EQ(r.exit_code, 2) << bad;
    EXPECT_EQ(r.err.rfind("tnav faults: error: ", 0), 0u) << r.err;
    std::FILE* f = std::fopen(out.c_str(), "rb");
    EXPECT_EQ(f, nullptr) << bad;
    if (f != nullptr) std::fclose(f);
  }
  const std::string garbage = tn::test::TempPath("faults_garbage.tnr");
  std::FILE* g = std::fopen(garbage.c_str(), "wb");
  std::fputs("not a recording at all, not even 64 bytes long", g);
  std::fclose(g);
  const auto r = tn::test::RunCommand(kTnav + " faults '" + garbage + "' '" + out + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("header"), std::string::npos) << r.err;
  std::remove(in.c_str());
  std::remove(garbage.c_str());
}

// A directory is named as such, not read as a short file ("file shorter than the 64-byte header" before).
TEST(TnavFaults, DirectoryInputIsNamed) {
  const std::string dir = tn::test::TempPath("faults_dir_in"), out = tn::test::TempPath("faults_dir_out.tnr");
  ASSERT_EQ(::mkdir(dir.c_str(), 0700), 0);
  const auto r = tn::test::RunCommand(kTnav + " faults '" + dir + "' '" + out + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("is a directory"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("shorter"), std::string::npos) << r.err;
}

// The latitude fields of the GGA/RMC sentences in a recording's CSV form (tnav log convert).
std::vector<std::string> NmeaSentences(const std::string& tnr) {
  const std::string csv = tnr + ".csv";
  EXPECT_EQ(tn::test::RunCommand(kTnav + " log convert '" + tnr + "' '" + csv + "'").exit_code, 0);
  std::vector<std::string> out;
  std::istringstream in(tn::test::ReadWholeFile(csv));
  std::string line;
  while (std::getline(in, line)) {
    const std::size_t q = line.find("\"$GP");
    if (q == std::string::npos) continue;
    const std::size_t e = line.find('"', q + 1);
    out.push_back(line.substr(q + 1, e - q - 1));
  }
  return out;
}

// A jump of 1e7 m north from 52.5 deg N (synth's start) passes the North Pole: every moved fix stays at the
// pole, written 9000.00000,N (the NMEA field DDMM.MMMMM: degrees <= 90, minutes < 60), with valid checksums
// that the unit's own parser accepts. Before: "14230.54603,N". A jump beyond pole to pole (1e30 m: an
// out-of-range float-to-int conversion before) is a bad argument.
TEST(TnavFaults, GpsJumpNeverWritesALatitudeOffTheGlobe) {
  const std::string in = tn::test::TempPath("jump_in.tnr"), out = tn::test::TempPath("jump_out.tnr");
  ASSERT_EQ(tn::test::RunCommand(kTnav + " log synth '" + in + "' --duration-s 4").exit_code, 0);
  auto r = tn::test::RunCommand(kTnav + " faults '" + in + "' '" + out + "' --gps-jump 0,100,1e7");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("GPS sentences stopped at a pole"), std::string::npos) << r.err;
  int moved = 0;
  for (const std::string& s : NmeaSentences(out)) {
    tn::drivers::nmea::Sentence parsed;
    ASSERT_EQ(tn::drivers::nmea::ParseSentence(s.c_str(), s.size(), parsed),
              tn::drivers::nmea::ParseError::kOk)
        << s;
    if (parsed.type == tn::drivers::nmea::SentenceType::kGga) {
      if (!parsed.gga.has_position) continue;
      EXPECT_NE(s.find(",9000.00000,N,"), std::string::npos) << s;
      EXPECT_DOUBLE_EQ(parsed.gga.lat_deg, 90.0) << s;
      ++moved;
    }
  }
  EXPECT_GT(moved, 2);
  for (const char* jump : {"5,3,1e30", "5,3,-2.1e7"}) {
    r = tn::test::RunCommand(kTnav + " faults '" + in + "' '" + out + "' --gps-jump " + jump);
    EXPECT_EQ(r.exit_code, 2) << jump << ": " << r.err;
    EXPECT_NE(r.err.find("pole to pole"), std::string::npos) << r.err;
  }
  // A southward jump that reaches the South Pole from 52.5 N stops there too.
  r = tn::test::RunCommand(kTnav + " faults '" + in + "' '" + out + "' --gps-jump 0,100,-2e7");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const std::string& s : NmeaSentences(out)) {
    if (s.rfind("$GPGGA", 0) == 0 && s.find(",1,") != std::string::npos) {
      EXPECT_NE(s.find(",9000.00000,S,"), std::string::npos) << s;
    }
  }
}

}  // namespace
