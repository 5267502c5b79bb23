// A stuck H48C in a replay: from t = 50 s sensor 2 of the synthetic drive (host_sim/
// synth_recording.hpp, seed 7: 5 mg noise) repeats its 50.000 s reading. One second (200 identical samples)
// later the unit names it in STATUS and in the replay CSV, with the time the readings froze, leaves it out of
// the array decode and keeps navigating on the other three H48Cs and the gyros: the end position stays within
// 10 m of the closed-form truth (the GPS keeps correcting), as it does with all four sensors.
#include <gtest/gtest.h>

#include <GeographicLib/Geodesic.hpp>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "host_sim/recording_io.hpp"
#include "host_sim/synth_recording.hpp"
#include "tests/host_sim/tool_run.hpp"

namespace {

const std::string kSim = TETRANAV_BIN_DIR "/tetranav-sim";

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  std::string c;
  while (std::getline(ss, c, ',')) cells.push_back(c);
  return cells;
}

TEST(ReplaySensorFaults, StuckH48cIsNamedAndLeftOut) {
  tn::host::SynthParams p;
  p.duration_s = 70.0;
  p.seed = 7;
  tn::host::Recording rec;
  std::vector<tn::host::SynthTruth> truth;
  std::string err;
  ASSERT_TRUE(tn::host::GenerateSynthRecording(p, rec, truth, err)) << err;
  bool have = false;
  float frozen[3] = {};
  for (auto& f : rec.frames) {
    if (f.type != tn::drivers::recording::FrameType::kAccelArray || f.t_us < 50000000) continue;
    if (!have) {
      for (int k = 0; k < 3; ++k) frozen[k] = f.values[6 + k];  // sensor 2 (0-based): values 6..8
      have = true;
    }
    for (int k = 0; k < 3; ++k) f.values[6 + k] = frozen[k];
  }
  ASSERT_TRUE(have);
  const std::string tnr = tn::test::TempPath("stuck.tnr"), csv = tn::test::TempPath("stuck_nav.csv");
  ASSERT_TRUE(tn::host::WriteRecordingFile(tnr, rec, err)) << err;

  const tn::test::ToolResult r = tn::test::RunCommand("printf 'STATUS\\n' | " + kSim + " --replay '" + tnr +
                                                      "' --line-gap-s 60 --out '" + csv + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("sensors h48c2 stuck since 50.000 s; array degraded (h48c2 out"), std::string::npos)
      << r.out;

  std::ifstream in(csv);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  const std::vector<std::string> head = Split(line);
  // The health columns by name (the estimator's columns are appended after them).
  std::size_t faults_col = head.size(), excluded_col = head.size();
  for (std::size_t i = 0; i < head.size(); ++i) {
    if (head[i] == "sensor_faults") faults_col = i;
    if (head[i] == "array_excluded") excluded_col = i;
  }
  ASSERT_LT(faults_col, head.size());
  ASSERT_EQ(excluded_col, faults_col + 1);
  int rows_before = 0, rows_flagged = 0;
  std::vector<std::string> last;
  while (std::getline(in, line)) {
    const std::vector<std::string> c = Split(line);
    ASSERT_EQ(c.size(), head.size()) << line;
    const double t = std::stod(c[0]);
    if (t < 50.0) {
      EXPECT_EQ(c[faults_col], "none") << line;
      EXPECT_EQ(c[excluded_col], "-1") << line;
      ++rows_before;
    } else if (t > 51.0) {
      EXPECT_EQ(c[faults_col], "h48c2:stuck@50.000") << line;
      EXPECT_EQ(c[excluded_col], "2") << line;
      ++rows_flagged;
    }
    last = c;
  }
  EXPECT_GT(rows_before, 400);
  EXPECT_GT(rows_flagged, 150);
  ASSERT_FALSE(last.empty());
  const double t_end = std::stod(last[0]);
  const auto& tr = truth.at(static_cast<std::size_t>(std::llround(t_end * 200.0)));
  double d = 0;
  GeographicLib::Geodesic::WGS84().Inverse(tr.lat_deg, tr.lon_deg, std::stod(last[2]), std::stod(last[3]), d);
  EXPECT_LT(d, 10.0) << "t " << t_end;
}

}  // namespace
