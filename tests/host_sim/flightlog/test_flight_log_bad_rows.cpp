// Physically impossible rows in a flight log (host_sim/flightlog/flight_import.cpp): skipped, counted per
// source, reported (meta.json "skipped_rows", the tools' stderr), and the rest of the log used, by `tnav log
// import` and `tnav ins --log` alike.
//
// GIVEN a generated DataFlash text log of 20 s on the ground (IMU 50 Hz, GPS 5 Hz, compass, baro and pitot
// 10 Hz) with known bad rows: three negative IAS, one negative static pressure, one 3,000 uT field, one
// 100 rad/s rate, one fix at latitude 95 deg, one 61 g specific force (a text log cannot hold a NaN; the
// binary logs' NaN are the same rule's first case) WHEN it is imported THEN exactly those
// rows are missing from the text set (the counts are the generator's), meta.json and stderr say so, and `tnav
// ins --log` runs on it. The shared PX4 VTOL on the ground (sample_log_small.ulg) logs a negative IAS in
// every airspeed row: its rows are skipped (as many as the independent reader, ulog_reference.py, counts
// below zero) and `tnav ins --log` scores its solution against the onboard attitude.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "tests/host_sim/tool_run.hpp"

namespace {

const std::string kTnav = TETRANAV_BIN_DIR "/tnav";
const std::string kPx4 = TETRANAV_SOURCE_DIR "/../shared/data/flight/ulog/sample_log_small.ulg";

bool Exists(const std::string& p) { return static_cast<bool>(std::ifstream(p)); }

// Data rows of a text-set file (comment lines start with '#').
std::size_t DataRows(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) n += !line.empty() && line[0] != '#';
  return n;
}

// The "rows" of source `name` in meta.json's "skipped_rows" (-1: not there).
long SkippedInMeta(const std::string& meta, const std::string& name) {
  const std::size_t block = meta.find("\"skipped_rows\": {");
  if (block == std::string::npos) return -1;
  const std::size_t at = meta.find("\"" + name + "\": {\"rows\": ", block);
  if (at == std::string::npos || at > meta.find('\n', block)) return -1;
  return std::stol(meta.substr(at + name.size() + 13));
}

struct BadLog {
  std::string path;
  std::map<std::string, int> rows, bad;  // per text file stem: rows written by the generator, bad among them
};

// The generator. Each line is one record in its message's format (ArduPilot text logs: FMT lines first).
BadLog WriteBadLog() {
  BadLog g;
  g.path = tn::test::TempPath("bad_rows.log");
  std::ostringstream o;
  o << "FMT, 128, 89, FMT, BBnNZ, Type,Length,Name,Format,Columns\n"
       "FMT, 129, 35, IMU, Qffffff, TimeUS,GyrX,GyrY,GyrZ,AccX,AccY,AccZ\n"
       "FMT, 130, 45, GPS, QBIHBcLLffff, TimeUS,Status,GMS,GWk,NSats,HDop,Lat,Lng,Alt,Spd,GCrs,VZ\n"
       "FMT, 131, 17, MAG, Qhhh, TimeUS,MagX,MagY,MagZ\n"
       "FMT, 132, 23, BARO, Qfff, TimeUS,Alt,Press,Temp\n"
       "FMT, 133, 19, ARSP, Qff, TimeUS,Airspeed,DiffPress\n";
  for (int k = 0; k < 1000; ++k) {  // 50 Hz from t = 1 s
    const long t_us = 1000000L + 20000L * k;
    const double gyr_x = k == 400 ? 100.0 : 0.001;  // 5,730 deg/s: no MEMS gyro reads that
    char line[200];
    if (k == 600) {
      std::snprintf(line, sizeof line, "IMU, %ld, 0.001, 0.0, 0.0, 0.0, 0.0, -600.0\n", t_us);  // 61 g
    } else {
      std::snprintf(line, sizeof line, "IMU, %ld, %.3f, 0.0, 0.0, 0.0, 0.0, -9.81\n", t_us, gyr_x);
    }
    o << line;
    if (k % 10 == 0) {  // 5 Hz
      const double lat = k == 500 ? 95.0 : -35.3632;
      std::snprintf(line, sizeof line,
                    "GPS, %ld, 3, %ld, 1871, 10, 0.90, %.7f, 149.1652000, 584.0, 0.0, 0.0, 0.0\n", t_us,
                    345600000L + t_us / 1000, lat);
      o << line;
    }
    if (k % 5 == 0) {                            // 10 Hz: compass (milligauss), baro, pitot
      const int mag_x = k == 300 ? 30000 : 240;  // 3,000 uT: above any magnetometer's range
      std::snprintf(line, sizeof line, "MAG, %ld, %d, 50, 450\n", t_us, mag_x);
      o << line;
      const double press = k == 250 ? -12.0 : 95000.0;
      std::snprintf(line, sizeof line, "BARO, %ld, 0.10, %.1f, 20.0\n", t_us, press);
      o << line;
      const double ias = (k == 100 || k == 105 || k == 700) ? -0.42 : 0.35;  // a pitot's zero noise
      std::snprintf(line, sizeof line, "ARSP, %ld, %.2f, 0.08\n", t_us, ias);
      o << line;
    }
  }
  std::ofstream(g.path) << o.str();
  g.rows = {{"imu", 1000}, {"gnss", 100}, {"mag", 200}, {"baro", 200}, {"airspeed", 200}};
  g.bad = {{"imu", 2}, {"gnss", 1}, {"mag", 1}, {"baro", 1}, {"airspeed", 3}};
  return g;
}

TEST(FlightLogBadRows, ImpossibleRowsAreSkippedCountedAndReported) {
  const BadLog g = WriteBadLog();
  const std::string dir = tn::test::TempPath("bad_rows_import");
  const tn::test::ToolResult r = tn::test::RunCommand(kTnav + " log import '" + g.path + "' '" + dir + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("tnav log: warning: skipped 8 physically impossible rows: "), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("airspeed 3 (first at t = 3.000 s: IAS -0.42 m/s < 0)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("baro 1 (first at t = 6.000 s: static pressure -12.0 Pa outside (0, 120000])"),
            std::string::npos)
      << r.err;
  const std::string meta = tn::test::ReadWholeFile(dir + "/meta.json");
  for (const auto& [stem, bad] : g.bad) {
    EXPECT_EQ(SkippedInMeta(meta, stem), bad) << stem << "\n" << meta;
    // The IMU file's first row is the held first sample (written with the second): every row but the bad.
    EXPECT_EQ(DataRows(dir + "/" + stem + ".txt"), static_cast<std::size_t>(g.rows.at(stem) - bad)) << stem;
  }
  // Nothing impossible is left in the files.
  const std::string air = tn::test::ReadWholeFile(dir + "/airspeed.txt");
  EXPECT_EQ(air.find(" -0.42"), std::string::npos);
  EXPECT_EQ(tn::test::ReadWholeFile(dir + "/gnss.txt").find(" 95.0"), std::string::npos);

  // tnav ins --log runs on the rest (it used to stop at the first negative IAS row) and says what it left
  // out.
  const tn::test::ToolResult ins = tn::test::RunCommand(kTnav + " ins --log '" + g.path + "' --out '" +
                                                        tn::test::TempPath("bad.nav") + "'");
  EXPECT_EQ(ins.exit_code, 0) << ins.err;
  EXPECT_NE(ins.err.find("tnav ins: warning: " + g.path + ": skipped 8 physically impossible rows"),
            std::string::npos)
      << ins.err;
  EXPECT_EQ(ins.err.find("error"), std::string::npos) << ins.err;
}

TEST(FlightLogBadRows, Px4LogWithNegativeAirspeedRuns) {
  if (!Exists(kPx4)) GTEST_SKIP() << "no " << kPx4 << " (needs ../shared)";
  // The independent reader: rows of the airspeed topic whose indicated airspeed is below zero.
  const tn::test::ToolResult ref = tn::test::RunCommand(
      "python3 '" TETRANAV_SOURCE_DIR "/tests/host_sim/flightlog/ulog_reference.py' '" + kPx4 + "'");
  ASSERT_EQ(ref.exit_code, 0) << ref.err;
  long negative = -1, total = -1;
  std::istringstream in(ref.out);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("negative airspeed 0 indicated_airspeed_m_s ", 0) == 0)
      negative = std::stol(line.substr(43));
    if (line.rfind("count airspeed 0 ", 0) == 0) total = std::stol(line.substr(17));
  }
  ASSERT_GT(negative, 0) << ref.out;
  const std::string dir = tn::test::TempPath("px4_bad_rows");
  const tn::test::ToolResult imp = tn::test::RunCommand(kTnav + " log import '" + kPx4 + "' '" + dir + "'");
  ASSERT_EQ(imp.exit_code, 0) << imp.err;
  EXPECT_EQ(SkippedInMeta(tn::test::ReadWholeFile(dir + "/meta.json"), "airspeed"), negative);
  EXPECT_EQ(static_cast<long>(DataRows(dir + "/airspeed.txt")), total - negative);
  const std::string out = tn::test::TempPath("px4_bad_rows.nav");
  const tn::test::ToolResult ins =
      tn::test::RunCommand(kTnav + " ins --log '" + kPx4 + "' --out '" + out + "'");
  ASSERT_EQ(ins.exit_code, 0) << ins.err;
  char want[96];
  std::snprintf(want, sizeof want, "skipped %ld physically impossible rows: airspeed %ld", negative,
                negative);
  EXPECT_NE(ins.err.find(want), std::string::npos) << ins.err;
  // Scored against the onboard attitude (6.5 s of log: after its first quarter).
  EXPECT_NE(ins.out.find("roll_rms_deg"), std::string::npos) << ins.out;
  EXPECT_GT(DataRows(out), 1000u);
}

}  // namespace
