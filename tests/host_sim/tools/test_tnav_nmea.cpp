// End-to-end: `tnav nmea FILE --json` on every receiver capture found in tests/data/nmea (none hand-picked; a
// capture dropped into that folder with its gpsd .chk is tested too) must reproduce gpsd's fixes, and bad
// files must give a clear error.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tests/drivers/nmea/test_nmea_gpsd_reference.hpp"
#include "tests/host_sim/tool_run.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kTnav = std::string(TETRANAV_BIN_DIR) + "/tnav";

struct ToolRun {
  int status = -1;
  std::vector<std::string> lines;
};

// stdout and stderr in the order written (2>&1), split into lines.
ToolRun RunTnav(const std::string& args) {
  const tn::test::ToolResult t = tn::test::RunShell("'" + kTnav + "' nmea " + args + " 2>&1");
  ToolRun r;
  r.status = t.exit_code;
  std::size_t start = 0;
  while (start < t.out.size()) {
    std::size_t end = t.out.find('\n', start);
    if (end == std::string::npos) end = t.out.size();
    r.lines.push_back(t.out.substr(start, end - start));
    start = end + 1;
  }
  return r;
}

}  // namespace

TEST(TnavNmea, BinaryIsBuilt) { ASSERT_TRUE(fs::exists(kTnav)) << "build the tnav target first: " << kTnav; }

TEST(TnavNmea, ReproducesGpsdOnEveryCaptureFound) {
  ASSERT_TRUE(fs::exists(kTnav)) << kTnav;
  int captures = 0;
  for (const auto& e : fs::recursive_directory_iterator(fs::path(TETRANAV_TEST_DATA_DIR) / "nmea")) {
    const fs::path log = e.path();
    if (log.extension() != ".log" || !fs::exists(log.string() + ".chk")) continue;
    ++captures;
    SCOPED_TRACE(log.filename().string());
    const ToolRun r = RunTnav("'" + log.string() + "' --json");
    ASSERT_EQ(r.status, 0);
    std::vector<tn_test::RefFix> ours;
    int summaries = 0;
    for (const std::string& l : r.lines) {
      if (l.rfind("{\"class\":\"FIX\"", 0) == 0) {
        ours.push_back(tn_test::FixFromJson(l, false));
        double mode = 0;
        EXPECT_TRUE(tn_test::JsonNumber(l, "mode", mode) && mode >= 1 && mode <= 3) << l;
      } else if (l.rfind("{\"class\":\"SUMMARY\"", 0) == 0) {
        ++summaries;
        double fixes = -1;
        EXPECT_TRUE(tn_test::JsonNumber(l, "fixes", fixes));
        EXPECT_EQ(static_cast<std::size_t>(fixes), ours.size());
        // Lines read = decoded + unsupported + rejected, counted from the capture independently.
        std::ifstream in(log);
        std::string line;
        int dollar_lines = 0;
        while (std::getline(in, line)) dollar_lines += line.find('$') != std::string::npos ? 1 : 0;
        double read = 0;
        EXPECT_TRUE(tn_test::JsonNumber(l, "lines", read));
        EXPECT_EQ(static_cast<int>(read), dollar_lines);
      }
    }
    EXPECT_EQ(summaries, 1);
    const auto gpsd = tn_test::LoadGpsdTpvs(log.string() + ".chk");
    const auto c = tn_test::CompareWithGpsd(gpsd, ours, tn_test::CyclesWithReceiverSpeed(log.string()));
    for (const auto& err : c.errors) ADD_FAILURE() << err;
    EXPECT_EQ(c.matched_cycles, c.gpsd_cycles);
    EXPECT_GT(c.gpsd_cycles, 0);
  }
  EXPECT_GE(captures, 8);
}

TEST(TnavNmea, IsoTimeCarriesTheRmcDate) {
  // Motorola T805 capture: RMC date 181207 -> 2007-12-18; GGA/RMC time 212615.879.
  const ToolRun r = RunTnav("'" + std::string(TETRANAV_TEST_DATA_DIR) + "/nmea/motorola-t805.log' --json");
  ASSERT_EQ(r.status, 0);
  bool seen = false;
  for (const std::string& l : r.lines) {
    std::string t;
    if (tn_test::JsonString(l, "time", t) && t == "2007-12-18T21:26:15.879Z") seen = true;
  }
  EXPECT_TRUE(seen);
}

TEST(TnavNmea, BadFilesGiveClearErrors) {
  ASSERT_TRUE(fs::exists(kTnav));
  ToolRun r = RunTnav("/nonexistent/file.nmea");
  EXPECT_EQ(r.status, 1);
  ASSERT_FALSE(r.lines.empty());
  EXPECT_EQ(r.lines.back().rfind("tnav nmea: error: cannot open", 0), 0u) << r.lines.back();

  const fs::path junk = tn::test::TempPath("junk.bin");
  {
    std::ofstream out(junk, std::ios::binary);
    for (int i = 0; i < 5000; ++i) out.put(static_cast<char>((i * 37 + 11) & 0xFF));
    out << "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*00\r\n";  // wrong checksum
  }
  r = RunTnav("'" + junk.string() + "' --json");
  EXPECT_EQ(r.status, 1);
  ASSERT_FALSE(r.lines.empty());
  bool reason = false, message = false;
  for (const auto& l : r.lines) {
    reason = reason || l.find("\"bad checksum\":1") != std::string::npos;
    message = message || (l.rfind("tnav nmea: error: ", 0) == 0 &&
                          l.find("holds no valid NMEA sentence") != std::string::npos);
  }
  EXPECT_TRUE(reason);
  EXPECT_TRUE(message);
  fs::remove(junk);

  r = RunTnav("");
  EXPECT_EQ(r.status, 2);
  r = RunTnav("a b");
  EXPECT_EQ(r.status, 2);
  r = RunTnav("--frobnicate x");
  EXPECT_EQ(r.status, 2);
  r = RunTnav("--help");
  EXPECT_EQ(r.status, 0);
}
