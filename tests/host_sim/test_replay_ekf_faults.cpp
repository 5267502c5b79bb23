// The unit's estimator (NavSystem on math/ins/ins_filter) through tetranav-sim, on the synthetic drive
// (host_sim/synth_recording.hpp, an independent forward model: its truth is the reference) with the faults of
// `tnav faults` (host_sim/synth_faults.hpp) injected. Each bound says what the fault must not do:
//  - one GPS fix moved 1 km north: rejected by the gate (gnss_pos_rejected 1), the solution stays within 3 m;
//  - a magnetic disturbance of (5000, -3000, 2000) nT for 10 s: the heading stays within 3 deg of truth;
//  - a 1 s IMU dropout: bridged, tilt within 1 deg and heading within 3 deg of truth from 5 s after it;
//  - a z-gyro bias ramping from 0 to 2 deg/s: the compass keeps the heading within 5 deg (old filter: 37
//  deg);
//  - a 65 s GPS outage: the GPS mode shown is 1 (no fix), not 3, sixty seconds into it; the receiver that
//  comes
//    back 1 km away is accepted (the solution follows it within 10 m);
//  - no GPS for the first 45 s: attitude-only rows carry no latitude (empty CSV cells), POS says so.
#include <gtest/gtest.h>

#include <GeographicLib/Geodesic.hpp>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "host_sim/recording_io.hpp"
#include "host_sim/synth_faults.hpp"
#include "host_sim/synth_recording.hpp"
#include "tests/host_sim/tool_run.hpp"

namespace {

const std::string kSim = TETRANAV_BIN_DIR "/tetranav-sim";
constexpr double kPi = 3.14159265358979323846;

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  std::string c;
  while (std::getline(ss, c, ',')) cells.push_back(c);
  if (!line.empty() && line.back() == ',') cells.push_back("");
  return cells;
}

struct SimRun {
  std::vector<std::string> head;
  std::vector<std::vector<std::string>> rows;
  std::vector<tn::host::SynthTruth> truth;
  std::string console;
  int Col(const std::string& name) const {
    for (std::size_t i = 0; i < head.size(); ++i) {
      if (head[i] == name) return static_cast<int>(i);
    }
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
  double Num(const std::vector<std::string>& r, const std::string& name) const {
    return std::stod(r[static_cast<std::size_t>(Col(name))]);
  }
  const tn::host::SynthTruth& TruthAt(double t_s) const {
    const auto k = static_cast<std::size_t>(std::llround(t_s * 200.0));
    return truth.at(std::min(k, truth.size() - 1));
  }
  double PosErr(const std::vector<std::string>& r) const {
    const auto& t = TruthAt(Num(r, "t_s"));
    double d = 0;
    GeographicLib::Geodesic::WGS84().Inverse(t.lat_deg, t.lon_deg, Num(r, "lat_deg"), Num(r, "lon_deg"), d);
    return d;
  }
  double YawErrDeg(const std::vector<std::string>& r) const {
    const auto& t = TruthAt(Num(r, "t_s"));
    return std::fabs(std::remainder(Num(r, "yaw_deg") - t.yaw_rad * 180.0 / kPi, 360.0));
  }
  double TiltErrDeg(const std::vector<std::string>& r) const {
    const auto& t = TruthAt(Num(r, "t_s"));
    return std::max(std::fabs(Num(r, "roll_deg") - t.roll_rad * 180.0 / kPi),
                    std::fabs(Num(r, "pitch_deg") - t.pitch_rad * 180.0 / kPi));
  }
};

// Generates the drive, applies `plan` (and `edit` to every frame), replays it through tetranav-sim.
template <typename Edit>
SimRun Replay(double duration_s, const tn::host::FaultPlan& plan, Edit edit,
              const std::string& console_script, double line_gap_s) {
  SimRun run;
  tn::host::SynthParams p;
  p.duration_s = duration_s;
  p.seed = 7;
  tn::host::Recording rec;
  std::string err;
  EXPECT_TRUE(tn::host::GenerateSynthRecording(p, rec, run.truth, err)) << err;
  tn::host::Recording out = rec;
  out.frames.clear();
  for (auto f : rec.frames) {
    edit(f);
    if (tn::host::ApplyFaults(plan, f)) out.frames.push_back(f);
  }
  const std::string tnr = tn::test::TempPath("ekf_faults.tnr"), csv = tn::test::TempPath("ekf_faults.csv");
  EXPECT_TRUE(tn::host::WriteRecordingFile(tnr, out, err)) << err;
  char gap[32];
  std::snprintf(gap, sizeof gap, "%.1f", line_gap_s);
  const tn::test::ToolResult r =
      tn::test::RunCommand("printf '" + console_script + "' | " + kSim + " --replay '" + tnr +
                           "' --line-gap-s " + gap + " --out '" + csv + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  run.console = r.out;
  std::ifstream in(csv);
  std::string line;
  EXPECT_TRUE(std::getline(in, line));
  run.head = Split(line);
  while (std::getline(in, line)) {
    run.rows.push_back(Split(line));
    EXPECT_EQ(run.rows.back().size(), run.head.size()) << line;
  }
  std::remove(tnr.c_str());
  std::remove(csv.c_str());
  return run;
}

void NoEdit(tn::drivers::recording::Frame&) {}

TEST(ReplayEkfFaults, JumpMagDisturbanceAndImuDropout) {
  tn::host::FaultPlan plan;
  plan.gps_jump = {true, 60.0, 1.0};  // the one fix at 60.1 s
  plan.gps_jump_north_m = 1000.0;
  plan.mag_disturbance = {true, 70.0, 10.0};
  plan.mag_disturbance_nt[0] = 5000.0;
  plan.mag_disturbance_nt[1] = -3000.0;
  plan.mag_disturbance_nt[2] = 2000.0;
  plan.imu_dropout = {true, 90.0, 1.0};
  const SimRun run = Replay(110.0, plan, NoEdit, "EKF\\n", 109.0);
  ASSERT_FALSE(run.rows.empty());
  double worst_jump = 0, worst_mag_yaw = 0, worst_after_tilt = 0, worst_after_yaw = 0, rejected_at_66 = -1;
  for (const auto& r : run.rows) {
    const double t = run.Num(r, "t_s");
    if (t >= 59.0 && t < 66.0) {
      worst_jump = std::max(worst_jump, run.PosErr(r));
      rejected_at_66 = run.Num(r, "gnss_pos_rejected");
    }
    if (t >= 70.0 && t < 82.0) worst_mag_yaw = std::max(worst_mag_yaw, run.YawErrDeg(r));
    if (t >= 96.0) {
      worst_after_tilt = std::max(worst_after_tilt, run.TiltErrDeg(r));
      worst_after_yaw = std::max(worst_after_yaw, run.YawErrDeg(r));
    }
  }
  const auto& last = run.rows.back();
  std::printf(
      "jump: worst position error %.2f m, gnss_pos rejected %.0f at 66 s (%.0f at the end); mag disturbance: "
      "worst yaw error %.2f deg; "
      "after the IMU dropout: tilt %.2f deg, yaw %.2f deg\n",
      worst_jump, rejected_at_66, run.Num(last, "gnss_pos_rejected"), worst_mag_yaw, worst_after_tilt,
      worst_after_yaw);
  EXPECT_EQ(rejected_at_66, 1.0);  // the jumped fix, and only it
  EXPECT_LT(worst_jump, 3.0);
  EXPECT_LT(worst_mag_yaw, 3.0);
  EXPECT_LT(worst_after_tilt, 1.0);
  EXPECT_LT(worst_after_yaw, 3.0);
  EXPECT_LT(run.PosErr(last), 3.0);
  EXPECT_NE(run.console.find("EKF gnss_pos ratio "), std::string::npos) << run.console;
}

TEST(ReplayEkfFaults, GyroBiasRampKeepsTheHeading) {
  // z gyro (LISY300 z reading, rad/s) offset ramping from 0 at 35 s to 2 deg/s at 95 s, then held.
  const auto ramp = [](tn::drivers::recording::Frame& f) {
    if (f.type != tn::drivers::recording::FrameType::kGyro) return;
    const double t = static_cast<double>(f.t_us) * 1e-6;
    const double frac = std::min(1.0, std::max(0.0, (t - 35.0) / 60.0));
    f.values[2] += static_cast<float>(frac * 2.0 * kPi / 180.0);
  };
  const SimRun run = Replay(110.0, tn::host::FaultPlan{}, ramp, "", 200.0);
  double worst = 0;
  for (const auto& r : run.rows) {
    if (run.Num(r, "t_s") >= 15.0 && run.Num(r, "aligned") == 1.0) worst = std::max(worst, run.YawErrDeg(r));
  }
  std::printf(
      "2 deg/s z-gyro bias ramp: worst heading error %.2f deg, z bias estimate at the end %.3f deg/s\n",
      worst, run.Num(run.rows.back(), "gyro_bias_z_dps"));
  EXPECT_LT(worst, 5.0);
  EXPECT_NEAR(run.Num(run.rows.back(), "gyro_bias_z_dps"), 2.0, 0.3);
}

TEST(ReplayEkfFaults, OutageFixModeAndReacquisitionOneKilometreAway) {
  tn::host::FaultPlan plan;
  plan.gps_outage = {true, 40.0, 65.0};
  plan.gps_jump = {true, 105.0, 100.0};  // the receiver comes back 1 km north and stays there
  plan.gps_jump_north_m = 1000.0;
  const SimRun run = Replay(125.0, plan, NoEdit, "", 200.0);
  bool checked = false;
  for (const auto& r : run.rows) {
    const double t = run.Num(r, "t_s");
    if (t >= 100.0 && t < 100.2) {
      EXPECT_NE(run.Num(r, "gps_fix"), 3.0) << "t " << t;
      EXPECT_EQ(run.Num(r, "gps_fix"), 1.0) << "t " << t;
      EXPECT_GT(run.Num(r, "gps_fix_age_s"), 55.0);
      checked = true;
    }
  }
  EXPECT_TRUE(checked);
  const auto& last = run.rows.back();
  const double t = run.Num(last, "t_s");
  // Truth moved 1000 m north (1 arc-minute = 1852 m): the receiver's position the solution must follow.
  const auto& tr = run.TruthAt(t);
  double d = 0;
  GeographicLib::Geodesic::WGS84().Inverse(tr.lat_deg + 1000.0 / 1852.0 / 60.0, tr.lon_deg,
                                           run.Num(last, "lat_deg"), run.Num(last, "lon_deg"), d);
  std::printf(
      "re-acquisition 1 km away: %.2f m from the receiver's fix at %.1f s, gnss_pos used %.0f rejected "
      "%.0f\n",
      d, t, run.Num(last, "gnss_pos_used"), run.Num(last, "gnss_pos_rejected"));
  EXPECT_LT(d, 10.0);
  EXPECT_EQ(run.Num(last, "gps_fix"), 3.0);
  EXPECT_EQ(run.Num(last, "position_aided"), 1.0);
}

TEST(ReplayEkfFaults, AttitudeOnlyShowsNoLatitude) {
  tn::host::FaultPlan plan;
  plan.gps_outage = {true, 0.0, 45.0};
  const SimRun run = Replay(60.0, plan, NoEdit, "\\nPOS\\n", 20.0);  // POS at 40 s
  int attitude_only = 0;
  for (const auto& r : run.rows) {
    const double t = run.Num(r, "t_s");
    if (t > 31.0 && t < 44.0 && run.Num(r, "aligned") == 1.0) {
      EXPECT_EQ(r[static_cast<std::size_t>(run.Col("lat_deg"))], "") << "t " << t;
      EXPECT_EQ(r[static_cast<std::size_t>(run.Col("lon_deg"))], "") << "t " << t;
      EXPECT_EQ(run.Num(r, "position_valid"), 0.0);
      ++attitude_only;
    }
  }
  EXPECT_GT(attitude_only, 100);
  const std::size_t pos = run.console.find("POS aligned 1 ");
  ASSERT_NE(pos, std::string::npos) << run.console;
  const std::string pos_line = run.console.substr(pos, run.console.find('\n', pos) - pos);
  EXPECT_NE(pos_line.find("position unknown"), std::string::npos) << pos_line;
  EXPECT_EQ(pos_line.find("lat_deg"), std::string::npos) << pos_line;
  // After the first fix (45.1 s) the position is there.
  EXPECT_EQ(run.Num(run.rows.back(), "position_valid"), 1.0);
  EXPECT_LT(run.PosErr(run.rows.back()), 5.0);
  // The first fix is taken as the position and velocity; the attitude and the gyro biases learned while
  // attitude-only are kept (the drive's gyros have no bias: the estimates stay near 0). Restarting the
  // estimator there instead (as before) gave biases up to 1.6 deg/s within 5 s and a heading RMS of 4.4 deg
  // over 45-60 s.
  double worst_bias_dps = 0, yaw_sq = 0;
  int n = 0;
  for (const auto& r : run.rows) {
    if (run.Num(r, "t_s") < 45.3 || run.Num(r, "position_valid") != 1.0) continue;
    for (const char* c : {"gyro_bias_x_dps", "gyro_bias_y_dps", "gyro_bias_z_dps"}) {
      worst_bias_dps = std::max(worst_bias_dps, std::fabs(run.Num(r, c)));
    }
    yaw_sq += run.YawErrDeg(r) * run.YawErrDeg(r);
    ++n;
  }
  ASSERT_GT(n, 100);
  const double yaw_rms = std::sqrt(yaw_sq / n);
  std::printf("after the first fix: worst gyro bias estimate %.3f deg/s, heading RMS %.2f deg\n",
              worst_bias_dps, yaw_rms);
  EXPECT_LT(worst_bias_dps, 0.3);
  EXPECT_LT(yaw_rms, 2.5);
}

}  // namespace
