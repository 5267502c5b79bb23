// tnav ins takes the IMU rate of a text set from the data: a 10 Hz file whose times are rounded to the
// microsecond is not read as gaps, and an --imu-rate-hz that does not fit the data is an error, not silent
// gaps. The IMU is at rest with a known attitude (closed form: the specific force is gravity's reaction and
// the rate the Earth's, rotated into the body), so the attitude must stay where it started.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/host_sim/tool_run.hpp"

namespace {

using tn::test::RunCommand;
using tn::test::TempPath;

const std::string kTnav = TETRANAV_BIN_DIR "/tnav";
constexpr double kPi = 3.14159265358979323846;
constexpr double kG = 9.80665;  // |f| at rest (the filter's normal gravity at 45 deg differs by 0.01 %)
constexpr double kEarthRate_radps = 7.292115e-5;  // WGS84

// Writes `seconds` of a resting IMU at roll 0, pitch pitch_deg, yaw 0, latitude 45 deg, rate_hz: increments
// over each interval, times t0 + k / rate_hz printed with 6 decimals (rounded, as real files are).
void WriteRestingImu(const std::string& path, double rate_hz, double seconds, double pitch_deg) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  ASSERT_NE(f, nullptr);
  const double th = pitch_deg * kPi / 180.0, lat = 45.0 * kPi / 180.0;
  // Body from NED for a pitch th: the transpose of Ry(th).
  const double f_b[3] = {kG * std::sin(th), 0.0, -kG * std::cos(th)};
  const double w_n[3] = {kEarthRate_radps * std::cos(lat), 0.0, -kEarthRate_radps * std::sin(lat)};
  const double w_b[3] = {std::cos(th) * w_n[0] - std::sin(th) * w_n[2], w_n[1],
                         std::sin(th) * w_n[0] + std::cos(th) * w_n[2]};
  const double t0 = 1000.1234567;
  const int n = static_cast<int>(seconds * rate_hz);
  double t_prev = t0;
  for (int k = 1; k <= n; ++k) {
    const double t = t0 + k / rate_hz;
    char tb[32];
    std::snprintf(tb, sizeof tb, "%.6f", t);
    const double dt = std::stod(tb) - t_prev;  // the interval the file says
    t_prev = std::stod(tb);
    std::fprintf(f, "%s %.12e %.12e %.12e %.12e %.12e %.12e\n", tb, w_b[0] * dt, w_b[1] * dt, w_b[2] * dt,
                 f_b[0] * dt, f_b[1] * dt, f_b[2] * dt);
  }
  std::fclose(f);
}

// The last row's roll and pitch (deg) of a FILE.nav.
bool LastAttitude(const std::string& nav, double* roll, double* pitch) {
  std::ifstream in(nav);
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] != '#') last = line;
  }
  std::istringstream ss(last);
  double v[11];
  for (double& x : v) {
    if (!(ss >> x)) return false;
  }
  *roll = v[8];
  *pitch = v[9];
  return true;
}

const std::string kInit = " --init-lla-deg-m 45,0,0 --init-vel-ned-mps 0,0,0 --init-att-deg 0,10,0";

// tnav ins without --imu-rate-hz on `seconds` at rest at rate_hz: no IMU gap, roll 0 and pitch 10 deg at the
// end.
void ExpectRestsWithoutGaps(double rate_hz, double seconds) {
  const std::string imu = TempPath("rate_n.txt"), nav = TempPath("rate_n.nav");
  ASSERT_NO_FATAL_FAILURE(WriteRestingImu(imu, rate_hz, seconds, 10.0));
  const auto r = RunCommand(kTnav + " ins --imu '" + imu + "' --out '" + nav + "'" + kInit + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"imu_gaps\": 0,"), std::string::npos) << r.out;
  double roll = 0, pitch = 0;
  ASSERT_TRUE(LastAttitude(nav, &roll, &pitch));
  EXPECT_NEAR(roll, 0.0, 0.2);
  EXPECT_NEAR(pitch, 10.0, 0.2);
}

// GIVEN 100 s of a resting IMU at 10 Hz (times rounded to the microsecond) and no --imu-rate-hz
// WHEN tnav ins runs from the known start
// THEN no interval is read as a gap and the attitude stays at roll 0, pitch 10 deg
TEST(TnavInsRate, TenHertzWithoutRateIsNotReadAsGaps) { ExpectRestsWithoutGaps(10.0, 100.0); }

// The same data at 50, 100, 200 and 400 Hz (the rates flight logs record) without --imu-rate-hz.
TEST(TnavInsRate, RestingAttitudeHoldsAtFlightLogRates) {
  for (double rate : {50.0, 100.0, 200.0, 400.0}) {
    SCOPED_TRACE(rate);
    ExpectRestsWithoutGaps(rate, 20.0);
  }
}

// GIVEN the 10 Hz file WHEN --imu-rate-hz 200 is given THEN tnav ins refuses it (exit 2) with one line naming
// the option and the data's rate, instead of reading every sample as a gap.
TEST(TnavInsRate, MismatchedRateIsAnError) {
  const std::string imu = TempPath("rate10m.txt"), nav = TempPath("rate10m.nav");
  ASSERT_NO_FATAL_FAILURE(WriteRestingImu(imu, 10.0, 10.0, 10.0));
  const auto r =
      RunCommand(kTnav + " ins --imu '" + imu + "' --out '" + nav + "'" + kInit + " --imu-rate-hz 200");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--imu-rate-hz 200 does not match the data"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("about 10 Hz"), std::string::npos) << r.err;
  // The matching rate is accepted.
  const auto ok =
      RunCommand(kTnav + " ins --imu '" + imu + "' --out '" + nav + "'" + kInit + " --imu-rate-hz 10");
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
}

}  // namespace
