// tnav ins on the unit's own recordings (.tnr): a synthetic drive with known truth (host_sim's independent
// forward model, as tests/host_sim/test_replay_nav.cpp), the still detector's zero-velocity updates, and
// corrupted or empty recordings.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "host_sim/recording_io.hpp"
#include "host_sim/synth_recording.hpp"
#include "tests/host_sim/tool_run.hpp"
#include "tests/json_numbers.hpp"

namespace {

using tn::test::RunCommand;
using tn::test::TempPath;

const std::string kTnav = TETRANAV_BIN_DIR "/tnav";
constexpr double kPi = 3.14159265358979323846;

double Num(const std::string& json, const std::string& key) {
  const auto v = tn::test::JsonNumbers(json, key, 1);
  return v.empty() ? std::nan("") : v[0];
}

// Writes the recording and its truth (week t lat lon h vN vE vD roll pitch yaw, every accelerometer sample).
// jitter_us > 0 moves every frame of a 5 ms sample slot by a pseudo-random +-jitter_us (a real unit's
// sampling instants wander; the truth keeps the nominal times).
void WriteSynth(const tn::host::SynthParams& p, const std::string& tnr, const std::string& truth_nav,
                int jitter_us = 0) {
  tn::host::Recording rec;
  std::vector<tn::host::SynthTruth> truth;
  std::string err;
  ASSERT_TRUE(tn::host::GenerateSynthRecording(p, rec, truth, err)) << err;
  if (jitter_us > 0) {
    for (auto& f : rec.frames) {
      const std::uint64_t slot = f.t_us / 5000;
      const int j =
          static_cast<int>((slot * 2654435761u) % static_cast<std::uint64_t>(2 * jitter_us + 1)) - jitter_us;
      if (f.t_us % 5000 == 0 && slot > 0)
        f.t_us = static_cast<std::uint64_t>(static_cast<std::int64_t>(f.t_us) + j);
    }
  }
  ASSERT_TRUE(tn::host::WriteRecordingFile(tnr, rec, err)) << err;
  std::FILE* f = std::fopen(truth_nav.c_str(), "w");
  ASSERT_NE(f, nullptr);
  for (const auto& t : truth) {
    std::fprintf(f, "0 %.6f %.11f %.11f %.4f %.5f %.5f %.5f %.6f %.6f %.6f\n", t.t_s, t.lat_deg, t.lon_deg,
                 t.h_m, t.vel_ned_mps[0], t.vel_ned_mps[1], t.vel_ned_mps[2], t.roll_rad * 180 / kPi,
                 t.pitch_rad * 180 / kPi, t.yaw_rad * 180 / kPi);
  }
  std::fclose(f);
}

tn::host::SynthParams Drive() {
  tn::host::SynthParams p;  // 30 s still, 10 s to 10 m/s, then a climbing, rolling turn; 120 s; seed 1
  p.gps_noise_m = 1.0;
  return p;
}

// Largest |v| (m/s) of the solution rows with t in [t0, t1].
double MaxSpeed(const std::string& nav, double t0, double t1) {
  std::ifstream in(nav);
  std::string line;
  double m = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    double w = 0, t = 0;
    std::string lat, lon, h, d, e, f;
    ss >> w >> t >> lat >> lon >> h >> d >> e >> f;
    if (t < t0 || t > t1 || d == "nan") continue;
    const double vn = std::stod(d), ve = std::stod(e), vd = std::stod(f);
    m = std::max(m, std::sqrt(vn * vn + ve * ve + vd * vd));
  }
  return m;
}

TEST(TnavInsTnr, SyntheticDriveAgainstTruth) {
  const std::string tnr = TempPath("drive.tnr"), truth = TempPath("drive_truth.nav"),
                    out = TempPath("drive.nav");
  WriteSynth(Drive(), tnr, truth);
  const auto r = RunCommand(kTnav + " ins --imu " + tnr + " --out " + out + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_GT(Num(r.out, "samples"), 23900);  // 120 s at 200 Hz
  EXPECT_GE(Num(r.out, "pos_used"), 85);    // 1 Hz GGA+RMC cycles (120), minus the alignment
  EXPECT_EQ(Num(r.out, "pos_rejected"), 0);
  const auto s = RunCommand(kTnav + " ins score " + out + " " + truth + " --skip-s 10 --json");
  ASSERT_EQ(s.exit_code, 0) << s.err;
  // 1 m GPS noise at 1 Hz, 0.1 m/s-class RMC velocity, the H48C array's 5 mg per sensor: the fixes alone
  // give 1 m; the filter averages them (the unit's per-axis filter: 0.21 m on the noise-free drive).
  EXPECT_LT(Num(s.out, "pos_h_rms_m"), 1.0) << s.out;
  EXPECT_LT(Num(s.out, "pos_v_rms_m"), 2.0) << s.out;
  // Levelled from the array at rest (5 mg / 4 sensors), heading from the magnetometer with the WMM2025
  // declination (4.6 deg at the start point), then the GPS track in the turn.
  EXPECT_LT(Num(s.out, "roll_rms_deg"), 0.5) << s.out;
  EXPECT_LT(Num(s.out, "pitch_rms_deg"), 0.5) << s.out;
  EXPECT_LT(Num(s.out, "yaw_rms_deg"), 2.0) << s.out;
}

// The consumer set's windowed still detector (--params consumer; the unit's set has its own still hint):
// the first 30 s are still; without GPS then (an outage over them), only the still hint holds the velocity.
TEST(TnavInsTnr, StillDetectorKeepsVelocityAtZero) {
  tn::host::SynthParams p = Drive();
  p.duration_s = 35.0;
  p.gps_outage_start_s = 0.0;
  p.gps_outage_end_s = 40.0;
  const std::string tnr = TempPath("still.tnr"), truth = TempPath("still_truth.nav"),
                    out = TempPath("still.nav");
  WriteSynth(p, tnr, truth);
  auto r =
      RunCommand(kTnav + " ins --imu " + tnr + " --out " + out + " --params consumer --json --end-s 29.5");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto still_used = tn::test::JsonNumbers(r.out.substr(r.out.find("\"still\"")), "used", 1);
  ASSERT_FALSE(still_used.empty()) << r.out;
  EXPECT_GT(still_used[0], 200) << r.out;  // about 20 Hz over 27 s
  const double v_still = MaxSpeed(out, 5.0, 29.5);
  EXPECT_LT(v_still, 0.05) << r.out;
  // Without the hint the same samples drift (levelling error and 5 mg noise integrated over 27 s).
  r = RunCommand(kTnav + " ins --imu " + tnr + " --out " + out +
                 " --params consumer --json --end-s 29.5 --no-still");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const double v_free = MaxSpeed(out, 5.0, 29.5);
  EXPECT_GT(v_free, 5 * v_still) << v_free << " vs " << v_still;
  EXPECT_GT(v_free, 0.1);
  // The same with +-0.3 ms of jitter on the sample instants: the detector keeps its window.
  WriteSynth(p, tnr, truth, 300);
  r = RunCommand(kTnav + " ins --imu " + tnr + " --out " + out + " --params consumer --json --end-s 29.5");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto jitter_used = tn::test::JsonNumbers(r.out.substr(r.out.find("\"still\"")), "used", 1);
  ASSERT_FALSE(jitter_used.empty()) << r.out;
  EXPECT_GT(jitter_used[0], 200) << r.out;
  EXPECT_LT(MaxSpeed(out, 5.0, 29.5), 0.05) << r.out;
}

// A straight, level cruise at 10 m/s looks still to the IMU alone (no rotation, specific force = -g). In a
// GNSS outage the velocity variance grows until the gate would accept a zero-velocity update: the detector
// must not offer one (it also asks the filter's speed).
TEST(TnavInsTnr, StillDetectorIgnoresACruiseInAnOutage) {
  tn::host::SynthParams p = Drive();
  p.duration_s = 90.0;
  p.turn_rate_radps = 0.0;
  p.climb_rate_mps = 0.0;
  p.roll_amp_rad = 0.0;
  p.gps_outage_start_s = 50.0;
  p.gps_outage_end_s = 100.0;
  const std::string tnr = TempPath("cruise.tnr"), truth = TempPath("cruise_truth.nav"),
                    out = TempPath("cruise.nav");
  WriteSynth(p, tnr, truth);
  const auto r = RunCommand(kTnav + " ins --imu " + tnr + " --out " + out + " --params consumer --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto s = RunCommand(kTnav + " ins score " + out + " " + truth + " --skip-s 45 --json");
  ASSERT_EQ(s.exit_code, 0) << s.err;
  // 40 s of coasting at 10 m/s: the velocity error stays a fraction of the speed (a false ZUPT would make
  // it 10 m/s and the position error hundreds of metres).
  EXPECT_LT(Num(s.out, "vel_n_rms_mps"), 1.0) << s.out;
  EXPECT_LT(Num(s.out, "vel_e_rms_mps"), 1.0) << s.out;
  EXPECT_LT(Num(s.out, "pos_h_max_m"), 40.0) << s.out;
}

TEST(TnavInsTnr, CorruptOrEmptyRecordingIsAnError) {
  const std::string empty = TempPath("empty.tnr"), garbage = TempPath("garbage.tnr"),
                    out = TempPath("bad.nav"), headonly = TempPath("headonly.tnr"),
                    noarray = TempPath("noarray.tnr");
  { std::ofstream(empty, std::ios::binary); }
  {
    std::ofstream g(garbage, std::ios::binary);
    for (int i = 0; i < 4096; ++i) g.put(static_cast<char>((i * 7919) & 0xff));
  }
  tn::host::Recording rec;
  std::vector<tn::host::SynthTruth> truth;
  std::string err;
  tn::host::SynthParams p = Drive();
  p.duration_s = 1.0;
  p.still_s = 1.0;
  ASSERT_TRUE(tn::host::GenerateSynthRecording(p, rec, truth, err)) << err;
  tn::host::Recording head = rec;
  head.frames.clear();
  ASSERT_TRUE(tn::host::WriteRecordingFile(headonly, head, err)) << err;
  tn::host::Recording gyro_only = rec;
  gyro_only.header.sensor_set &= ~static_cast<std::uint32_t>(tn::drivers::recording::kSensorAccelArray);
  gyro_only.header.array_sensor_count = 0;
  ASSERT_TRUE(tn::host::WriteRecordingFile(noarray, gyro_only, err)) << err;
  struct Case {
    std::string file, expect;
  };
  const Case cases[] = {
      {empty, empty + ": not a readable tetranav recording"},
      {garbage, garbage + ": not a readable tetranav recording"},
      {headonly, headonly + ": the recording holds no valid frames"},
      {noarray, noarray + ": the recording has no 4-sensor accelerometer array"},
  };
  { std::ofstream(out) << "good\n"; }
  for (const Case& c : cases) {
    const auto r = RunCommand(kTnav + " ins --imu " + c.file + " --out " + out);
    EXPECT_EQ(tn::test::ReadWholeFile(out), "good\n") << c.file;  // a good solution is never replaced
    EXPECT_EQ(r.exit_code, 1) << c.file << ": " << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << r.err;
  }
  // A recording brings its own GPS, magnetometer and barometer.
  const auto r = RunCommand(kTnav + " ins --imu " + headonly + " --gnss " + headonly + " --out " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("do not go with a .tnr input"), std::string::npos) << r.err;
}

}  // namespace
