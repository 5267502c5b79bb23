// Console: every command, every bad-input case, line editing. Expected texts are the documented console
// contract (firmware/app/console.hpp); the version comes from the top-level CMakeLists.txt.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>
#include <string>

#include "firmware/app/app.hpp"
#include "firmware/app/console.hpp"
#include "firmware/app/ram_storage.hpp"
#include "tests/support/app_rig.hpp"

namespace {

using tn::app::Console;

// The shared App rig (tests/support/app_rig.hpp) with 256-byte record slots; Type() runs the scheduler 40 ms.
using Rig = tn::test::AppRig<256>;

std::string ProjectVersion() {
  std::ifstream f(TETRANAV_SOURCE_DIR "/CMakeLists.txt");
  std::stringstream ss;
  ss << f.rdbuf();
  std::smatch m;
  const std::string text = ss.str();
  if (!std::regex_search(text, m, std::regex(R"(project\(tetranav VERSION ([0-9.]+))"))) return "?";
  return m[1];
}

int Count(const std::string& hay, const std::string& needle) {
  int n = 0;
  for (std::size_t p = hay.find(needle); p != std::string::npos; p = hay.find(needle, p + 1)) ++n;
  return n;
}

TEST(Console, BootPrintsBannerTaskTableAndReady) {
  Rig r;
  r.app.Start();
  const std::string& out = r.uart.tx;
  EXPECT_NE(out.find("tetranav " + ProjectVersion() + " on test-rig"), std::string::npos);
  for (std::size_t i = 0; i < tn::app::kTaskCount; ++i)
    EXPECT_NE(out.find(tn::app::kTaskTable[i].name), std::string::npos);
  EXPECT_NE(out.find("READY\r\n"), std::string::npos);
  EXPECT_GT(out.find("READY"), out.find("cal_optimizer"));  // READY comes last
}

TEST(Console, VersionAnswersNameVersionPlatform) {
  Rig r;
  r.app.Start();
  EXPECT_EQ(r.Type("VERSION\r"), "tetranav " + ProjectVersion() + " platform test-rig\r\n");
  EXPECT_EQ(r.Type("version\n"), "tetranav " + ProjectVersion() + " platform test-rig\r\n");  // any case
  EXPECT_EQ(r.Type("VERSION now\r"), "ERROR bad arguments, usage: VERSION\r\n");
}

TEST(Console, HelpListsEveryCommandAndShowsUsage) {
  Rig r;
  r.app.Start();
  const std::string all = r.Type("HELP\r");
  const tn::app::CommandRegistry& reg = tn::app::BuiltinCommands();
  ASSERT_GE(reg.count, 3u);
  int long_usages = 0;
  for (std::size_t i = 0; i < reg.count; ++i) {
    EXPECT_NE(all.find(reg.commands[i]->usage), std::string::npos) << reg.commands[i]->name;
    EXPECT_NE(all.find(reg.commands[i]->help), std::string::npos) << reg.commands[i]->name;
    // Each usage starts a line and never runs into the help: a space (short usage) or the end of its line
    // follows it; a usage of 24 characters or more has the help on the next line.
    const std::string usage = reg.commands[i]->usage;
    const std::size_t at = all.rfind(usage, 0) == 0 ? 0 : all.find("\n" + usage);
    ASSERT_NE(at, std::string::npos) << usage;
    const char next = all[(at == 0 ? 0 : at + 1) + usage.size()];
    EXPECT_TRUE(next == ' ' || next == '\r') << reg.commands[i]->name << ": " << all;
    if (usage.size() >= 24) ++long_usages;
  }
  for (const char* must : {"HELP", "VERSION", "STATUS"}) EXPECT_NE(reg.Find(must), nullptr) << must;
  EXPECT_EQ(Count(all, "\r\n"), static_cast<int>(reg.count) + long_usages);
  EXPECT_EQ(r.Type("HELP status\r").rfind("usage: STATUS  - ", 0), 0u);
  EXPECT_EQ(r.Type("HELP NOSUCH\r"), "ERROR bad arguments, usage: HELP [command]\r\n");
  EXPECT_EQ(r.Type("HELP a b\r"), "ERROR bad arguments, usage: HELP [command]\r\n");
}

TEST(Console, StatusShowsEveryTaskWithRunsMatchingElapsedTime) {
  Rig r;
  r.app.Start();
  r.RunFor(2000000);  // t = 2.000 s; STATUS typed now runs in the console task's next release (t = 2.000 s)
  const std::string out = r.Type("STATUS\r");
  // 200 Hz releases in [0, 2.000 s]: 401; the console task runs after the 200 Hz chain in the same tick.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(out, m, std::regex(R"(accel_gyro +200 +(\d+) +400 +(\d+) +(\d+))"))) << out;
  EXPECT_EQ(m[1], "200");  // measured rate over the last 1 s window
  EXPECT_EQ(m[2], "401");
  EXPECT_EQ(m[3], "0");
  EXPECT_NE(out.find("uptime_us 2000000"), std::string::npos) << out;
  EXPECT_NE(out.find("cpu_load_pct"), std::string::npos);
  for (const char* col : {"rate_hz", "meas_hz", "runs", "misses", "worst_us", "mean_us", "load_pct"}) {
    EXPECT_NE(out.find(col), std::string::npos) << col;
  }
  for (std::size_t i = 0; i < tn::app::kTaskCount; ++i)
    EXPECT_NE(out.find(tn::app::kTaskTable[i].name), std::string::npos);
  EXPECT_EQ(r.Type("STATUS x\r"), "ERROR bad arguments, usage: STATUS\r\n");
}

// Console alone (no App): line editing and error paths.
struct Bare {
  tn::app::FixedTextOut<8192> out;
  Console c{out, tn::app::BuiltinCommands(), {}, false};
  std::string Feed(const std::string& s) {
    out.clear();
    c.Feed(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
    return out.c_str();
  }
};

const std::string kVersionLine = std::string("tetranav ") + tn::app::VersionString() + "\r\n";

TEST(ConsoleInput, CrLfAndCrLfEachEndOneLine) {
  Bare b;
  EXPECT_EQ(b.Feed("VERSION\r"), kVersionLine);
  EXPECT_EQ(b.Feed("VERSION\n"), kVersionLine);
  EXPECT_EQ(b.Feed("VERSION\r\n"), kVersionLine);  // CR LF is one line end, not two
  EXPECT_EQ(b.Feed("VERSION\rVERSION\n"), kVersionLine + kVersionLine);
  EXPECT_EQ(b.Feed("\n\r\r\n   \r\t\r"), "");  // empty and blank lines are ignored
  EXPECT_EQ(b.c.Errors(), 0u);
}

TEST(ConsoleInput, BackspaceDeleteAndCtrlC) {
  Bare b;
  EXPECT_EQ(b.Feed("VERX\bSION\r"), kVersionLine);
  EXPECT_EQ(b.Feed("VERSIONN\x7F\r"), kVersionLine);
  EXPECT_EQ(b.Feed("\b\b\x7FVERSION\r"), kVersionLine);    // backspace on an empty line is harmless
  EXPECT_EQ(b.Feed("STATUS\x03VERSION\r"), kVersionLine);  // Ctrl-C abandons the partial line
  EXPECT_EQ(b.Feed("HELP\tVERSION\r").rfind("usage: VERSION", 0), 0u);  // tab separates like a space
}

TEST(ConsoleInput, UnknownCommand) {
  Bare b;
  EXPECT_EQ(b.Feed("FLY\r"), "ERROR unknown command 'FLY' (type HELP)\r\n");
  EXPECT_EQ(b.Feed("  status2 x\r"), "ERROR unknown command 'status2' (type HELP)\r\n");
  EXPECT_EQ(b.c.Errors(), 2u);
  EXPECT_EQ(b.c.LinesExecuted(), 0u);
}

TEST(ConsoleInput, OverlongLineIsDiscardedNotTruncated) {
  Bare b;
  // kMaxLine characters exactly is accepted ...
  const std::string fits = "VERSION" + std::string(Console::kMaxLine - 7, ' ');
  EXPECT_EQ(b.Feed(fits + "\r"), kVersionLine);
  // ... one more is rejected whole, even though its first kMaxLine characters would be a valid command.
  const std::string err =
      "ERROR line too long (max " + std::to_string(Console::kMaxLine) + " characters), discarded\r\n";
  EXPECT_EQ(b.Feed(fits + " \r"), err);
  EXPECT_EQ(b.Feed(std::string(500, 'A') + "\r"), err);
  // Backspace after the overflow cannot rescue the line.
  EXPECT_EQ(b.Feed(fits + "XX\b\b\r"), err);
  EXPECT_EQ(b.Feed("VERSION\r"), kVersionLine);  // the next line is fine again
  EXPECT_EQ(b.c.LinesExecuted(), 2u);
}

TEST(ConsoleInput, ControlAndNonAsciiBytesInvalidateTheLine) {
  Bare b;
  EXPECT_EQ(b.Feed("VER\x01SION\r"), "ERROR invalid character 0x01 in line, discarded\r\n");
  EXPECT_EQ(b.Feed("VERSION\xC3\xA9\r"), "ERROR invalid character 0xC3 in line, discarded\r\n");
  // ESC S is a complete two-byte escape sequence (ignored), so "VERION" is what runs.
  EXPECT_EQ(b.Feed("VER\x1BSION\r"), "ERROR unknown command 'VERION' (type HELP)\r\n");
  EXPECT_EQ(b.c.LinesExecuted(), 0u);
}

// Key sequences as xterm sends them (XFree86/xterm "ctlseqs", PC-Style Function Keys): cursor keys CSI A..D
// in normal mode, SS3 A..D in application mode; Home/End CSI H/F, SS3 H/F, and the VT220 forms CSI 1 ~ / CSI
// 4 ~; Delete CSI 3 ~, Page Up CSI 5 ~, F5 CSI 15 ~, modified arrows (Shift-Up) CSI 1 ; 2 A.
const char* const kTerminalKeys[] = {"\x1B[A",  "\x1B[B",  "\x1B[C",  "\x1B[D",  "\x1BOA",   "\x1BOB",
                                     "\x1BOC",  "\x1BOD",  "\x1B[H",  "\x1B[F",  "\x1BOH",   "\x1BOF",
                                     "\x1B[1~", "\x1B[4~", "\x1B[3~", "\x1B[5~", "\x1B[15~", "\x1B[1;2A"};

TEST(ConsoleInput, TerminalKeySequencesAreIgnoredWhole) {
  Bare b;
  for (const char* key : kTerminalKeys) {
    EXPECT_EQ(b.Feed(std::string(key) + "VERSION\r"), kVersionLine) << key + 1;
    EXPECT_EQ(b.Feed(std::string("VER") + key + "SION\r"), kVersionLine) << key + 1;
    EXPECT_EQ(b.Feed(std::string("VERSIONX") + key + "\b\r"), kVersionLine)
        << key + 1;  // backspace still works
  }
  EXPECT_EQ(b.c.Errors(), 0u);
  EXPECT_EQ(b.c.EscapesIgnored(), 3u * (sizeof(kTerminalKeys) / sizeof(kTerminalKeys[0])));
}

TEST(ConsoleInput, ControlByteEndsAnEscapeSequence) {
  Bare b;
  EXPECT_EQ(b.Feed("VERSION\x1B\r"), kVersionLine);        // lone ESC, then the line end still counts
  EXPECT_EQ(b.Feed("VERSION\x1B[12\r"), kVersionLine);     // CSI cut by CR
  EXPECT_EQ(b.Feed("VERSION\x1BO\n"), kVersionLine);       // SS3 cut by LF
  EXPECT_EQ(b.Feed("VERSIONX\x1B[\b\r"), kVersionLine);    // BS inside a CSI aborts it and deletes
  EXPECT_EQ(b.Feed("VERSION\x1B\x1B[A\r"), kVersionLine);  // ESC ESC [ A: the second ESC starts a sequence
  EXPECT_EQ(b.Feed("VERS\x1B[A\x03VERSION\r"), kVersionLine);  // Ctrl-C still abandons the line
}

// A terminal's view of the echo: printable characters at the cursor, BS moves one left, CR/LF end the line.
std::string RenderEchoedLine(const std::string& echo) {
  std::string screen;
  std::size_t cursor = 0;
  for (const char ch : echo) {
    if (ch == '\r' || ch == '\n') break;
    if (ch == '\b') {
      if (cursor > 0) --cursor;
      continue;
    }
    if (cursor < screen.size()) {
      screen[cursor] = ch;
    } else {
      screen.push_back(ch);
    }
    ++cursor;
  }
  while (!screen.empty() && screen.back() == ' ') screen.pop_back();
  return screen;
}

TEST(ConsoleInput, EchoedLineIsTheExecutedLine) {
  // The unknown-command error quotes the command word as executed; the echo shows what the user saw.
  const std::string inputs[] = {"ABC\x1B[D\x1B[DX\r", "AB\x1B[AC\bD\r", "ZZ\x1BOH\x1B[FQ\b\bW\r",
                                "Q\x1B[3~\x1B[1;5CR\r", "\x1B[15~K\bKK\r"};
  for (const std::string& in : inputs) {
    tn::app::FixedTextOut<512> out;
    Console c{out, tn::app::BuiltinCommands(), {}, true};
    c.Feed(reinterpret_cast<const std::uint8_t*>(in.data()), in.size());
    const std::string all = out.c_str();
    const std::size_t eol = all.find("\r\n");
    ASSERT_NE(eol, std::string::npos) << all;
    const std::string shown = RenderEchoedLine(all.substr(0, eol));
    EXPECT_EQ(all.substr(eol + 2), "ERROR unknown command '" + shown + "' (type HELP)\r\n") << all;
  }
}

TEST(ConsoleInput, TooManyArguments) {
  Bare b;
  EXPECT_EQ(b.Feed("HELP 1 2 3 4 5 6 7 8\r"), "ERROR too many arguments (max 7)\r\n");
  EXPECT_EQ(b.c.LinesExecuted(), 0u);
}

// A bad argument is an argument error whether or not a navigation system is installed.
TEST(ConsoleInput, AirQnhArgumentCheckedWithoutNavigation) {
  Bare b;
  const std::string arg_error = "ERROR AIR QNH: give hPa between 870 and 1085\r\n";
  for (const char* bad :
       {"AIR QNH abc\r", "AIR QNH nan\r", "AIR QNH 869.9\r", "AIR QNH 1085.1\r", "AIR QNH 1e3x\r"}) {
    EXPECT_EQ(b.Feed(bad), arg_error) << bad;
  }
  EXPECT_EQ(b.Feed("AIR QNH 1013.25\r"), "AIR no navigation installed\r\n");  // a good value: nothing to set
  EXPECT_EQ(b.Feed("AIR\r"), "AIR no navigation installed\r\n");
}

// Execute() (scripts, tests) applies the typed-input character rule (found by tests/fuzz/fuzz_console.cpp: a
// CR inside an Execute()d line reached the command as part of its last word).
TEST(ConsoleInput, ExecuteRejectsControlBytesLikeTypedInput) {
  Bare b;
  b.out.clear();
  b.c.Execute("VERSION\r");
  EXPECT_EQ(std::string(b.out.c_str()), "ERROR invalid character 0x0D in line, discarded\r\n");
  b.out.clear();
  b.c.Execute("VERSION\t");
  EXPECT_EQ(std::string(b.out.c_str()), kVersionLine);
}

TEST(ConsoleInput, StatusWithoutAppFailsCleanly) {
  Bare b;
  EXPECT_EQ(b.Feed("STATUS\r"), "ERROR no application\r\n");
}

TEST(ConsoleInput, EchoMode) {
  tn::app::FixedTextOut<256> out;
  Console c{out, tn::app::BuiltinCommands(), {}, true};
  const std::string in = "VX\bERSION\r";
  c.Feed(reinterpret_cast<const std::uint8_t*>(in.data()), in.size());
  EXPECT_EQ(std::string(out.c_str()), "VX\b \bERSION\r\n" + kVersionLine);
}

TEST(ConsoleParse, UintAndFloat) {
  std::uint32_t u = 7;
  EXPECT_TRUE(tn::app::ParseUint("0", 10, u));
  EXPECT_EQ(u, 0u);
  EXPECT_TRUE(tn::app::ParseUint("4294967295", UINT32_MAX, u));
  EXPECT_EQ(u, 4294967295u);
  u = 7;
  for (const char* bad : {"", "-1", "+1", "1.0", "12a", "4294967296", "11"}) {
    EXPECT_FALSE(tn::app::ParseUint(bad, bad[0] == '1' && bad[1] == '1' ? 10u : UINT32_MAX, u)) << bad;
  }
  EXPECT_EQ(u, 7u);
  float f = 0.0f;
  EXPECT_TRUE(tn::app::ParseFloat("-12.5", f));
  EXPECT_EQ(f, -12.5f);
  EXPECT_TRUE(tn::app::ParseFloat("+0.25", f));
  EXPECT_EQ(f, 0.25f);
  EXPECT_TRUE(tn::app::ParseFloat("1e-3", f));
  EXPECT_FLOAT_EQ(f, 0.001f);
  EXPECT_TRUE(tn::app::ParseFloat(".5", f));
  EXPECT_EQ(f, 0.5f);
  EXPECT_TRUE(tn::app::ParseFloat("101325", f));
  EXPECT_EQ(f, 101325.0f);
  f = 3.0f;
  for (const char* bad : {"", "-", ".", "1e", "1e+", "abc", "1.2.3", "nan", "inf", "1e39", "--1", "1 "}) {
    EXPECT_FALSE(tn::app::ParseFloat(bad, f)) << bad;
  }
  EXPECT_EQ(f, 3.0f);
  EXPECT_TRUE(tn::app::EqualsIgnoreCase("Status", "STATUS"));
  EXPECT_FALSE(tn::app::EqualsIgnoreCase("STATU", "STATUS"));
}

// The parser against the C library's strtof (an independent, correctly rounding reader): decimal words of up
// to 9 significant digits with exponents across the float range, fixed-point words like the console's
// arguments, and the underflow and large-exponent ends.
TEST(ConsoleParse, FloatAgreesWithStrtof) {
  std::mt19937 rng(25);
  std::uniform_int_distribution<int> digit(0, 9), ndigits(1, 9), point(0, 9), exp10(-44, 38);
  int compared = 0;
  for (int k = 0; k < 20000; ++k) {
    std::string w = (k % 3 == 0) ? "-" : "";
    const int n = ndigits(rng), dot = point(rng);
    for (int i = 0; i < n; ++i) {
      if (i == dot) w += '.';
      w += static_cast<char>('0' + digit(rng));
    }
    if (k % 2 == 0) w += "e" + std::to_string(exp10(rng));
    const float ref = std::strtof(w.c_str(), nullptr);
    float f = 0.0f;
    if (!std::isfinite(ref)) {
      EXPECT_FALSE(tn::app::ParseFloat(w.c_str(), f)) << w;
      continue;
    }
    ASSERT_TRUE(tn::app::ParseFloat(w.c_str(), f)) << w;
    EXPECT_EQ(f, ref) << w;
    ++compared;
  }
  EXPECT_GT(compared, 19000);
  for (const char* w :
       {"1e-60", "1e-9999", "123456789e-50", "0.000001e-40", "0e999", "3.4028234e38", "1.17549435e-38",
        "12345678901234567890", "0.1", "9.80665", "-273.15", "1e22", "1e23"}) {
    float f = 0.0f;
    ASSERT_TRUE(tn::app::ParseFloat(w, f)) << w;
    EXPECT_EQ(f, std::strtof(w, nullptr)) << w;
  }
}

}  // namespace
