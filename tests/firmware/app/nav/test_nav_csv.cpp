// The navigation CSV (firmware/app/nav/nav_csv.hpp): its header and rows list every measurement kind of the
// estimator (math::ins::kMeasKindTable) with the same number of fields, read back by splitting on commas.
#include <gtest/gtest.h>

#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include "firmware/app/format.hpp"
#include "firmware/app/nav/nav_csv.hpp"
#include "math/ins/ins_filter.hpp"

namespace {

std::vector<std::string> Fields(const std::string& line) {
  std::vector<std::string> f(1);
  for (char c : line) {
    if (c == ',') {
      f.emplace_back();
    } else if (c != '\n') {
      f.back() += c;
    }
  }
  return f;
}

// GIVEN a state whose counters differ per kind WHEN the header and a row are written THEN the header has the
// eight columns of each of the seven kinds, the row as many fields, and each field holds its kind's counter.
TEST(NavCsv, EveryMeasurementKindHasItsColumns) {
  const std::vector<std::string> header = Fields(tn::app::nav::NavCsvHeader());
  tn::app::nav::NavState s;
  for (int k = 0; k < tn::math::ins::kNumMeasKinds; ++k) {
    s.ekf_meas[k].used = 100u + static_cast<unsigned>(k);
    s.ekf_meas[k].rejected = 200u + static_cast<unsigned>(k);
    s.ekf_meas[k].too_late = static_cast<uint16_t>(300 + k);
    s.ekf_meas[k].buffer_full = static_cast<uint16_t>(400 + k);
    s.ekf_meas[k].verdict = static_cast<uint8_t>(k % 3);
  }
  tn::app::FixedTextOut<8192> out;
  tn::app::nav::WriteNavCsvRow(out, 12.5, s);
  ASSERT_FALSE(out.truncated());
  const std::vector<std::string> row = Fields(out.c_str());
  ASSERT_EQ(row.size(), header.size());
  const char* names[] = {"gnss_pos", "gnss_vel", "mag", "baro", "still", "nhc", "array"};
  for (int k = 0; k < 7; ++k) {
    const std::string n = names[k];
    int found = 0;
    for (std::size_t i = 0; i < header.size(); ++i) {
      const unsigned add = static_cast<unsigned>(k);
      const struct {
        const char* suffix;
        unsigned base;
      } cols[] = {
          {"_used", 100u}, {"_rejected", 200u}, {"_too_late", 300u}, {"_full", 400u}, {"_verdict", 0u}};
      for (const auto& c : cols) {
        if (header[i] != n + c.suffix) continue;
        const unsigned want = c.base == 0u ? add % 3u : c.base + add;
        EXPECT_EQ(row[i], std::to_string(want)) << header[i];
        ++found;
      }
      if (header[i] == n + "_ratio" || header[i] == n + "_nis" || header[i] == n + "_noise_scale") ++found;
    }
    EXPECT_EQ(found, 8) << n;
  }
  // The counts line of the replay summary lists every kind too, within 1,024 characters (the host's
  // writer gives it 2,048: host_sim/replay_feed.cpp), as does the row with its largest counters.
  tn::app::FixedTextOut<1024> counts;
  tn::app::nav::WriteNavCounts(counts, s);
  for (const char* n : names) {
    EXPECT_NE(std::string(counts.c_str()).find(std::string(" ") + n + "_too_late="), std::string::npos) << n;
  }
  EXPECT_FALSE(counts.truncated());
  for (auto& m : s.ekf_meas) {
    m.test_ratio = 1e30f;
    m.nis_mean = 1e30f;
    m.noise_scale = 1e30f;
    m.used = m.rejected = UINT32_MAX;
    m.too_late = m.buffer_full = UINT16_MAX;
  }
  tn::app::FixedTextOut<1024> big;
  tn::app::nav::WriteNavCsvRow(big, 1e6, s);
  EXPECT_FALSE(big.truncated());
  counts.clear();
  tn::app::nav::WriteNavCounts(counts, s);
  EXPECT_FALSE(counts.truncated());
}

// GIVEN the header with and without the air states WHEN its names are read back THEN each name appears once
// (a reader that looks a column up by name, as pandas or toolchain/replay_nav.py do, gets the one it asks
// for) and the air state columns are the ones docs/formats.md lists, after every measurement kind's.
TEST(NavCsv, EveryColumnNameIsUnique) {
  for (const bool with_air : {false, true}) {
    const std::vector<std::string> header = Fields(tn::app::nav::NavCsvHeader(with_air));
    std::set<std::string> seen;
    for (const std::string& name : header) {
      EXPECT_FALSE(name.empty()) << "with_air " << with_air;
      EXPECT_TRUE(seen.insert(name).second)
          << "duplicate column " << name << " (with_air " << with_air << ")";
    }
  }
  const std::vector<std::string> air = Fields(tn::app::nav::NavCsvHeader(true));
  const char* air_columns[] = {"wind_n_mps",     "wind_e_mps",         "wind_speed_mps",
                               "wind_from_deg",  "wind_std_n_mps",     "wind_std_e_mps",
                               "airspeed_scale", "airspeed_scale_std", "wind_held"};
  ASSERT_GE(air.size(), 9u);
  for (std::size_t i = 0; i < 9; ++i) EXPECT_EQ(air[air.size() - 9 + i], air_columns[i]);
  EXPECT_EQ(air[air.size() - 10], "sideslip_noise_scale");
}

}  // namespace
