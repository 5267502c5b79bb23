// End-to-end tests of `tnav log info|convert|synth` (docs/formats.md): round trips, damaged files, bad input.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "tests/host_sim/tool_run.hpp"

namespace {

const std::string kTnav = std::string(TETRANAV_BIN_DIR) + "/tnav";

struct ToolRun {
  int code;
  std::string out;  // stdout, then stderr
};

ToolRun Tnav(const std::string& args) {
  const tn::test::ToolResult r = tn::test::RunCommand(kTnav + " " + args);
  return {r.exit_code, r.out + r.err};
}

std::vector<char> Slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

std::string Tmp(const std::string& name) { return tn::test::TempPath(name); }

TEST(TnavLog, BinaryExists) {
  std::ifstream f(kTnav);
  ASSERT_TRUE(f.good()) << kTnav << " missing: build the host preset first";
}

TEST(TnavLog, SynthInfoConvertRoundTripIsByteExact) {
  const std::string bin = Tmp("a.tnr"), csv = Tmp("a.csv"), back = Tmp("b.tnr");
  ASSERT_EQ(Tnav("log synth " + bin + " --duration-s 5").code, 0);
  const ToolRun info = Tnav("log info " + bin + " --json");
  ASSERT_EQ(info.code, 0) << info.out;
  // 5 s at 200 Hz, both ends included: 1001 array, gyro and triad frames; 1 Hz GPS sends GGA, RMC, GSA.
  EXPECT_NE(info.out.find("\"accel_array\":1001"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("\"gyro\":1001"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("\"mag\":251"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("\"nmea\":18"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("\"crc_errors\":0"), std::string::npos) << info.out;
  ASSERT_EQ(Tnav("log convert " + bin + " " + csv).code, 0);
  ASSERT_EQ(Tnav("log convert " + csv + " " + back).code, 0);
  const auto a = Slurp(bin), b = Slurp(back);
  ASSERT_GT(a.size(), 64u);
  EXPECT_EQ(a, b) << "binary -> CSV -> binary must reproduce the file exactly (floats printed with 9 digits)";
}

TEST(TnavLog, DamagedFramesAreSkippedAndCounted) {
  const std::string bin = Tmp("c.tnr");
  ASSERT_EQ(Tnav("log synth " + bin + " --duration-s 2").code, 0);
  auto bytes = Slurp(bin);
  // Flip one byte in the payload of three frames far apart, and cut the file in the middle of a frame.
  for (std::size_t off : {1000u, 20000u, 40000u}) bytes[off] = static_cast<char>(bytes[off] ^ 0x40);
  bytes.resize(bytes.size() - 7);
  std::ofstream(bin, std::ios::binary | std::ios::trunc)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  const ToolRun info = Tnav("log info " + bin + " --json");
  ASSERT_EQ(info.code, 0) << info.out;
  EXPECT_NE(info.out.find("\"crc_errors\":3"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("\"truncated\":1"), std::string::npos) << info.out;
}

TEST(TnavLog, BadInputGivesClearErrors) {
  ToolRun r = Tnav("log info /nonexistent/file.tnr");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("tnav log: error:"), std::string::npos) << r.out;
  const std::string junk = Tmp("junk.tnr");
  std::ofstream(junk)
      << "this is not a recording at all, just text that is long enough to hold a header......";
  r = Tnav("log info " + junk);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("magic"), std::string::npos) << r.out;
  const std::string badcsv = Tmp("bad.csv");
  std::ofstream(badcsv) << "t_s,sensor,mx_nt,my_nt,mz_nt\n0.0,mag,1,2,nan\n";
  r = Tnav("log convert " + badcsv + " " + Tmp("bad.tnr"));
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("line"), std::string::npos) << r.out;
  EXPECT_EQ(Tnav("log").code, 2);
  EXPECT_EQ(Tnav("log frobnicate x").code, 2);
  EXPECT_EQ(Tnav("log convert a.tnr b.tnr").code, 2);
  EXPECT_EQ(Tnav("log synth " + Tmp("x.tnr") + " --duration-s -3").code, 2);
  EXPECT_EQ(Tnav("log synth " + Tmp("x.tnr") + " --duration-s abc").code, 2);
  EXPECT_EQ(Tnav("log --help").code, 0);
}

}  // namespace

namespace {

// --gyro-bias-dps X,Y,Z from --gyro-bias-from-s T: the gyro frames of the still start (level, at rest: the
// Earth rate, 7.3e-5 rad/s at most, and 0.002 rad/s of white noise) average zero before T and the offset
// after it; bad values are refused (exit 2).
TEST(TnavLog, SynthGyroBiasFromATime) {
  const std::string bin = Tmp("bias.tnr"), csv = Tmp("bias.csv");
  ASSERT_EQ(
      Tnav("log synth " + bin + " --duration-s 12 --gyro-bias-dps 0.5,-0.4,0.3 --gyro-bias-from-s 6").code,
      0);
  ASSERT_EQ(Tnav("log convert " + bin + " " + csv).code, 0);
  std::ifstream in(csv);
  std::string line;
  double sum[2][3] = {}, n[2] = {};
  while (std::getline(in, line)) {
    const std::vector<std::string> c = tn::test::SplitCells(line, ',');
    if (c.size() < 17 || c[1] != "gyro") continue;  // g1_radps..g3_radps: columns 14-16
    const double t = std::stod(c[0]);
    if (t < 0.5 || (t > 5.5 && t < 6.5)) continue;
    const int k = t < 6.0 ? 0 : 1;
    for (int a = 0; a < 3; ++a) sum[k][a] += std::stod(c[14 + static_cast<std::size_t>(a)]);
    ++n[k];
  }
  ASSERT_GT(n[0], 900);
  ASSERT_GT(n[1], 900);
  const double bias_radps[3] = {0.5 * 3.14159265358979 / 180, -0.4 * 3.14159265358979 / 180,
                                0.3 * 3.14159265358979 / 180};
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(sum[0][a] / n[0], 0.0, 3e-4) << a;  // 0.002 / sqrt(1000) = 6e-5 of noise, plus the Earth rate
    EXPECT_NEAR(sum[1][a] / n[1], bias_radps[a], 3e-4) << a;
  }
  for (const char* bad : {"--gyro-bias-dps 1,2", "--gyro-bias-dps 1,2,11", "--gyro-bias-dps 1,x,2",
                          "--turn-rate-dps 91", "--still-s 0.5"}) {
    EXPECT_EQ(Tnav("log synth " + Tmp("bad.tnr") + " " + bad).code, 2) << bad;
  }
}

}  // namespace
