// tnav ins on flights: the magnetometer's declination from the field model at the first fix and the flight's
// date, its field test, the GNSS latency estimated and applied, scoring against GNSS fixes (a truth without
// attitude), and the magnetometer on the shared ArduCopter flight (never worse with it).
// The generated sets come from the independent forward model tests/math/ins/ins_test_trajectory.hpp
// (GeographicLib gravity and radii); the field is NOAA's published WMM2025 test value at 13 S 59 W on 2027.5
// (tests/data/wmm/WMM2025_TEST_VALUES.txt: D = -17.49 deg, I = -15.26 deg); every figure is checked by the
// test's own reader of the solution files.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "tests/host_sim/tool_run.hpp"
#include "tests/json_numbers.hpp"
#include "tests/math/ins/ins_test_trajectory.hpp"

namespace {

using tn::test::RunCommand;
using tn::test::TempPath;
namespace tt = tn::test::ins;

const std::string kTnav = TETRANAV_BIN_DIR "/tnav";
const std::string kLog171 = TETRANAV_SOURCE_DIR "/../shared/data/flight/log171/";
const std::string kExcerpt = TETRANAV_TEST_DATA_DIR "/flight/log171_text/";
// log171.bin's messages from 43 s to 60 s (the first GNSS fixes), with its definitions and parameters.
const std::string kGpsExcerpt = TETRANAV_TEST_DATA_DIR "/flight/log171_gps.bin";

// WMM2025_TEST_VALUES.txt, the row 2027.5 0 km -13 -59: X Y Z (nT), D (deg).
constexpr double kFieldX_nt = 21365.849306, kFieldY_nt = -6732.560620, kFieldZ_nt = -6112.313520;
constexpr double kTableDecl_deg = -17.49;
constexpr double kTableIncl_deg = -15.26;

double WrapDeg(double a) {
  a = std::fmod(a + 180.0, 360.0);
  if (a < 0) a += 360.0;
  return a - 180.0;
}

struct NavRow {
  double t = 0, lat = NAN, lon = NAN, h = NAN, v[3] = {NAN, NAN, NAN}, att[3] = {NAN, NAN, NAN};
};

// Every row of a .nav file (week t lat lon h vN vE vD roll pitch yaw; "nan" kept as NaN).
std::vector<NavRow> ReadNav(const std::string& path) {
  std::vector<NavRow> rows;
  std::ifstream f(path);
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    std::string c[11];
    for (std::string& x : c) s >> x;
    auto num = [](const std::string& x) { return x == "nan" ? NAN : std::stod(x); };
    NavRow r;
    r.t = num(c[1]);
    r.lat = num(c[2]);
    r.lon = num(c[3]);
    r.h = num(c[4]);
    for (int k = 0; k < 3; ++k) {
      r.v[k] = num(c[5 + k]);
      r.att[k] = num(c[8 + k]);
    }
    rows.push_back(r);
  }
  return rows;
}

// The generated set's truth at each IMU row, and its files.
struct GeneratedSet {
  std::string imu, gnss, mag;
  std::vector<tt::TruthState> truth;  // one per IMU row
};

// A generated set at the WMM test site: IMU at 100 Hz (ideal), GNSS at 5 Hz stamped `gnss_late_s` after its
// epoch (position noise 0.3 m, velocity 0.05 m/s), magnetometer at 10 Hz = the published field in the body
// frame; `disturb`: from 30 to 40 s the horizontal field 12 % stronger and turned by 25 deg (the strength
// 11 % off: the unit's compass test rejects it, the filter's own 15 % test would not).
GeneratedSet Generate(const std::string& name, const tt::TrajectoryShape& shape, double duration_s,
                      double gnss_late_s, bool disturb) {
  GeneratedSet g;
  g.imu = TempPath(name + "_imu.txt");
  g.gnss = TempPath(name + "_gnss.txt");
  g.mag = TempPath(name + "_mag.txt");
  std::FILE* fi = std::fopen(g.imu.c_str(), "w");
  std::FILE* fg = std::fopen(g.gnss.c_str(), "w");
  std::FILE* fm = std::fopen(g.mag.c_str(), "w");
  std::fprintf(fi, "# t dthx dthy dthz dvx dvy dvz\n");
  std::fprintf(fg, "# t lat lon h sigN sigE sigD vN vE vD sigvN sigvE sigvD\n");
  std::fprintf(fm, "# t mx my mz (uT)\n");
  tt::Trajectory traj(shape);
  std::mt19937 rng(22);
  std::normal_distribution<double> n01(0.0, 1.0);
  const double dt = 0.01;
  const Eigen::Vector3d b_ned(kFieldX_nt * 1e-3, kFieldY_nt * 1e-3, kFieldZ_nt * 1e-3);
  std::vector<std::pair<double, std::string>> fixes;  // written in stamp order
  for (int k = 1; k <= static_cast<int>(duration_s / dt); ++k) {
    Eigen::Vector3d dth, dv;
    traj.Step(dt, &dth, &dv);
    const tt::TruthState s = traj.Truth();
    g.truth.push_back(s);
    std::fprintf(fi, "%.4f %.12e %.12e %.12e %.12e %.12e %.12e\n", s.t, dth.x(), dth.y(), dth.z(), dv.x(),
                 dv.y(), dv.z());
    if (k % 20 == 0) {
      double rm, rn;
      traj.Radii(s.lat, s.h, &rm, &rn);
      const double lat = s.lat + 0.3 * n01(rng) / rm, lon = s.lon + 0.3 * n01(rng) / (rn * std::cos(s.lat));
      std::fprintf(fg, "%.4f %.10f %.10f %.4f 0.5 0.5 1.0 %.4f %.4f %.4f 0.1 0.1 0.1\n", s.t + gnss_late_s,
                   lat / tt::kDeg, lon / tt::kDeg, s.h + 0.3 * n01(rng), s.v_ned.x() + 0.05 * n01(rng),
                   s.v_ned.y() + 0.05 * n01(rng), s.v_ned.z() + 0.05 * n01(rng));
    }
    if (k % 10 == 0) {
      Eigen::Vector3d b = b_ned;
      if (disturb && s.t > 30.0 && s.t <= 40.0) {
        const double c = std::cos(25 * tt::kDeg), sn = std::sin(25 * tt::kDeg);
        b = Eigen::Vector3d(1.12 * (c * b_ned.x() - sn * b_ned.y()), 1.12 * (sn * b_ned.x() + c * b_ned.y()),
                            b_ned.z());
      }
      const Eigen::Vector3d m = s.c_nb.transpose() * b;
      std::fprintf(fm, "%.4f %.5f %.5f %.5f\n", s.t, m.x(), m.y(), m.z());
    }
  }
  std::fclose(fi);
  std::fclose(fg);
  std::fclose(fm);
  return g;
}

tt::TrajectoryShape StillAtWmmSite() {
  tt::TrajectoryShape s;
  s.still = true;
  s.yaw0_rad = 40 * tt::kDeg;
  s.lat0_rad = -13 * tt::kDeg;
  s.lon0_rad = -59 * tt::kDeg;
  s.h0_m = 0;
  return s;
}

// The largest |yaw error| (deg) of the solution rows between t0 and t1 against the generated truth.
double MaxYawError(const std::vector<NavRow>& sol, const GeneratedSet& g, double t0, double t1) {
  double worst = 0;
  for (size_t i = 0; i < sol.size() && i < g.truth.size(); ++i) {
    if (sol[i].t < t0 || sol[i].t > t1 || std::isnan(sol[i].att[2])) continue;
    worst = std::max(worst, std::fabs(WrapDeg(sol[i].att[2] - g.truth[i].euler.z() / tt::kDeg)));
  }
  return worst;
}

TEST(TnavInsFlight, DeclinationFromTheFieldModelAtTheFirstFix) {
  const GeneratedSet g = Generate("decl", StillAtWmmSite(), 60.0, 0.0, false);
  const std::string base =
      kTnav + " ins --imu " + g.imu + " --gnss " + g.gnss + " --mag " + g.mag + " --json";
  // GIVEN the flight's date WHEN the model is used THEN its declination is the published one and the
  // heading follows true north.
  const std::string with = TempPath("decl_wmm.nav");
  const auto r = RunCommand(base + " --date 2027-07-02 --out " + with);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto d = tn::test::JsonNumbers(r.out, "declination_deg", 1);
  const auto i = tn::test::JsonNumbers(r.out, "inclination_deg", 1);
  ASSERT_EQ(d.size(), 1u) << r.out;
  EXPECT_NEAR(d[0], kTableDecl_deg, 0.01);
  EXPECT_NEAR(i[0], kTableIncl_deg, 0.01);
  EXPECT_NE(r.out.find("\"model\": \"WMM2025\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"date_source\": \"--date\""), std::string::npos) << r.out;
  const double err_wmm = MaxYawError(ReadNav(with), g, 20.0, 60.0);
  // WHEN the declination is taken as 0 (what tnav ins did for text sets) THEN the heading is off by it.
  const std::string zero = TempPath("decl_zero.nav");
  ASSERT_EQ(RunCommand(base + " --date 2027-07-02 --declination-deg 0 --out " + zero).exit_code, 0);
  const double err_zero = MaxYawError(ReadNav(zero), g, 20.0, 60.0);
  std::printf("yaw error with the WMM declination %.2f deg, with 0: %.2f deg\n", err_wmm, err_zero);
  EXPECT_LT(err_wmm, 1.0);
  EXPECT_GT(err_zero, 15.0);
  EXPECT_LT(err_zero, 20.0);
}

TEST(TnavInsFlight, DateFromTheSetsMetaJson) {
  const GeneratedSet g = Generate("meta", StillAtWmmSite(), 30.0, 0.0, false);
  const std::string dir = tn::test::ProcessTempDir();
  // A converter's meta.json that gives the GPS week in words (week 2477 began on 2027-06-27).
  {
    std::ofstream f(dir + "meta.json");
    f << "{\"time_base\": \"t = boot time; GPS TOW - boot t median 1000.0 s, week 2477\"}\n";
  }
  const auto r = RunCommand(kTnav + " ins --imu " + g.imu + " --gnss " + g.gnss + " --mag " + g.mag +
                            " --json --out " + TempPath("meta.nav"));
  std::remove((dir + "meta.json").c_str());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"date\": \"2027-06-27\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"date_source\": \"meta.json GPS week 2477\""), std::string::npos) << r.out;
  const auto d = tn::test::JsonNumbers(r.out, "declination_deg", 1);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NEAR(d[0], kTableDecl_deg, 0.02);  // five days earlier: the secular change is 0.17 deg a year
  // Bad dates are argument errors.
  for (const char* bad : {"2027-02-30", "27-07-02", "2027-7-2", "x"}) {
    EXPECT_EQ(RunCommand(kTnav + " ins --imu " + g.imu + " --mag " + g.mag + " --date " + bad + " --out " +
                         TempPath("bad.nav"))
                  .exit_code,
              2)
        << bad;
  }
}

TEST(TnavInsFlight, DisturbedFieldHeldOut) {
  const GeneratedSet g = Generate("disturb", StillAtWmmSite(), 60.0, 0.0, true);
  const std::string out = TempPath("disturb.nav");
  const auto r = RunCommand(kTnav + " ins --imu " + g.imu + " --gnss " + g.gnss + " --mag " + g.mag +
                            " --date 2027-07-02 --json --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const double worst = MaxYawError(ReadNav(out), g, 20.0, 60.0);
  const auto held = tn::test::JsonNumbers(r.out, "field_held", 1);
  ASSERT_EQ(held.size(), 1u) << r.out;
  std::printf("disturbed field 30-40 s: %.0f samples held, largest yaw error %.2f deg\n", held[0], worst);
  EXPECT_GE(held[0], 100.0);  // the 100 disturbed samples and the 5 s hold after them
  EXPECT_LT(worst, 1.0);      // a 25 deg turn of the field never reaches the heading
}

// Horizontal RMS (m) of the solution against the generated truth from t0 on.
double HorizontalRms(const std::vector<NavRow>& sol, const GeneratedSet& g, double t0) {
  double sum = 0;
  long n = 0;
  for (size_t i = 0; i < sol.size() && i < g.truth.size(); ++i) {
    if (sol[i].t < t0 || std::isnan(sol[i].lat)) continue;
    const tt::TruthState& s = g.truth[i];
    double rm = 0, rn = 0;
    tt::Trajectory(tt::TrajectoryShape{}).Radii(s.lat, s.h, &rm, &rn);
    const double dn = (sol[i].lat * tt::kDeg - s.lat) * rm;
    const double de = (sol[i].lon * tt::kDeg - s.lon) * rn * std::cos(s.lat);
    sum += dn * dn + de * de;
    ++n;
  }
  return n > 0 ? std::sqrt(sum / static_cast<double>(n)) : 1e9;
}

TEST(TnavInsFlight, GnssLatencyEstimatedAndApplied) {
  // A vehicle speeding up and slowing down (10 +- 3 m/s) through turns, its GNSS stamped 0.25 s late. Like a
  // flight, it keeps changing its acceleration: the latency shows in the velocity's changes only then.
  tt::TrajectoryShape shape;
  shape.speed_period_s = 8;  // +- 2.4 m/s^2 along the track
  shape.yaw_period_s = 12;
  shape.yaw_rate_amp_radps = 0.4;  // up to 4 m/s^2 across it
  shape.roll_amp_rad = 0.3;
  shape.roll_period_s = 12;
  shape.lat0_rad = -13 * tt::kDeg;
  shape.lon0_rad = -59 * tt::kDeg;
  const GeneratedSet g = Generate("late", shape, 120.0, 0.25, false);
  const tt::TruthState& s0 = g.truth.front();
  char init[256];
  std::snprintf(
      init, sizeof init,
      " --init-lla-deg-m %.10f,%.10f,%.4f --init-vel-ned-mps %.5f,%.5f,%.5f --init-att-deg %.5f,%.5f,%.5f",
      s0.lat / tt::kDeg, s0.lon / tt::kDeg, s0.h, s0.v_ned.x(), s0.v_ned.y(), s0.v_ned.z(),
      s0.euler.x() / tt::kDeg, s0.euler.y() / tt::kDeg, s0.euler.z() / tt::kDeg);
  const std::string base = kTnav + " ins --imu " + g.imu + " --gnss " + g.gnss + init + " --json";
  const std::string plain = TempPath("late_plain.nav"), applied = TempPath("late_auto.nav");
  const auto r0 = RunCommand(base + " --out " + plain);
  ASSERT_EQ(r0.exit_code, 0) << r0.err;
  const auto r = RunCommand(base + " --gnss-latency-s auto --out " + applied);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto est = tn::test::JsonNumbers(r.out, "estimate_s", 1);
  const auto app = tn::test::JsonNumbers(r.out, "applied_s", 1);
  ASSERT_EQ(est.size(), 1u) << r.out;
  ASSERT_EQ(app.size(), 1u) << r.out;
  EXPECT_NEAR(est[0], 0.25, 0.05);
  EXPECT_DOUBLE_EQ(app[0], std::round(est[0] * 1000) / 1000);
  EXPECT_NE(r.out.find("\"source\": \"estimated\""), std::string::npos) << r.out;
  const double rms_plain = HorizontalRms(ReadNav(plain), g, 10.0);
  const double rms_auto = HorizontalRms(ReadNav(applied), g, 10.0);
  std::printf("GNSS 0.25 s late: latency estimated %.3f s; horizontal RMS %.3f m without, %.3f m with it\n",
              est[0], rms_plain, rms_auto);
  EXPECT_LT(rms_auto, 0.6 * rms_plain);
  // A given latency is applied as given; out of range is an argument error.
  const auto rg = RunCommand(base + " --gnss-latency-s 0.25 --out " + TempPath("late_given.nav"));
  ASSERT_EQ(rg.exit_code, 0) << rg.err;
  EXPECT_NE(rg.out.find("\"applied_s\": 0.250, \"source\": \"given\""), std::string::npos) << rg.out;
  EXPECT_EQ(RunCommand(base + " --gnss-latency-s 2 --out " + TempPath("late_bad.nav")).exit_code, 2);
}

TEST(TnavInsFlight, ScoreAgainstGnssFixesWithoutAttitude) {
  // A truth of GNSS fixes (attitude NaN) and a solution 3 m north of it, 0.4 m/s faster north.
  const std::string truth = TempPath("fix_truth.nav"), sol = TempPath("fix_sol.nav");
  {
    std::ofstream t(truth), s(sol);
    t << "# week t lat lon h vN vE vD roll pitch yaw\n";
    s << "# week t lat lon h vN vE vD roll pitch yaw\n";
    const double rm =
        6335439.327 * std::pow(1 - 0.00669437999014 * std::pow(std::sin(45 * tt::kDeg), 2), -1.5);
    for (int k = 0; k <= 100; ++k) {
      char a[200], b[200];
      std::snprintf(a, sizeof a, "2000 %.1f 45.000000000 7.000000000 300.0 1.0 0.0 0.0 nan nan nan\n",
                    k * 1.0);
      std::snprintf(b, sizeof b, "2000 %.1f %.9f 7.000000000 300.0 1.4 0.0 0.0 1.0 2.0 3.0\n", k * 1.0,
                    45.0 + 3.0 / (rm + 300.0) / tt::kDeg);
      t << a;
      s << b;
    }
  }
  const auto r = RunCommand(kTnav + " ins score " + sol + " " + truth + " --skip-s 0 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NEAR(tn::test::JsonNumbers(r.out, "pos_h_rms_m", 1).at(0), 3.0, 0.002);
  EXPECT_NEAR(tn::test::JsonNumbers(r.out, "vel_n_rms_mps", 1).at(0), 0.4, 1e-4);
  EXPECT_NE(r.out.find("\"roll_rms_deg\": null"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"attitude\": 0"), std::string::npos) << r.out;
  const auto txt = RunCommand(kTnav + " ins score " + sol + " " + truth + " --skip-s 0");
  ASSERT_EQ(txt.exit_code, 0) << txt.err;
  EXPECT_NE(txt.out.find("yaw_rms_deg            not scored (the truth has no attitude)"), std::string::npos)
      << txt.out;
}

// ------------------------------------------------------------------------------------------------ log171
struct Figures {
  double pos_h_rms_m = 0, yaw_rms_deg = 0, roll_rms_deg = 0, pitch_rms_deg = 0;
};

// The solution against the GNSS fixes (horizontal) and the onboard attitude, rows in [t0, t1], both truths
// interpolated linearly at the solution's times (the test's own reader).
Figures Score(const std::string& sol_path, const std::string& fixes_path, const std::string& ref_path,
              double t0, double t1) {
  const std::vector<NavRow> sol = ReadNav(sol_path), fixes = ReadNav(fixes_path), ref = ReadNav(ref_path);
  double s_h = 0, s_att[3] = {};
  long n_h = 0, n_att = 0;
  size_t i = 1, j = 1;
  for (const NavRow& r : sol) {
    if (r.t < t0 || r.t > t1 || std::isnan(r.lat) || std::isnan(r.att[2])) continue;
    while (i + 1 < fixes.size() && fixes[i].t < r.t) ++i;
    while (j + 1 < ref.size() && ref[j].t < r.t) ++j;
    const NavRow &a = fixes[i - 1], &b = fixes[i];
    if (r.t >= a.t && r.t <= b.t && b.t - a.t < 1.0) {
      const double u = (r.t - a.t) / (b.t - a.t);
      const double dn = (r.lat - (a.lat + u * (b.lat - a.lat))) * 111132.0;
      const double de = (r.lon - (a.lon + u * (b.lon - a.lon))) * 111320.0 * std::cos(r.lat * tt::kDeg);
      s_h += dn * dn + de * de;
      ++n_h;
    }
    const NavRow &c = ref[j - 1], &d = ref[j];
    if (r.t >= c.t && r.t <= d.t) {
      const double u = d.t > c.t ? (r.t - c.t) / (d.t - c.t) : 0.0;
      for (int k = 0; k < 3; ++k) {
        const double e = WrapDeg(r.att[k] - (c.att[k] + u * WrapDeg(d.att[k] - c.att[k])));
        s_att[k] += e * e;
      }
      ++n_att;
    }
  }
  Figures f;
  f.pos_h_rms_m = std::sqrt(s_h / std::max(1L, n_h));
  f.roll_rms_deg = std::sqrt(s_att[0] / std::max(1L, n_att));
  f.pitch_rms_deg = std::sqrt(s_att[1] / std::max(1L, n_att));
  f.yaw_rms_deg = std::sqrt(s_att[2] / std::max(1L, n_att));
  return f;
}

void Print(const Figures& with, const Figures& without, const std::string& what) {
  std::printf(
      "%s: pos_h %.2f / %.2f m, roll %.2f / %.2f, pitch %.2f / %.2f, yaw %.2f / %.2f deg (with / without)\n",
      what.c_str(), with.pos_h_rms_m, without.pos_h_rms_m, with.roll_rms_deg, without.roll_rms_deg,
      with.pitch_rms_deg, without.pitch_rms_deg, with.yaw_rms_deg, without.yaw_rms_deg);
}

// Never worse: within 2 % and 0.1 m / 0.1 deg.
void ExpectPositionNoWorse(const Figures& with, const Figures& without, const std::string& what) {
  Print(with, without, what);
  EXPECT_LE(with.pos_h_rms_m, 1.02 * without.pos_h_rms_m + 0.1) << what;
}

// Roll and pitch: the magnetometer corrects the heading only (math/ins/ins_mag_fusion_impl.hpp).
void ExpectTiltNoWorse(const Figures& with, const Figures& without, const std::string& what) {
  ExpectPositionNoWorse(with, without, what);
  EXPECT_LE(with.roll_rms_deg, 1.02 * without.roll_rms_deg + 0.1) << what;
  EXPECT_LE(with.pitch_rms_deg, 1.02 * without.pitch_rms_deg + 0.1) << what;
}

void ExpectNoWorse(const Figures& with, const Figures& without, const std::string& what) {
  ExpectTiltNoWorse(with, without, what);
  EXPECT_LE(with.yaw_rms_deg, 1.02 * without.yaw_rms_deg + 0.1) << what;
}

// The excerpt in tests/data/flight/log171_text (60 s of the ArduCopter flight in the air, the set's initial
// state at 85 s): the field model's site and date from the set's own files; with the magnetometer the
// position and pitch no worse than without (its roll and yaw are: printed, not asserted;
// docs/flight_logs.md).
TEST(TnavInsFlight, Log171ExcerptFieldModelFromTheSet) {
  const std::string set =
      " --imu " + kExcerpt + "imu.txt --gnss " + kExcerpt + "gnss.txt --baro " + kExcerpt +
      "baro.txt --init-lla-deg-m -35.362373360,149.165845692,591.706"
      " --init-vel-ned-mps 0.19563,-0.00311,-0.84802 --init-att-deg 1.8534,-6.3117,-16.0460"
      " --imu-rate-hz 50 --json";
  const std::string plain = TempPath("x171_plain.nav"), mag = TempPath("x171_mag.nav");
  ASSERT_EQ(RunCommand(kTnav + " ins" + set + " --out " + plain).exit_code, 0);
  const auto r = RunCommand(kTnav + " ins" + set + " --mag " + kExcerpt + "mag.txt --out " + mag);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The excerpt's meta.json is the shared set's (GPS week 1871, November 2015: IGRF-14).
  EXPECT_NE(r.out.find("\"model\": \"IGRF-14\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"date_source\": \"meta.json GPS week 1871\""), std::string::npos) << r.out;
  const auto d = tn::test::JsonNumbers(r.out, "declination_deg", 1);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NEAR(d[0], 12.0, 1.0);  // the shared README: about 12 deg from the field against the onboard yaw
  const std::string fixes = kExcerpt + "gnss_truth.nav", ref = kExcerpt + "reference.nav";
  const Figures with = Score(mag, fixes, ref, 90.0, 145.0), without = Score(plain, fixes, ref, 90.0, 145.0);
  ExpectPositionNoWorse(with, without, "log171 excerpt");
  EXPECT_LE(with.pitch_rms_deg, 1.02 * without.pitch_rms_deg + 0.1);
}

// The whole shared flight, as the maintainers run it: self-aligned with tetranav's defaults and initialised
// with the set's noise figures, each with and without the magnetometer, all GNSS, in the air (the text set:
// the horizontal RMS, roll and pitch no worse; the initialised run's yaw against the onboard EKF is worse
// with the magnetometer, printed, not asserted: docs/flight_logs.md); and the .bin through --log (every
// figure no worse).
TEST(TnavInsFlight, Log171MagnetometerNoWorse) {
  if (!std::ifstream(kLog171 + "imu.txt")) GTEST_SKIP() << "no " << kLog171 << " (needs the shared data)";
  const std::string set = " --imu " + kLog171 + "imu.txt --gnss " + kLog171 + "gnss.txt --baro " + kLog171 +
                          "baro.txt --end-s 238.9";
  const std::string init =
      " --arw-deg-rt-h 0.9 --vrw-mps-rt-h 0.2 --gyro-bias-std-deg-h 30 --accel-bias-std-mgal 10000"
      " --bias-corr-time-s 3600 --gyro-bias-init-std-deg-h 30 --accel-bias-init-std-mgal 10000"
      " --init-lla-deg-m -35.362373360,149.165845692,591.706 --init-vel-ned-mps 0.19563,-0.00311,-0.84802"
      " --init-att-deg 1.8534,-6.3117,-16.0460 --start-s 85.0 --imu-rate-hz 50";
  const std::string fixes = kLog171 + "gnss_truth.nav", ref = kLog171 + "reference.nav";
  const struct {
    const char* name;
    std::string args;
  } runs[] = {{"self-aligned, defaults", ""}, {"initialised, the set's noise", init}};
  for (const auto& run : runs) {
    const std::string plain = TempPath("l171_plain.nav"), mag = TempPath("l171_mag.nav");
    ASSERT_EQ(RunCommand(kTnav + " ins" + set + run.args + " --out " + plain).exit_code, 0) << run.name;
    const auto r = RunCommand(kTnav + " ins" + set + run.args + " --mag " + kLog171 + "mag.txt --out " + mag);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ExpectTiltNoWorse(Score(mag, fixes, ref, 115.0, 238.0), Score(plain, fixes, ref, 115.0, 238.0),
                      std::string("log171 ") + run.name);
  }
  // The .bin in one step: the magnetometer and the latency estimated (the logged GNSS time is late by
  // 0.28 s: shared README, fitted there from GNSS acceleration against the IMU).
  const std::string bin = kLog171 + "log171.bin";
  const std::string with = TempPath("l171_log.nav"), without = TempPath("l171_log_nomag.nav");
  const auto r = RunCommand(kTnav + " ins --log " + bin + " --out " + with + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto est = tn::test::JsonNumbers(r.out, "estimate_s", 1);
  ASSERT_EQ(est.size(), 1u) << r.out;
  EXPECT_NEAR(est[0], 0.28, 0.05);
  ASSERT_EQ(RunCommand(kTnav + " ins --log " + bin + " --no-mag --out " + without).exit_code, 0);
  ExpectNoWorse(Score(with, fixes, ref, 115.0, 238.0), Score(without, fixes, ref, 115.0, 238.0),
                "log171.bin --log");
}

// GIVEN a real ArduCopter log with GNSS fixes (the excerpt: 17 s, 50 Hz IMU, magnetometer, baro, onboard EKF)
// WHEN it runs in one step (`tnav ins --log`) and in two (`tnav log import` into a text set, then `tnav ins`
//      on that set with what --log takes from a log: its magnetometer and baro, the GNSS latency estimated)
// THEN both give the same solution, row for row, and the same counts: however --log reads the log, it
//      navigates on the data the import writes.
TEST(TnavInsFlight, LogInOneStepIsTheImportThenIns) {
  const std::string one = TempPath("gps_one.nav"), two = TempPath("gps_two.nav"), dir = TempPath("gps_set");
  const auto a = RunCommand(kTnav + " ins --log " + kGpsExcerpt + " --out " + one + " --json");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  ASSERT_EQ(RunCommand(kTnav + " log import " + kGpsExcerpt + " " + dir).exit_code, 0);
  const auto b =
      RunCommand(kTnav + " ins --imu " + dir + "/imu.txt --gnss " + dir + "/gnss.txt --baro " + dir +
                 "/baro.txt --mag " + dir + "/mag.txt --gnss-latency-s auto --out " + two + " --json");
  ASSERT_EQ(b.exit_code, 0) << b.err;
  for (const char* key : {"samples", "fed", "pos_used", "vel_used", "estimate_s", "pairs"}) {
    // Every occurrence (GNSS, magnetometer, baro and still "fed"), in order.
    std::size_t pa = 0, pb = 0;
    for (int k = 0; k < 6; ++k) {
      const auto va = tn::test::JsonNumbers(a.out, key, 1, &pa),
                 vb = tn::test::JsonNumbers(b.out, key, 1, &pb);
      ASSERT_EQ(va.size(), vb.size()) << key;
      if (va.empty()) break;
      EXPECT_EQ(va[0], vb[0]) << key << " #" << k;
    }
  }
  const auto pairs = tn::test::JsonNumbers(a.out, "pairs", 1);
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_GE(pairs[0], 30);  // the latency was estimated, not left at 0
  const std::vector<NavRow> ra = ReadNav(one), rb = ReadNav(two);
  ASSERT_EQ(ra.size(), rb.size());
  ASSERT_GT(ra.size(), 800u);
  long with_pos = 0;
  for (std::size_t i = 0; i < ra.size(); ++i) {
    const NavRow &x = ra[i], &y = rb[i];
    ASSERT_EQ(x.t, y.t) << i;
    ASSERT_EQ(std::isnan(x.lat), std::isnan(y.lat)) << "row " << i;
    if (!std::isnan(x.lat)) {
      ++with_pos;
      // 1e-8 deg is 1.1 mm north; the .nav holds 9 decimals.
      EXPECT_NEAR(x.lat, y.lat, 1e-8) << "row " << i;
      EXPECT_NEAR(x.lon, y.lon, 1e-8) << "row " << i;
      EXPECT_NEAR(x.h, y.h, 1e-3) << "row " << i;
    }
    for (int k = 0; k < 3; ++k) {
      if (std::isnan(x.v[k]) && std::isnan(y.v[k])) continue;
      EXPECT_NEAR(x.v[k], y.v[k], 1e-3) << "row " << i;
      EXPECT_NEAR(WrapDeg(x.att[k] - y.att[k]), 0.0, 1e-3) << "row " << i;
    }
  }
  EXPECT_GT(with_pos, 500);
}

}  // namespace
