// The NMEA parser and fix assembler against EVERY gpsd regression capture in tests/data/nmea: each fix gpsd
// reports (time of day, lat, lon, altitude, speed, track, mode) must be reproduced (rules in
// test_nmea_gpsd_reference.hpp; deliberate differences in docs/gps.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "drivers/nmea/nmea.hpp"
#include "tests/drivers/nmea/test_nmea_gpsd_reference.hpp"

namespace nmea = tn::drivers::nmea;
namespace fs = std::filesystem;

namespace {

std::vector<fs::path> Captures() {
  std::vector<fs::path> out;
  for (const auto& e : fs::recursive_directory_iterator(fs::path(TETRANAV_TEST_DATA_DIR) / "nmea")) {
    if (e.path().extension() == ".log" && fs::exists(e.path().string() + ".chk")) out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

tn_test::RefFix ToRef(const nmea::Fix& f, int index) {
  tn_test::RefFix r;
  r.line = index;
  r.has_time = f.time.valid;
  r.tod_ms = static_cast<long>(f.time.ms);
  r.mode = static_cast<int>(f.mode);
  r.has_pos = f.has_position;
  r.lat = f.lat_deg;
  r.lon = f.lon_deg;
  r.has_alt = f.has_alt;
  r.alt = static_cast<double>(f.alt_msl_m);
  r.has_speed = f.has_speed;
  r.speed = static_cast<double>(f.speed_mps);
  r.has_track = f.has_track;
  r.track = static_cast<double>(f.track_deg);
  return r;
}

struct Decoded {
  std::vector<tn_test::RefFix> fixes;
  int rejected = 0;
  std::vector<std::string> rejected_lines;
};

Decoded DecodeBytes(const std::string& bytes) {
  Decoded d;
  nmea::LineAssembler lines;
  nmea::FixAssembler assembler;
  nmea::Sentence s;
  nmea::Fix fix;
  for (char c : bytes) {
    if (!lines.Push(static_cast<std::uint8_t>(c))) continue;
    const nmea::ParseError e = nmea::ParseSentence(lines.Line(), lines.Length(), s);
    if (e == nmea::ParseError::kOk) {
      if (assembler.Add(s, fix)) d.fixes.push_back(ToRef(fix, static_cast<int>(d.fixes.size())));
    } else if (e != nmea::ParseError::kUnsupported) {
      ++d.rejected;
      d.rejected_lines.push_back(std::string(lines.Line(), lines.Length()) + " : " + nmea::ToString(e));
    }
  }
  if (assembler.Flush(fix)) d.fixes.push_back(ToRef(fix, static_cast<int>(d.fixes.size())));
  return d;
}

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace

TEST(NmeaGpsd, EveryCaptureIsPresent) {
  // The shared set: u-blox (NEO-M8N, LEA-5H), SiRF (BU-353S4, GPS-360), MediaTek (MT3339, BT-Q818), Motorola,
  // Trimble RTK (fuzzy cases). A fresh clone must carry all of them.
  EXPECT_GE(Captures().size(), 8u);
}

TEST(NmeaGpsd, ReproducesEveryGpsdFixOfEveryCapture) {
  int total_cycles = 0;
  for (const fs::path& log : Captures()) {
    SCOPED_TRACE(log.filename().string());
    const auto gpsd = tn_test::LoadGpsdTpvs(log.string() + ".chk");
    ASSERT_FALSE(gpsd.empty());
    const Decoded d = DecodeBytes(ReadAll(log));
    const auto c = tn_test::CompareWithGpsd(gpsd, d.fixes, tn_test::CyclesWithReceiverSpeed(log.string()));
    for (const auto& e : c.errors) ADD_FAILURE() << e;
    EXPECT_EQ(c.matched_cycles, c.gpsd_cycles);
    total_cycles += c.matched_cycles;
    std::printf(
        "%-26s gpsd TPVs %3d cycles %3d matched %3d time-less %d; ours %3d (unreported by gpsd %d), "
        "gpsd model speeds %d, rejected lines %d\n",
        log.filename().string().c_str(), c.gpsd_tpvs, c.gpsd_cycles, c.matched_cycles, c.timeless_checked,
        c.our_fixes, c.our_unreported, c.speed_from_gpsd_model, d.rejected);
    for (const auto& r : d.rejected_lines) std::printf("    rejected: %s\n", r.c_str());
    // gpsd decodes every receiver sentence of these captures (the fuzzy cases included), so may we: the only
    // rejections allowed are '$' fragments inside the capture's '#' comment header.
    std::istringstream in(ReadAll(log));
    std::string line;
    int comment_fragments = 0;
    while (std::getline(in, line))
      comment_fragments += (line[0] == '#' && line.find('$') != std::string::npos);
    EXPECT_LE(d.rejected, comment_fragments);
  }
  EXPECT_GE(total_cycles, 150);  // 150 distinct gpsd cycles in the shared set
}

namespace {

struct SkyRef {
  bool has_nsat = false, has_hdop = false, has_pdop = false, has_vdop = false;
  double nsat = 0, hdop = 0, pdop = 0, vdop = 0;
  bool cycle_had_gsa = false, cycle_had_gga = false, cycle_had_gsv = false;
};

// Per cycle (time of day of the latest time-stamped sentence before it in the .chk): gpsd's last SKY values.
std::map<long, SkyRef> GpsdSkyByCycle(const std::string& chk) {
  std::map<long, SkyRef> out;
  std::ifstream in(chk);
  std::string line;
  long cur = -1;
  while (std::getline(in, line)) {
    if (line.size() > 7 && line[0] == '$') {
      const std::string type = line.substr(3, 3);
      std::vector<std::string> f;
      std::stringstream ss(line.substr(0, line.find('*')));
      std::string item;
      while (std::getline(ss, item, ',')) f.push_back(item);
      std::string t;
      if ((type == "GGA" || type == "RMC") && f.size() > 1) t = f[1];
      if (type == "GLL" && f.size() > 5) t = f[5];
      if (t.size() >= 6) {
        cur = (std::stol(t.substr(0, 2)) * 60 + std::stol(t.substr(2, 2))) * 60000L +
              std::lround(std::stod(t.substr(4)) * 1000.0);
      }
      if (cur >= 0) {
        SkyRef& r = out[cur];
        r.cycle_had_gsa = r.cycle_had_gsa || type == "GSA";
        r.cycle_had_gga = r.cycle_had_gga || (type == "GGA" && f.size() > 6 && f[6] != "0");
        r.cycle_had_gsv = r.cycle_had_gsv || type == "GSV";
      }
    } else if (cur >= 0 && line.rfind("{\"class\":\"SKY\"", 0) == 0) {
      SkyRef& r = out[cur];
      double v = 0;
      if (tn_test::JsonNumber(line, "nSat", v)) r.has_nsat = true, r.nsat = v;
      if (tn_test::JsonNumber(line, "hdop", v)) r.has_hdop = true, r.hdop = v;
      if (tn_test::JsonNumber(line, "pdop", v)) r.has_pdop = true, r.pdop = v;
      if (tn_test::JsonNumber(line, "vdop", v)) r.has_vdop = true, r.vdop = v;
    }
  }
  return out;
}

}  // namespace

TEST(NmeaGpsd, DopsAndSatellitesInViewMatchGpsdSky) {
  // gpsd's SKY reports carry HDOP/PDOP/VDOP (from GSA, HDOP also from GGA) and nSat (satellites in view,
  // summed over the GSV groups of all constellations). Where the cycle itself sent the sentence, our fix must
  // agree.
  int compared = 0;
  for (const fs::path& log : Captures()) {
    SCOPED_TRACE(log.filename().string());
    const auto sky = GpsdSkyByCycle(log.string() + ".chk");
    nmea::LineAssembler lines;
    nmea::FixAssembler assembler;
    nmea::Sentence s;
    nmea::Fix fix;
    std::vector<nmea::Fix> fixes;
    for (char c : ReadAll(log)) {
      if (lines.Push(static_cast<std::uint8_t>(c)) &&
          nmea::ParseSentence(lines.Line(), lines.Length(), s) == nmea::ParseError::kOk &&
          assembler.Add(s, fix)) {
        fixes.push_back(fix);
      }
    }
    if (assembler.Flush(fix)) fixes.push_back(fix);
    for (const nmea::Fix& f : fixes) {
      const auto it = sky.find(static_cast<long>(f.time.ms));
      if (it == sky.end()) continue;
      const SkyRef& r = it->second;
      const std::string where = "tod " + std::to_string(f.time.ms);
      if (r.cycle_had_gsa && r.has_pdop) {
        ASSERT_TRUE(f.has_pdop) << where;
        EXPECT_NEAR(f.pdop, r.pdop, 0.0051) << where;
        ++compared;
      }
      if (r.cycle_had_gsa && r.has_vdop) {
        ASSERT_TRUE(f.has_vdop) << where;
        EXPECT_NEAR(f.vdop, r.vdop, 0.0051) << where;
      }
      if ((r.cycle_had_gsa || r.cycle_had_gga) && r.has_hdop) {
        ASSERT_TRUE(f.has_hdop) << where;
        EXPECT_NEAR(f.hdop, r.hdop, 0.0051) << where;
        ++compared;
      }
      if (r.cycle_had_gsv && r.has_nsat) {
        EXPECT_EQ(f.sats_in_view, static_cast<int>(r.nsat)) << where;
        ++compared;
      }
    }
  }
  std::printf("DOP and satellites-in-view comparisons with gpsd SKY: %d\n", compared);
  EXPECT_GT(compared, 200);
}
