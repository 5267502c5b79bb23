// Every host tool and subcommand on inputs that are not readable files (a directory, a
// missing path, a path under a regular file, a device, /proc/self/mem, an empty file) gives one error line
// and its documented exit code (1: bad input data), never a crash (an uncaught std::ios_base::failure aborted
// with 134 before); every write is checked (stdout or --output on /dev/full exits non-zero); no tool prints
// NaN.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fstream>
#include <string>
#include <vector>

#include "tests/host_sim/tool_run.hpp"

namespace {

const std::string kBin = std::string(TETRANAV_BIN_DIR);
const std::string kTnav = kBin + "/tnav";
const std::string kSim = kBin + "/tetranav-sim";

std::string Tmp(const std::string& name) { return tn::test::TempPath(name); }

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
}

// A 4-sensor array CSV: the array at rest under gravity (a_i = (0, 0, -9.80665) m/s^2 for every sensor).
std::string GoodDecodeCsv() {
  std::string s = "t_s";
  for (int i = 1; i <= 4; ++i) {
    for (const char* ax : {"x", "y", "z"}) s += ",a" + std::to_string(i) + ax + "_mps2";
  }
  s += "\n";
  for (int k = 0; k < 3; ++k) {
    s += std::to_string(0.005 * k);
    for (int i = 0; i < 4; ++i) s += ",0,0,-9.80665";
    s += "\n";
  }
  return s;
}

struct BadPath {
  const char* kind;
  std::string tnr, csv;  // the same kind of path, once with each suffix the tools dispatch on
};

// The bad inputs, built once per process in its scratch directory.
const std::vector<BadPath>& BadPaths() {
  static const std::vector<BadPath> paths = [] {
    std::vector<BadPath> p;
    ::mkdir(Tmp("dir.tnr").c_str(), 0755);
    ::mkdir(Tmp("dir.csv").c_str(), 0755);
    p.push_back({"directory", Tmp("dir.tnr"), Tmp("dir.csv")});
    p.push_back({"missing path", Tmp("missing.tnr"), Tmp("missing.csv")});
    WriteFile(Tmp("plain"), "x\n");
    p.push_back({"path under a regular file", Tmp("plain/x.tnr"), Tmp("plain/x.csv")});
    for (const char* dev : {"null", "zero"}) {
      const std::string tnr = Tmp(std::string("dev_") + dev + ".tnr"),
                        csv = Tmp(std::string("dev_") + dev + ".csv");
      EXPECT_EQ(::symlink((std::string("/dev/") + dev).c_str(), tnr.c_str()), 0);
      EXPECT_EQ(::symlink((std::string("/dev/") + dev).c_str(), csv.c_str()), 0);
      p.push_back({dev[0] == 'n' ? "device /dev/null" : "device /dev/zero", tnr, csv});
    }
    EXPECT_EQ(::symlink("/proc/self/mem", Tmp("mem.tnr").c_str()), 0);
    EXPECT_EQ(::symlink("/proc/self/mem", Tmp("mem.csv").c_str()), 0);
    p.push_back({"/proc/self/mem", Tmp("mem.tnr"), Tmp("mem.csv")});
    WriteFile(Tmp("empty.tnr"), "");
    WriteFile(Tmp("empty.csv"), "");
    p.push_back({"empty file", Tmp("empty.tnr"), Tmp("empty.csv")});
    return p;
  }();
  return paths;
}

// Runs a command (under `timeout`, so /dev/zero cannot hang the test) and checks the contract: exit 1 and
// exactly one stderr line starting with `prefix`.
void ExpectOneLineError(const std::string& cmd, const std::string& prefix, const std::string& what) {
  const tn::test::ToolResult r = tn::test::RunCommand("timeout 60 " + cmd + " < /dev/null");
  EXPECT_EQ(r.exit_code, 1) << what << ": " << cmd << "\nstderr: " << r.err;
  std::string err = r.err;
  if (!err.empty() && err.back() == '\n') err.pop_back();
  EXPECT_EQ(err.find('\n'), std::string::npos) << what << ": more than one line from " << cmd << ":\n"
                                               << r.err;
  EXPECT_EQ(err.rfind(prefix, 0), 0u) << what << ": " << cmd << "\nstderr: " << r.err;
  EXPECT_EQ(r.out.find("nan"), std::string::npos) << cmd << ": " << r.out;
}

TEST(ToolRobustness, EveryToolAndSubcommandOnUnreadableInputs) {
  const std::string good_csv = Tmp("good_decode.csv"), good_tnr = Tmp("good.tnr");
  WriteFile(good_csv, GoodDecodeCsv());
  ASSERT_EQ(tn::test::RunCommand(kTnav + " log synth " + good_tnr + " --duration-s 1").exit_code, 0);
  for (const BadPath& p : BadPaths()) {
    const std::vector<std::pair<std::string, std::string>> runs = {
        {kTnav + " log info " + p.tnr, "tnav log: error: "},
        {kTnav + " log info " + p.tnr + " --json", "tnav log: error: "},
        {kTnav + " log convert " + p.tnr + " " + Tmp("out.csv"), "tnav log: error: "},
        {kTnav + " log convert " + p.csv + " " + Tmp("out.tnr"), "tnav log: error: "},
        {kTnav + " decode --input " + p.csv, "tnav decode: error: "},
        {kTnav + " decode --input " + good_csv + " --positions " + p.csv, "tnav decode: error: "},
        {kTnav + " nmea " + p.tnr, "tnav nmea: error: "},
        {kTnav + " nmea " + p.tnr + " --json", "tnav nmea: error: "},
        {kSim + " --replay " + p.tnr, "tetranav-sim: error: "},
        {kSim + " --replay " + p.tnr + " --out " + Tmp("nav.csv"), "tetranav-sim: error: "},
    };
    for (const auto& [cmd, prefix] : runs) ExpectOneLineError(cmd, prefix, p.kind);
    // stdin readers: the shell opens the path, so only the kinds a shell can open.
    if (std::string(p.kind) != "missing path" && std::string(p.kind) != "path under a regular file") {
      for (const char* mode : {"lla2ecef", "ecef2lla", "gravity"}) {
        const tn::test::ToolResult r =
            tn::test::RunCommand("timeout 60 " + kTnav + " geodesy " + mode + " < " + p.csv);
        EXPECT_EQ(r.exit_code, 1) << p.kind << " geodesy " << mode << ": " << r.err;
        EXPECT_EQ(r.err.rfind("tnav geodesy: error: ", 0), 0u) << r.err;
        EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
      }
    }
  }
  // Outputs that cannot be written: a directory, a path under a regular file.
  for (const std::string& out : {Tmp("dir.csv"), Tmp("plain/o.csv")}) {
    ExpectOneLineError(kTnav + " log convert " + good_tnr + " " + out, "tnav log: error: ", "output " + out);
    ExpectOneLineError(kTnav + " decode --input " + good_csv + " --output " + out,
                       "tnav decode: error: ", out);
    ExpectOneLineError(kTnav + " log synth " + good_tnr + " --duration-s 1 --truth " + out,
                       "tnav log: error: ", out);
    ExpectOneLineError(kSim + " --replay " + good_tnr + " --out " + out, "tetranav-sim: error: ", out);
  }
  ExpectOneLineError(kTnav + " log synth " + Tmp("dir.tnr") + " --duration-s 1",
                     "tnav log: error: ", "synth dir");
}

// Item 2: a full disk is an error, not a success.
TEST(ToolRobustness, WritesToAFullDeviceFail) {
  const std::string good_csv = Tmp("w_decode.csv"), good_tnr = Tmp("w.tnr"), full_csv = Tmp("full.csv");
  WriteFile(good_csv, GoodDecodeCsv());
  ASSERT_EQ(tn::test::RunCommand(kTnav + " log synth " + good_tnr + " --duration-s 1").exit_code, 0);
  ASSERT_EQ(::symlink("/dev/full", full_csv.c_str()), 0);
  const std::vector<std::string> runs = {
      kTnav + " decode --input " + good_csv + " --output /dev/full",
      kTnav + " decode --input " + good_csv + " > /dev/full",
      kTnav + " decode --noise-study --samples 10 > /dev/full",
      "printf '52,13,100\\n' | " + kTnav + " geodesy lla2ecef > /dev/full",
      kTnav + " wmm --lat-deg 52 --lon-deg 13 --alt-km 0 --year 2026.5 > /dev/full",
      kTnav + " wmm --lat-deg 52 --lon-deg 13 --alt-km 0 --year 2026.5 --json > /dev/full",
      kTnav + " air --static-pa 101325 --diff-pa 500 --oat-c 15 > /dev/full",
      kTnav + " log info " + good_tnr + " > /dev/full",
      kTnav + " log info " + good_tnr + " --json > /dev/full",
      kTnav + " log convert " + good_tnr + " " + full_csv,
      kTnav + " nmea " + std::string(TETRANAV_TEST_DATA_DIR) + "/nmea/bt-q818.log > /dev/full",
      kTnav + " --help > /dev/full",
      kSim + " --replay " + good_tnr + " --out " + full_csv + " < /dev/null",
      kSim + " --replay " + good_tnr + " < /dev/null > /dev/full",
  };
  for (const std::string& cmd : runs) {
    const tn::test::ToolResult r = tn::test::RunCommand(cmd);
    EXPECT_NE(r.exit_code, 0) << cmd;
    EXPECT_NE(r.exit_code, -1) << cmd << " crashed";
    EXPECT_NE(r.err.find("error"), std::string::npos) << cmd << ": " << r.err;
  }
}

// A failed run leaves an existing output file as it was (it is written beside and renamed when complete).
TEST(ToolRobustness, AFailedRunDoesNotOverwriteAnExistingOutput) {
  const std::string bad = Tmp("bad_decode.csv"), out = Tmp("kept.csv");
  WriteFile(bad, GoodDecodeCsv() + "0.1,0,0,-9.8,0,0,-9.8,0,0,-9.8,0,0,abc\n");
  WriteFile(out, "precious\n");
  const tn::test::ToolResult r = tn::test::RunCommand(kTnav + " decode --input " + bad + " --output " + out);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("line 5"), std::string::npos) << r.err;
  EXPECT_EQ(tn::test::ReadWholeFile(out), "precious\n");
  const std::string csv = Tmp("bad_rec.csv"), tnr = Tmp("kept.tnr");
  WriteFile(csv, "# array_sensor_count=0\nt_s,sensor,g1_radps,g2_radps,g3_radps\n");
  WriteFile(tnr, "precious\n");
  EXPECT_EQ(tn::test::RunCommand(kTnav + " log convert " + csv + " " + tnr).exit_code, 1);
  EXPECT_EQ(tn::test::ReadWholeFile(tnr), "precious\n");
}

// Item 3: a point so far out that the conversion overflows is an error naming the line, never "-nan".
TEST(ToolRobustness, NoToolPrintsNanAsAResult) {
  tn::test::ToolResult r = tn::test::RunCommand("printf '1e200,0,0\\n' | " + kTnav + " geodesy ecef2lla");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_EQ(r.out.find("nan"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("line 1"), std::string::npos) << r.err;
  // NaN or infinity as an input is refused as not a number (exit 2 for arguments, 1 for data).
  r = tn::test::RunCommand("printf 'nan,0,0\\n' | " + kTnav + " geodesy ecef2lla");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out.find("nan"), std::string::npos) << r.out;
  r = tn::test::RunCommand(kTnav + " air --static-pa 101325 --diff-pa inf --oat-c 15");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.out.find("nan"), std::string::npos) << r.out;
  // Readings so large that the decoder overflows: an error, not a row of NaN.
  std::string big = GoodDecodeCsv() + "0.02";
  for (int i = 0; i < 4; ++i) big += ",1e308,-1e308,1e308";
  WriteFile(Tmp("big.csv"), big + "\n");
  r = tn::test::RunCommand(kTnav + " decode --input " + Tmp("big.csv"));
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_EQ(r.out.find("nan"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("inf"), std::string::npos) << r.out;
}

}  // namespace
