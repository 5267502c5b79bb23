// tetranav-sim --settings FILE: the settings (calibration records) survive between runs; a NUL byte in the
// console input does not swallow its line end.
//
// The calibration run replays a recording built here from a forward model: a unit at rest on 12 still poses
// of 3 s, separated by 1 s turns, whose three gyros read a constant bias b = (0.0123, -0.0071, 0.0042) rad/s
// on top of the true rate (no Earth rate: the reference of SELF_CALIBRATE GYRO is 0 rad/s). The gyro fit's
// bias is then b, which the next run shows in CAL SHOW.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <regex>
#include <string>

#include "tests/host_sim/tool_run.hpp"

namespace {

const std::string kSim = TETRANAV_BIN_DIR "/tetranav-sim";
const std::string kTnav = TETRANAV_BIN_DIR "/tnav";
constexpr double kBias[3] = {0.0123, -0.0071, 0.0042};
constexpr int kPoses = 12;

// 200 Hz array + gyro frames: still for 3 s, then a 1 s turn of 1 rad/s peak about an axis that changes per
// pose.
void WriteCalibrationRecordingCsv(const std::string& path) {
  std::ofstream f(path);
  f << "# tetranav recording, format version 1\n# sensor_set=3\n# array_sensor_count=4\n"
       "# array_cube_side_m=0.100000001\n# accel_rate_hz=200\n# gyro_rate_hz=200\n# mag_rate_hz=0\n"
       "# air_rate_hz=0\n# gps_baud=0\n# calibration_id=0\n# start_unix_s=0\n# description=gyro poses\n"
       "t_s,sensor,a1x_mps2,a1y_mps2,a1z_mps2,a2x_mps2,a2y_mps2,a2z_mps2,a3x_mps2,a3y_mps2,a3z_mps2,a4x_mps2,"
       "a4y_mps2,a4z_mps2,g1_radps,g2_radps,g3_radps,ax_mps2,ay_mps2,az_mps2,mx_nt,my_nt,mz_nt,static_pa,"
       "diff_pa,"
       "static_temp_c,air_temp_c,rh_pct,imu_temp_c,text\n";
  const int samples = (kPoses * 4 + 2) * 200;
  char row[512];
  for (int k = 0; k < samples; ++k) {
    const double t = k / 200.0;
    const double phase = std::fmod(t, 4.0);
    const int pose = static_cast<int>(t / 4.0);
    double w[3] = {0, 0, 0};
    if (phase >= 3.0) w[pose % 3] = std::sin(M_PI * (phase - 3.0));  // the turn between two poses
    std::snprintf(row, sizeof row, "%.6f,accel_array,0,0,-9.80665,0,0,-9.80665,0,0,-9.80665,0,0,-9.80665%s\n",
                  t, std::string(16, ',').c_str());
    f << row;
    std::snprintf(row, sizeof row, "%.6f,gyro,%s%.9g,%.9g,%.9g%s\n", t, std::string(12, ',').c_str(),
                  w[0] + kBias[0], w[1] + kBias[1], w[2] + kBias[2], std::string(13, ',').c_str());
    f << row;
  }
}

TEST(SimSettings, CalibrationSurvivesBetweenRuns) {
  const std::string csv = tn::test::TempPath("gyro_poses.csv"), tnr = tn::test::TempPath("gyro_poses.tnr");
  const std::string settings = tn::test::TempPath("settings.bin");
  WriteCalibrationRecordingCsv(csv);
  ASSERT_EQ(tn::test::RunCommand(kTnav + " log convert '" + csv + "' '" + tnr + "'").exit_code, 0);

  // Run 1: calibrate on the replay; the fit starts by itself at 10 poses and stores record 1.
  const tn::test::ToolResult cal =
      tn::test::RunCommand("printf 'SELF_CALIBRATE GYRO 10\\n' | " + kSim + " --settings '" + settings +
                           "' --replay '" + tnr + "'");
  ASSERT_EQ(cal.exit_code, 0) << cal.err;
  ASSERT_NE(cal.out.find("verdict GOOD, stored (record 1)"), std::string::npos) << cal.out;

  // Run 2 (no replay): the stored calibration is there.
  const tn::test::ToolResult show =
      tn::test::RunCommand("printf 'CAL SHOW\\n' | " + kSim + " --settings '" + settings + "'");
  ASSERT_EQ(show.exit_code, 0) << show.err;
  EXPECT_NE(show.out.find("CAL record 1 valid_mask 16"), std::string::npos) << show.out;  // bit 4: gyro
  std::smatch m;
  const std::string out = show.out;
  ASSERT_TRUE(
      std::regex_search(out, m, std::regex(R"(gyro calibrated poses (\d+)[^\n]*\n  bias (\S+) (\S+) (\S+))")))
      << out;
  EXPECT_EQ(m[1], "10");
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(std::stod(m[2 + i]), kBias[i], 2e-5) << i;

  // Without --settings nothing is kept.
  const tn::test::ToolResult ram = tn::test::RunCommand("printf 'CAL SHOW\\n' | " + kSim);
  EXPECT_NE(ram.out.find("CAL record 0 valid_mask 0"), std::string::npos) << ram.out;
}

TEST(SimSettings, WrongSizedFileIsRefusedAndLeftUntouched) {
  const std::string settings = tn::test::TempPath("not_settings.txt");
  { std::ofstream(settings) << "my notes\n"; }
  const tn::test::ToolResult r = tn::test::RunCommand(kSim + " --settings '" + settings + "' </dev/null");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("--settings"), std::string::npos) << r.err;
  EXPECT_EQ(tn::test::ReadWholeFile(settings), "my notes\n");
  EXPECT_EQ(tn::test::RunCommand(kSim + " --settings </dev/null").exit_code, 2);
}

// A NUL byte is an invalid character of its line; the line end after it still ends that line, so the next
// line runs on its own.
TEST(SimInput, NulByteDoesNotSwallowTheLineEnd) {
  const tn::test::ToolResult r = tn::test::RunCommand("printf 'VER\\000SION\\nVERSION\\n' | " + kSim);
  ASSERT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("ERROR invalid character 0x00 in line, discarded\r\ntetranav "), std::string::npos)
      << r.out;
}

}  // namespace
