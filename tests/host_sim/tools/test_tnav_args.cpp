// The one argument and number layer of every tool (host_sim/tools/args.hpp, csv_util.hpp),
// its rules tested once here, and through the tools that used to break them.
#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "host_sim/tools/args.hpp"
#include "host_sim/tools/csv_util.hpp"
#include "tests/host_sim/tool_run.hpp"

namespace {

using tn::host::tools::args::Parser;

const std::string kTnav = std::string(TETRANAV_BIN_DIR) + "/tnav";
const std::string kSim = std::string(TETRANAV_BIN_DIR) + "/tetranav-sim";

Parser::Result ParseArgs(Parser& p, std::vector<std::string> args) {
  std::vector<char*> argv{const_cast<char*>("tool")};
  for (std::string& a : args) argv.push_back(&a[0]);
  return p.Parse(static_cast<int>(argv.size()), argv.data());
}

TEST(ArgsLayer, DecimalNumbersOnly) {
  double v = 0;
  // Accepted: the forms people type (C's strtod grammar without hex, inf and nan).
  for (const char* s : {"0", "-12", "+3.5", ".5", "5.", "1e3", "-2.5E-3", "101325"}) {
    EXPECT_TRUE(tn::host::tools::csv::ParseDecimal(s, &v)) << s;
  }
  EXPECT_TRUE(tn::host::tools::csv::ParseDecimal("-2.5E-3", &v));
  EXPECT_DOUBLE_EQ(v, -0.0025);
  for (const char* s : {"", "-", ".", "e5", "0x10", "0X1p3", "nan", "NaN", "inf", "-infinity", "1e", "1e+",
                        "12abc", " 1", "1 ", "1,5", "1e999", "--1"}) {
    EXPECT_FALSE(tn::host::tools::csv::ParseDecimal(s, &v)) << "'" << s << "'";
  }
  EXPECT_TRUE(tn::host::tools::csv::ParseNumber(" 4.25\r", &v));  // a CSV cell may carry blanks and a CR
  EXPECT_DOUBLE_EQ(v, 4.25);
  EXPECT_FALSE(tn::host::tools::csv::ParseNumber("0x1A", &v));
}

TEST(ArgsLayer, OptionRules) {
  double x = 0, y = 7;
  bool flag = false, x_given = false;
  std::vector<std::string> pos;
  auto make = [&](Parser& p) {
    p.Number("--x", &x, -10, 10, &x_given)
        .Number("--y", &y, 0, 1, nullptr, true)
        .Flag("--f", &flag)
        .Positional(&pos, 1);
  };
  {
    Parser p("t");
    make(p);
    EXPECT_EQ(ParseArgs(p, {"--x", "-3", "file", "--f"}), Parser::kOk);
    EXPECT_DOUBLE_EQ(x, -3.0);  // a value may start with '-'
    EXPECT_TRUE(x_given);
    EXPECT_TRUE(flag);
    EXPECT_EQ(pos, std::vector<std::string>{"file"});
    EXPECT_DOUBLE_EQ(y, 7.0);  // untouched default
  }
  const std::vector<std::vector<std::string>> bad = {
      {"--x", "1", "--x", "2"},  // duplicate: an error, not "the last wins"
      {"--f", "--f"},
      {"--x"},  // missing value
      {"--x", "nan"},
      {"--x", "abc"},
      {"--x", "0x5"},
      {"--x", "11"},  // out of range
      {"--y", "0"},   // open lower bound
      {"--z", "1"},   // unknown
      {"a", "b"},     // too many positionals
  };
  for (const auto& args : bad) {
    pos.clear();
    Parser p("t");
    make(p);
    EXPECT_EQ(ParseArgs(p, args), Parser::kError) << args[0] << " " << (args.size() > 1 ? args[1] : "");
  }
  Parser p("t");
  make(p);
  EXPECT_EQ(ParseArgs(p, {"--x", "abc", "--help"}), Parser::kHelp);
  long long n = 0;
  Parser q("t");
  q.Integer("--n", &n, 0, 100);
  EXPECT_EQ(ParseArgs(q, {"--n", "1.5"}), Parser::kError);
}

int Exit(const std::string& cmd) { return tn::test::RunCommand(cmd + " < /dev/null").exit_code; }

TEST(ArgsLayer, ToolsFollowTheRules) {
  const std::string air = kTnav + " air --diff-pa 500 --oat-c 15 --static-pa ";
  // nan and abc are both "not a number": the same exit code (2, bad arguments).
  EXPECT_EQ(Exit(air + "nan"), 2);
  EXPECT_EQ(Exit(air + "abc"), 2);
  EXPECT_EQ(Exit(air + "0x18bcd"), 2);  // 101325 in hex: not taken as a decimal
  EXPECT_EQ(Exit(air + "101325"), 0);
  EXPECT_EQ(Exit(air + "101325 --oat-c 20"), 2);  // --oat-c twice
  const std::string wmm = kTnav + " wmm --lon-deg 13 --alt-km 0 --year 2026.5 --lat-deg ";
  EXPECT_EQ(Exit(wmm + "52"), 0);
  EXPECT_EQ(Exit(wmm + "52 --lat-deg 53"), 2);
  EXPECT_EQ(Exit(wmm + "0x34"), 2);
  EXPECT_EQ(Exit(kTnav + " geodesy gravity --no-header --no-header"), 2);
  EXPECT_EQ(Exit(kTnav + " nmea x --json --json"), 2);
  EXPECT_EQ(Exit(kTnav + " decode --input a.csv --input b.csv"), 2);
  EXPECT_EQ(Exit(kTnav + " decode --noise-study --samples 0x10"), 2);
  EXPECT_EQ(Exit(kTnav + " log info x.tnr --json --json"), 2);
  const std::string out = tn::test::TempPath("args.tnr");
  EXPECT_EQ(Exit(kTnav + " log synth " + out + " --gps-noise-m -1"), 2);
  EXPECT_EQ(Exit(kTnav + " log synth " + out + " --duration-s 1 --duration-s 2"), 2);
  EXPECT_EQ(Exit(kTnav + " log synth " + out + " --seed 0x10"), 2);
  EXPECT_EQ(Exit(kSim + " --duration-s 1 --duration-s 2"), 2);
  EXPECT_EQ(Exit(kSim + " --duration-s 0x10"), 2);
  EXPECT_EQ(Exit(kSim + " --duration-s nan"), 2);
}

// The subcommands with their own option parsing (calibrate, calibrate array, ins, plot, panel, faults) follow
// the same duplicate rule, checked once in tnav_main before any of them runs; plot's --out is meant to
// repeat.
TEST(ArgsLayer, AnOptionGivenTwiceIsAnErrorInEverySubcommand) {
  for (const char* cmd :
       {"calibrate mag --input a.csv --input b.csv --field-nt 50000",
        "calibrate array --input a.csv --input b.csv", "ins --imu a.txt --imu b.txt --out x.nav",
        "ins score a.nav b.nav --json --json", "panel --replay a.tnr --replay b.tnr",
        "faults a.tnr b.tnr --gps-outage 1,2 --gps-outage 3,4",
        "plot replay a.csv --out a.png --size 640,480 --size 800,600"}) {
    const tn::test::ToolResult r = tn::test::RunCommand(kTnav + " " + cmd + " < /dev/null");
    EXPECT_EQ(r.exit_code, 2) << cmd;
    EXPECT_NE(r.err.find("given twice"), std::string::npos) << cmd << ": " << r.err;
  }
}

TEST(ArgsLayer, ADirectoryIsNotReportedEmpty) {
  const std::string dir = tn::test::ProcessTempDir();
  for (const std::string& cmd : {kTnav + " decode --input " + dir, kTnav + " log info " + dir,
                                 kTnav + " nmea " + dir, kSim + " --replay " + dir}) {
    const tn::test::ToolResult r = tn::test::RunCommand(cmd + " < /dev/null");
    EXPECT_EQ(r.exit_code, 1) << cmd;
    EXPECT_NE(r.err.find("is a directory"), std::string::npos) << cmd << ": " << r.err;
    EXPECT_EQ(r.err.find("empty"), std::string::npos) << cmd << ": " << r.err;
  }
}

TEST(ArgsLayer, LogConvertOfAHeaderFollowedByGarbageFails) {
  const std::string good = tn::test::TempPath("g.tnr"), csv = tn::test::TempPath("g.csv");
  ASSERT_EQ(Exit(kTnav + " log synth " + good + " --duration-s 1"), 0);
  ASSERT_EQ(Exit(kTnav + " log convert " + good + " " + csv), 0);
  const std::string text = tn::test::ReadWholeFile(csv);
  const std::size_t names_end = text.find('\n', text.find("t_s,sensor")) + 1;
  const std::string head = text.substr(0, names_end);
  const std::string bad = tn::test::TempPath("bad.csv"), out = tn::test::TempPath("bad.tnr");
  for (const std::string& garbage :
       {std::string("#garbage\n#more\n"), std::string("\n\n\n"), std::string("# x\n"), std::string("hello\n"),
        std::string("\x01\x02\n")}) {
    std::ofstream(bad, std::ios::binary | std::ios::trunc) << head << garbage;
    const tn::test::ToolResult r = tn::test::RunCommand(kTnav + " log convert " + bad + " " + out);
    EXPECT_EQ(r.exit_code, 1) << "garbage '" << garbage << "': " << r.err;
    EXPECT_EQ(r.err.find("wrote 0 frames"), std::string::npos) << r.err;
  }
}

}  // namespace
