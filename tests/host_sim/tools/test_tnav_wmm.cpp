// End-to-end: `tnav wmm` against an independent implementation (GeographicLib::MagneticModel fed with the
// published coefficient files, tests/math/test_wmm_geographiclib.hpp) at random points and dates drawn at
// test time (seed printed; TETRANAV_TEST_SEED replays), NOAA's official table, and bad arguments.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>

#include "tests/host_sim/tool_run.hpp"
#include "tests/math/test_wmm_geographiclib.hpp"

namespace {

const std::string kTnav = std::string(TETRANAV_BIN_DIR) + "/tnav";

struct RunResult {
  int status;
  std::string out;
};

RunResult RunTnav(const std::string& args) {
  const tn::test::ToolResult r = tn::test::RunShell(kTnav + " wmm " + args + " 2>&1");
  return {r.exit_code, r.out};
}

// Minimal parser for the flat JSON object tnav prints: "key": number | null | "string" | [strings].
std::map<std::string, std::string> ParseFlatJson(const std::string& s) {
  std::map<std::string, std::string> kv;
  size_t i = 0;
  while ((i = s.find('"', i)) != std::string::npos) {
    const size_t k_end = s.find('"', i + 1);
    if (k_end == std::string::npos) break;
    const std::string key = s.substr(i + 1, k_end - i - 1);
    size_t v = s.find(':', k_end);
    if (v == std::string::npos) break;
    ++v;
    while (v < s.size() && s[v] == ' ') ++v;
    size_t v_end;
    if (s[v] == '"') {
      v_end = s.find('"', v + 1) + 1;
    } else if (s[v] == '[') {
      v_end = s.find(']', v) + 1;
    } else {
      v_end = s.find_first_of(",}", v);
    }
    kv[key] = s.substr(v, v_end - v);
    i = v_end;
  }
  return kv;
}

double Num(const std::map<std::string, std::string>& kv, const std::string& key) {
  const auto it = kv.find(key);
  if (it == kv.end()) {
    ADD_FAILURE() << "missing key " << key;
    return NAN;
  }
  return std::strtod(it->second.c_str(), nullptr);
}

uint64_t TestSeed() {
  if (const char* s = std::getenv("TETRANAV_TEST_SEED")) return std::strtoull(s, nullptr, 10);
  std::random_device rd;
  return (uint64_t(rd()) << 32) ^ rd();
}

std::string TempDir(const char* tag) {
  const auto dir = std::filesystem::temp_directory_path() /
                   (std::string("tetranav_tool_") + tag + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir.string();
}

class TnavWmm : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(kTnav))
      FAIL() << kTnav << " not built (cmake --build --preset host --target tnav)";
  }
};

void CheckAgainstOracle(const GeographicLib::MagneticModel& mm, const char* model, double lat, double lon,
                        double alt_km, double year) {
  char args[256];
  std::snprintf(args, sizeof(args),
                "--lat-deg %.10f --lon-deg %.10f --alt-km %.10f --year %.10f --model %s --json", lat, lon,
                alt_km, year, model);
  SCOPED_TRACE(args);
  const RunResult r = RunTnav(args);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto kv = ParseFlatJson(r.out);
  const auto o = tn_test::EvalOracle(mm, year, lat, lon, alt_km * 1000.0);
  double H, F, D, I, Ht, Ft, Dt, It;
  GeographicLib::MagneticModel::FieldComponents(o.y, o.x, -o.z, o.yd, o.xd, -o.zd, H, F, D, I, Ht, Ft, Dt,
                                                It);
  // tnav prints 6 decimals of nT and 8 of degrees.
  EXPECT_NEAR(Num(kv, "x_nt"), o.x, 1e-5);
  EXPECT_NEAR(Num(kv, "y_nt"), o.y, 1e-5);
  EXPECT_NEAR(Num(kv, "z_nt"), o.z, 1e-5);
  EXPECT_NEAR(Num(kv, "h_nt"), H, 1e-5);
  EXPECT_NEAR(Num(kv, "f_nt"), F, 1e-5);
  EXPECT_NEAR(Num(kv, "inclination_deg"), I, 1e-7);
  EXPECT_NEAR(Num(kv, "x_nt_per_year"), o.xd, 1e-5);
  EXPECT_NEAR(Num(kv, "y_nt_per_year"), o.yd, 1e-5);
  EXPECT_NEAR(Num(kv, "z_nt_per_year"), o.zd, 1e-5);
  EXPECT_NEAR(Num(kv, "h_nt_per_year"), Ht, 1e-5);
  EXPECT_NEAR(Num(kv, "f_nt_per_year"), Ft, 1e-5);
  EXPECT_NEAR(Num(kv, "inclination_deg_per_year"), It, 1e-7);
  if (H > 100.0) {
    EXPECT_NEAR(std::remainder(Num(kv, "declination_deg") - D, 360.0), 0.0, 1e-6);
    EXPECT_NEAR(Num(kv, "declination_deg_per_year"), Dt, 1e-6);
  }
  ASSERT_TRUE(kv.count("gv_deg"));
  if (std::fabs(lat) >= 55.0) {
    const double gv_expected = lat > 0 ? D - lon : D + lon;
    EXPECT_NEAR(std::remainder(Num(kv, "gv_deg") - gv_expected, 360.0), 0.0, 1e-6);
  } else {
    EXPECT_EQ(kv.at("gv_deg"), "null");
  }
  ASSERT_TRUE(kv.count("warnings"));
}

TEST_F(TnavWmm, AgreesWithGeographicLibAtRandomPointsAndDates) {
  const std::string src = TETRANAV_SOURCE_DIR;
  const std::string wdir = TempDir("wmm"), idir = TempDir("igrf");
  auto wmm = tn_test::MakeWmmOracle(src + "/math/data/WMM2025.COF", wdir);
  auto igrf = tn_test::MakeIgrfOracle(src + "/math/data/IGRF14.SHC", idir);
  std::filesystem::remove_all(wdir);
  std::filesystem::remove_all(idir);
  ASSERT_TRUE(wmm && igrf);
  const uint64_t seed = TestSeed();
  std::printf("TnavWmm seed: %llu (TETRANAV_TEST_SEED to replay)\n", (unsigned long long)seed);
  RecordProperty("seed", std::to_string(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 80; ++i) {
    const double lat = std::asin(u(rng)) * 180.0 / 3.14159265358979323846;
    const double lon = 180.0 * u(rng);
    const double alt_km = -1.0 + 851.0 * 0.5 * (u(rng) + 1.0);
    CheckAgainstOracle(*wmm, "wmm2025", lat, lon, alt_km, 2025.0 + 2.5 * (u(rng) + 1.0));
    CheckAgainstOracle(*igrf, "igrf14", lat, lon, alt_km, 1900.0 + 65.0 * (u(rng) + 1.0));
  }
}

TEST_F(TnavWmm, ReproducesTheOfficialTable) {
  std::ifstream in(std::string(TETRANAV_TEST_DATA_DIR) + "/wmm/WMM2025_TEST_VALUES.txt");
  std::string line;
  int rows = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    double year, alt, lat, lon, d, inc, h, x, y, z, f;
    ss >> year >> alt >> lat >> lon >> d >> inc >> h >> x >> y >> z >> f;
    std::ostringstream args;
    args << "--lat-deg " << lat << " --lon-deg " << lon << " --alt-km " << alt << " --year " << year
         << " --json";
    const RunResult r = RunTnav(args.str());
    ASSERT_EQ(r.status, 0) << r.out;
    const auto kv = ParseFlatJson(r.out);
    EXPECT_NEAR(Num(kv, "x_nt"), x, 0.1) << line;
    EXPECT_NEAR(Num(kv, "y_nt"), y, 0.1) << line;
    EXPECT_NEAR(Num(kv, "z_nt"), z, 0.1) << line;
    EXPECT_NEAR(Num(kv, "f_nt"), f, 0.1) << line;
    EXPECT_NEAR(Num(kv, "declination_deg"), d, 0.01) << line;
    EXPECT_NEAR(Num(kv, "inclination_deg"), inc, 0.01) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 100);
}

TEST_F(TnavWmm, WarningsAreReported) {
  const RunResult old = RunTnav("--lat-deg 10 --lon-deg 20 --alt-km 0 --year 2024.5 --json");
  ASSERT_EQ(old.status, 0);
  EXPECT_NE(ParseFlatJson(old.out).at("warnings").find("date_outside_model_validity"), std::string::npos);
  const RunResult high = RunTnav("--lat-deg 10 --lon-deg 20 --alt-km 900 --year 2026 --json");
  ASSERT_EQ(high.status, 0);
  EXPECT_NE(ParseFlatJson(high.out).at("warnings").find("height_outside"), std::string::npos);
  const RunResult ok = RunTnav("--lat-deg 10 --lon-deg 20 --alt-km 0 --year 2026-03-01 --json");
  ASSERT_EQ(ok.status, 0);
  EXPECT_EQ(ParseFlatJson(ok.out).at("warnings"), "[]");
  const RunResult igrf = RunTnav("--lat-deg 10 --lon-deg 20 --alt-km 0 --year 1955 --model igrf14 --json");
  ASSERT_EQ(igrf.status, 0);
  EXPECT_EQ(ParseFlatJson(igrf.out).at("warnings"), "[]");
  EXPECT_EQ(ParseFlatJson(igrf.out).at("model"), "\"IGRF-14\"");
}

TEST_F(TnavWmm, BadArgumentsGiveAClearErrorAndNonZeroExit) {
  const char* bad[] = {
      "--lat-deg 90.5 --lon-deg 0 --alt-km 0 --year 2026",
      "--lat-deg -91 --lon-deg 0 --alt-km 0 --year 2026",
      "--lat-deg abc --lon-deg 0 --alt-km 0 --year 2026",
      "--lat-deg 10 --lon-deg 1e999 --alt-km 0 --year 2026",
      "--lat-deg 10 --lon-deg nan --alt-km 0 --year 2026",
      "--lat-deg 10 --lon-deg 0 --alt-km 0 --year 2026x",
      "--lat-deg 10 --lon-deg 0 --alt-km 0 --year 2026-02-30",
      "--lat-deg 10 --lon-deg 0 --alt-km 0 --year 1800",
      "--lat-deg 10 --lon-deg 400 --alt-km 0 --year 2026",
      "--lat-deg 10 --lon-deg 0 --year 2026",
      "--lat-deg 10 --lon-deg 0 --alt-km 0 --year 2026 --model wmm2020",
      "--lat-deg 10 --lon-deg 0 --alt-km 0 --year 2026 --bogus",
      "--lat-deg",
  };
  for (const char* a : bad) {
    const RunResult r = RunTnav(a);
    EXPECT_EQ(r.status, 2) << a << "\n" << r.out;
    EXPECT_NE(r.out.find("tnav wmm: error: "), std::string::npos) << a << "\n" << r.out;
  }
  const RunResult help = RunTnav("--help");
  EXPECT_EQ(help.status, 0);
  EXPECT_NE(help.out.find("usage: tnav wmm"), std::string::npos);
}

}  // namespace
