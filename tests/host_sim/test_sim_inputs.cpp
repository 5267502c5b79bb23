// tetranav-sim's file inputs (--settings FILE, --replay FILE) name the real cause when they cannot be used,
// never block on a FIFO, and a replay refuses a recording whose time runs implausibly far (which it would
// simulate for days); tnav log info warns about such a recording. Every run is bounded by `timeout 10`: a
// tool that blocks or runs on fails with timeout's exit status 124.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>

#include "tests/host_sim/tool_run.hpp"

namespace {

const std::string kSim = TETRANAV_BIN_DIR "/tetranav-sim";
const std::string kTnav = TETRANAV_BIN_DIR "/tnav";

using tn::test::RunCommand;
using tn::test::TempPath;

std::string Q(const std::string& s) { return "'" + s + "'"; }

// A recording of `seconds` of 200 Hz array and gyro frames at rest, then (when last_t_s > 0) one more gyro
// frame at last_t_s. Returns the .tnr path.
std::string Recording(const std::string& name, double seconds, double last_t_s) {
  const std::string csv = TempPath(name + ".csv"), tnr = TempPath(name + ".tnr");
  std::ofstream f(csv);
  f << "# tetranav recording, format version 1\n# sensor_set=3\n# array_sensor_count=4\n"
       "# array_cube_side_m=0.100000001\n# accel_rate_hz=200\n# gyro_rate_hz=200\n# description=inputs\n"
       "t_s,sensor,a1x_mps2,a1y_mps2,a1z_mps2,a2x_mps2,a2y_mps2,a2z_mps2,a3x_mps2,a3y_mps2,a3z_mps2,a4x_mps2,"
       "a4y_mps2,a4z_mps2,g1_radps,g2_radps,g3_radps,ax_mps2,ay_mps2,az_mps2,mx_nt,my_nt,mz_nt,static_pa,"
       "diff_pa,"
       "static_temp_c,air_temp_c,rh_pct,imu_temp_c,text\n";
  char row[512];
  const auto gyro = [&](double t) {
    std::snprintf(row, sizeof row, "%.6f,gyro,%s1e-4,2e-4,3e-4%s\n", t, std::string(12, ',').c_str(),
                  std::string(13, ',').c_str());
    f << row;
  };
  for (int k = 0; k < static_cast<int>(seconds * 200); ++k) {
    const double t = k / 200.0;
    std::snprintf(row, sizeof row, "%.6f,accel_array,0,0,-9.80665,0,0,-9.80665,0,0,-9.80665,0,0,-9.80665%s\n",
                  t, std::string(16, ',').c_str());
    f << row;
    gyro(t);
  }
  if (last_t_s > 0) gyro(last_t_s);
  f.close();
  EXPECT_EQ(RunCommand(kTnav + " log convert " + Q(csv) + " " + Q(tnr)).exit_code, 0);
  return tnr;
}

// Runs `cmd` under timeout 10 and returns the result and the wall time it took.
tn::test::ToolResult Bounded(const std::string& cmd, double* wall_s) {
  const auto t0 = std::chrono::steady_clock::now();
  tn::test::ToolResult r = RunCommand("timeout 10 " + cmd);
  *wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

// Before: "cannot use it (a settings file is 8192 bytes ...)" for every one of these, whatever the cause, and
// a FIFO blocked the open.
TEST(SimInputs, SettingsMessagesNameTheCause) {
  const std::string dir = TempPath("settings_dir"), loop_a = TempPath("loop_a"), loop_b = TempPath("loop_b"),
                    fifo = TempPath("settings_fifo"), small = TempPath("small.bin");
  ASSERT_EQ(::mkdir(dir.c_str(), 0700), 0);
  ASSERT_EQ(::symlink(loop_b.c_str(), loop_a.c_str()), 0);
  ASSERT_EQ(::symlink(loop_a.c_str(), loop_b.c_str()), 0);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::ofstream(small) << "my notes\n";
  const struct {
    std::string path, expect;
  } cases[] = {
      {TempPath("no_such_folder/settings.bin"), "No such file or directory"},
      {dir, "is a directory"},
      {loop_a, "Too many levels of symbolic links"},
      {fifo, "is a FIFO, not a regular file"},
      {small, "is 9 bytes, not the 8192 of a settings file"},
  };
  for (const auto& c : cases) {
    double wall_s = 0;
    const auto r = Bounded(kSim + " --settings " + Q(c.path) + " </dev/null", &wall_s);
    EXPECT_EQ(r.exit_code, 1) << c.path << ": " << r.err;
    EXPECT_NE(r.err.find("tetranav-sim: error: --settings: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.path << ": " << r.err;
    EXPECT_LT(wall_s, 5.0) << c.path;
  }
  EXPECT_EQ(tn::test::ReadWholeFile(small), "my notes\n");
}

// --replay FIFO: refused at once, with or without a writer (before: blocked without one; with one the first
// pass drained it and the second read "bad magic").
TEST(SimInputs, ReplayOfAFifoIsRefusedWithoutBlocking) {
  const std::string rec = Recording("fifo_rec", 2.0, 0.0), fifo = TempPath("replay_fifo");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  double wall_s = 0;
  auto r = Bounded(kSim + " --replay " + Q(fifo) + " </dev/null", &wall_s);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("is a FIFO, not a regular file"), std::string::npos) << r.err;
  EXPECT_LT(wall_s, 5.0);
  // The writer (bounded itself, its output away from the captured pipe) is in place before the replay opens.
  r = Bounded("sh -c " + Q("(timeout 5 sh -c \"cat " + rec + " > " + fifo +
                           "\" >/dev/null 2>&1 &); sleep 0.3; " + kSim + " --replay " + fifo + " </dev/null"),
              &wall_s);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("is a FIFO, not a regular file"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("bad magic"), std::string::npos) << r.err;
  EXPECT_LT(wall_s, 5.0);
  // The regular file itself replays.
  r = Bounded(kSim + " --replay " + Q(rec) + " </dev/null", &wall_s);
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

// A last frame 1,000 days out (86,400,000 s), or an hour and a half without any frame: refused at once with
// the cause, and tnav log info warns. Before: the replay simulated every millisecond up to it (timeout, 124).
TEST(SimInputs, ImplausibleTimeSpanIsRefusedQuickly) {
  const std::string far = Recording("far", 1.0, 86400000.0), gap = Recording("gap", 1.0, 5400.0);
  double wall_s = 0;
  auto r = Bounded(kSim + " --replay " + Q(far) + " </dev/null", &wall_s);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(
      r.err.find("implausible time span: last frame at 86400000.000 s (1000.0 days): beyond the 30 days"),
      std::string::npos)
      << r.err;
  EXPECT_LT(wall_s, 5.0);
  r = Bounded(kSim + " --replay " + Q(gap) + " </dev/null", &wall_s);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("no frame for 5399.005 s before 5400.000 s"), std::string::npos) << r.err;
  EXPECT_LT(wall_s, 5.0);
  r = Bounded(kTnav + " log info " + Q(far), &wall_s);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("WARNING: implausible time span, tetranav-sim --replay refuses it: last frame at"),
            std::string::npos)
      << r.out;
  r = Bounded(kTnav + " log info " + Q(gap) + " --json", &wall_s);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"replay_time_problem\":\"no frame for 5399.005 s"), std::string::npos) << r.out;
  const std::string ok = Recording("ok_span", 1.0, 0.0);
  r = Bounded(kTnav + " log info " + Q(ok) + " --json", &wall_s);
  EXPECT_NE(r.out.find("\"replay_time_problem\":null"), std::string::npos) << r.out;
}

// tnav log synth states the limit it enforces (before: "[0, 1e+06]" accepted, then "parameter out of range").
TEST(SimInputs, SynthDurationLimitAsStated) {
  const std::string out = TempPath("long_synth.tnr");
  auto r = RunCommand(kTnav + " log synth " + Q(out) + " --duration-s 4000");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--duration-s: '4000' is outside (0, 3600]"), std::string::npos) << r.err;
  r = RunCommand(kTnav + " log synth --help");
  EXPECT_NE(r.out.find("0 < S <= 3600"), std::string::npos) << r.out;
}

}  // namespace
