// tnav faults end to end: a synthetic drive (tnav log synth) copied with faults, counted with tnav log info.
// Expected counts from the recording's rates (200 Hz array/gyro/triad, GPS cycle of 3 sentences a second):
// a 0.2 s IMU dropout removes 40 samples of each of the 3 inertial streams, a 5 s GPS outage 5 cycles of 3.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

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
  const auto r = tn::test::RunCommand(kTnav + " faults '" + in + "' '" + out +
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
  for (const char* bad : {"--gps-jump 1,0,5", "--imu-dropout nan,1", "--bumps 1,5,1,2,0.5", "--frobnicate 1"}) {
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

}  // namespace
