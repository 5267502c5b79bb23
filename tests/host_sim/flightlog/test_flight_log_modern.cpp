// The DataFlash reader on the layout of newer ArduPilot firmware: a log written by tests/host_sim/
// dataflash_modern.py (TimeUS, I and C instance fields, FMTU units and multipliers with UNIT and MULT, GPA,
// IMT, XKF1/XKF2, ORGN, and every format character), whose records must come out as the physical values the
// script encoded; the same log as text; and its import (increments from IMT, the onboard position from ORGN).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <string>

#include "host_sim/flightlog/dataflash_reader.hpp"
#include "host_sim/flightlog/flight_import.hpp"
#include "host_sim/flightlog/flight_log.hpp"
#include "math/units.hpp"
#include "tests/host_sim/tool_run.hpp"

namespace {

namespace fl = tn::flightlog;

const std::string kPython = "python3 " TETRANAV_SOURCE_DIR "/tests/host_sim/flightlog/";
constexpr double kDeg = tn::math::kRadPerDeg;

// "<record> <field> <value>" lines of the generator.
std::map<std::string, double> Generate(const std::string& path) {
  const tn::test::ToolResult r = tn::test::RunCommand(kPython + "dataflash_modern.py '" + path + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::map<std::string, double> want;
  std::istringstream in(r.out);
  std::string rec, field;
  double v = 0;
  while (in >> rec >> field >> v) want[rec + "." + field] = v;
  return want;
}

// The last record of each kind and instance, as "<kind><instance>.<field>".
struct LastRecords : fl::FlightLogSink {
  std::map<std::string, double> got;
  std::string firmware;
  void OnImu(const fl::ImuRecord& r) override {
    const std::string k = (r.has_delta ? "imt" : "imu") + std::to_string(r.instance) + ".";
    got[k + "t_s"] = r.t_s;
    if (r.has_delta) {
      got[k + "dt_s"] = r.dt_s;
      got[k + "dtheta_x"] = r.dtheta_body_rad[0];
      got[k + "dvel_z"] = r.dvel_body_mps[2];
      return;
    }
    const char* ax[3] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i) {
      got[k + "gyro_" + ax[i]] = r.gyro_body_radps[i];
      got[k + "accel_" + ax[i]] = r.accel_body_mps2[i];
    }
    got[k + "temperature_c"] = r.temperature_c;
  }
  void OnGps(const fl::GpsRecord& r) override {
    const std::string k = "gps" + std::to_string(r.instance) + ".";
    const std::pair<const char*, double> v[] = {{"t_s", r.t_s},
                                                {"fix_type", r.fix_type},
                                                {"num_sats", r.num_sats},
                                                {"hdop", r.hdop},
                                                {"lat_deg", r.lat_deg},
                                                {"lon_deg", r.lon_deg},
                                                {"alt_msl_m", r.alt_msl_m},
                                                {"vel_n", r.vel_ned_mps[0]},
                                                {"vel_e", r.vel_ned_mps[1]},
                                                {"vel_d", r.vel_ned_mps[2]},
                                                {"week", r.gps_week},
                                                {"tow_s", r.gps_tow_s},
                                                {"hacc_m", r.hacc_m},
                                                {"vacc_m", r.vacc_m},
                                                {"sacc_mps", r.sacc_mps}};
    for (const auto& [name, x] : v) got[k + name] = x;
  }
  void OnMag(const fl::MagRecord& r) override {
    const std::string k = "mag" + std::to_string(r.instance) + ".";
    got[k + "x_ut"] = r.field_body_ut[0];
    got[k + "y_ut"] = r.field_body_ut[1];
    got[k + "z_ut"] = r.field_body_ut[2];
  }
  void OnBaro(const fl::BaroRecord& r) override {
    const std::string k = "baro" + std::to_string(r.instance) + ".";
    got[k + "alt_m"] = r.alt_m;
    got[k + "pressure_pa"] = r.pressure_pa;
    got[k + "temperature_c"] = r.temperature_c;
  }
  void OnAirspeed(const fl::AirspeedRecord& r) override {
    const std::string k = "arsp" + std::to_string(r.instance) + ".";
    got[k + "ias_mps"] = r.ias_mps;
    got[k + "diff_pressure_pa"] = r.diff_pressure_pa;
    got[k + "temperature_c"] = r.temperature_c;
  }
  void OnOnboard(const fl::OnboardRecord& r) override {
    const std::string s = r.source;
    if (s == "ORGN") {
      got["origin.lat_deg"] = r.lat_deg;
      got["origin.lon_deg"] = r.lon_deg;
      got["origin.alt_m"] = r.alt_msl_m;
    } else if (s == "XKF1" && r.instance == 0) {
      got["xkf1.roll_deg"] = r.roll_rad / kDeg;
      got["xkf1.pitch_deg"] = r.pitch_rad / kDeg;
      got["xkf1.yaw_deg"] = r.yaw_rad / kDeg;
      got["xkf1.vel_n"] = r.vel_ned_mps[0];
      got["xkf1.pos_n"] = r.pos_ned_m[0];
      got["xkf1.pos_d"] = r.pos_ned_m[2];
    } else if (s == "XKF2") {
      got["xkf2.wind_n"] = r.wind_ned_mps[0];
      got["xkf2.wind_e"] = r.wind_ned_mps[1];
    }
  }
  void OnParam(double, const std::string& name, double value) override { got["param." + name] = value; }
  void OnInfo(const std::string& key, const std::string& value) override {
    if (key == "message") firmware = value;
  }
};

void ExpectRecords(const std::map<std::string, double>& want, const std::map<std::string, double>& got) {
  ASSERT_GT(want.size(), 40u);
  for (const auto& [key, v] : want) {
    ASSERT_TRUE(got.count(key)) << key;
    EXPECT_NEAR(got.at(key), v, 1e-6 * std::max(1.0, std::fabs(v))) << key;
  }
}

TEST(FlightLogModern, RecordsAreThePhysicalValuesEncoded) {
  const std::string bin = tn::test::TempPath("modern.bin");
  const std::map<std::string, double> want = Generate(bin);
  LastRecords s;
  fl::ReadReport r;
  ASSERT_TRUE(fl::ReadFlightLog(bin, s, r)) << r.first_error;
  EXPECT_EQ(r.first_error, "");
  ExpectRecords(want, s.got);
  EXPECT_NEAR(s.got.at("param.ARSPD_RATIO"), 1.9936, 1e-6);
  EXPECT_EQ(s.firmware, "ArduPlane V4.5.7 (12345678)");
}

TEST(FlightLogModern, TextFormOfTheModernLogGivesTheSameRecords) {
  const std::string bin = tn::test::TempPath("modern_t.bin"), text = tn::test::TempPath("modern_t.log");
  const std::map<std::string, double> want = Generate(bin);
  ASSERT_EQ(
      tn::test::RunCommand(kPython + "dataflash_reference.py '" + bin + "' --text '" + text + "'").exit_code,
      0);
  LastRecords s;
  fl::ReadReport r;
  ASSERT_TRUE(fl::ReadFlightLog(text, s, r)) << r.first_error;
  EXPECT_EQ(r.format, fl::Format::kDataFlashText);
  EXPECT_EQ(r.first_error, "");
  ExpectRecords(want, s.got);
}

// Every format character, against the independent reader's sums; the int16[32] array element by element.
class AllChars : public fl::DfVisitor {
 public:
  std::map<std::string, double> sum;
  std::string texts;
  int array_ok = 0;
  void OnDfMessage(const fl::DfMessage& m) override {
    const std::string name = m.fmt->name;
    if (name != "ALL1" && name != "ALL2") return;
    for (int k = 0; k < m.fmt->n_fields; ++k) {
      const char c = m.fmt->format[k];
      if (c == 'n' || c == 'N' || c == 'Z') {
        texts += std::string(m.text_value[k]) + "|";
      } else if (c == 'a') {
        for (int j = 0; j < 32; ++j) array_ok += m.array_value[k][j] == j - 16;
      } else {
        sum[name + " " + m.fmt->field[k]] = m.value[k];
      }
    }
  }
};

TEST(FlightLogModern, EveryFormatCharacterAgreesWithTheIndependentReader) {
  const std::string bin = tn::test::TempPath("modern_c.bin");
  (void)Generate(bin);
  const tn::test::ToolResult py = tn::test::RunCommand(kPython + "dataflash_reference.py '" + bin + "'");
  ASSERT_EQ(py.exit_code, 0) << py.err;
  AllChars v;
  fl::ReadReport r;
  std::FILE* f = std::fopen(bin.c_str(), "rb");
  ASSERT_NE(f, nullptr);
  EXPECT_TRUE(fl::ReadDataFlashMessages(f, v, r));
  std::fclose(f);
  std::istringstream in(py.out);
  std::string line;
  int checked = 0;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string kind, name, field;
    double x = 0;
    ls >> kind >> name >> field >> x;
    if (kind != "SUM" || (name != "ALL1" && name != "ALL2")) continue;
    ASSERT_TRUE(v.sum.count(name + " " + field)) << field;
    EXPECT_NEAR(v.sum.at(name + " " + field), x, 1e-12 * std::max(1.0, std::fabs(x))) << name << " " << field;
    ++checked;
  }
  EXPECT_EQ(checked, 13 + 4);  // ALL1: 16 fields but 3 text; ALL2: 5 fields but the array
  EXPECT_EQ(v.texts, "abcd|sixteen-chars-ok|" + std::string(64, 'z') + "|");
  EXPECT_EQ(v.array_ok, 32);
  EXPECT_NEAR(v.sum.at("ALL1 e"), -1234567.89, 1e-6);
  EXPECT_NEAR(v.sum.at("ALL2 L"), -35.3623734, 1e-12);
}

// The import: increments from IMT (not the rates), the position of XKF1 from the logged origin.
TEST(FlightLogModern, ImportUsesDeltasAndTheLoggedOrigin) {
  const std::string bin = tn::test::TempPath("modern_i.bin"), dir = tn::test::TempPath("modern_i");
  const std::map<std::string, double> want = Generate(bin);
  fl::ImportResult res;
  std::string err;
  ASSERT_TRUE(fl::ImportFlightLog(bin, dir, {}, &res, &err)) << err;
  EXPECT_TRUE(res.imu_from_deltas);
  EXPECT_EQ(res.imu_rows, 5u);
  EXPECT_EQ(res.reference_source, "XKF1");
  EXPECT_EQ(res.mag, 1);
  double t, lat, lon, h;
  int week;
  std::FILE* f = std::fopen((dir + "/reference.nav").c_str(), "r");
  ASSERT_NE(f, nullptr);
  char head[512];
  ASSERT_NE(std::fgets(head, sizeof head, f), nullptr);
  ASSERT_EQ(std::fscanf(f, "%d %lf %lf %lf %lf", &week, &t, &lat, &lon, &h), 5);
  std::fclose(f);
  // WGS84 meridian and prime-vertical radii at the origin (a = 6378137 m, e^2 = 6.69437999014e-3).
  const double a = 6378137.0, e2 = 6.69437999014e-3, lat0 = want.at("origin.lat_deg");
  const double s2 = std::pow(std::sin(lat0 * kDeg), 2), h0 = want.at("origin.alt_m");
  const double m = a * (1 - e2) / std::pow(1 - e2 * s2, 1.5) + h0, n = a / std::sqrt(1 - e2 * s2) + h0;
  EXPECT_EQ(week, 2300);
  EXPECT_NEAR((lat - lat0) * kDeg * m, 10.5, 2e-3);
  EXPECT_NEAR((lon - want.at("origin.lon_deg")) * kDeg * n * std::cos(lat0 * kDeg), -20.25, 2e-3);
  EXPECT_NEAR(h, h0 + 3.5, 1e-3);
  const std::string imu = tn::test::ReadWholeFile(dir + "/imu.txt");
  // The last IMT as stored (float32 of 4e-4, 2e-4, -3e-4, 0.002, -0.001, -0.1962), not rate x interval.
  EXPECT_NE(
      imu.find("10.0800 3.999999899e-04 1.999999949e-04 -3.000000142e-04 2.000000095e-03 -1.000000047e-03 "
               "-1.961999983e-01"),
      std::string::npos)
      << imu;
  const std::string gnss = tn::test::ReadWholeFile(dir + "/gnss.txt");
  EXPECT_NE(
      gnss.find("10.0500 -35.362000100 149.165000200 591.230 0.830 0.830 1.400 0.000 12.500 -1.250 0.250"),
      std::string::npos)
      << gnss;
}

}  // namespace
