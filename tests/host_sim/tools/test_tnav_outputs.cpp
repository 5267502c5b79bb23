// Outputs never replace what is not theirs, an input is never an output, and telemetry write errors are seen
// (host_sim/host_io.hpp OutputFile and CheckOutputsAreNotInputs; README "Using the unit"). Every tool that
// writes a file is run against what may sit at its output name, all made by the test in its private
// directory: character devices made with mknod (the kernel's null and full devices, major 1, minors 3 and 7
// in Documentation/admin-guide/devices.txt), a FIFO nobody reads, a symbolic link to a precious file, a
// planted `OUT.part` link. What must hold comes from the rule itself: the node is still the same node, the
// precious file is byte for byte as it was, the exit code is README's (1: a failed write, 2: bad arguments).
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "host_sim/host_io.hpp"
#include "tests/host_sim/tool_run.hpp"

namespace {

const std::string kTnav = std::string(TETRANAV_BIN_DIR) + "/tnav";
const std::string kSim = std::string(TETRANAV_BIN_DIR) + "/tetranav-sim";
const std::string kPrecious = "precious bytes, not the tool's\n";

std::string Tmp(const std::string& name) { return tn::test::TempPath(name); }

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
}

bool IsCharDevice(const std::string& path, unsigned minor_no) {
  struct stat st {};
  return ::lstat(path.c_str(), &st) == 0 && S_ISCHR(st.st_mode) && major(st.st_rdev) == 1 &&
         minor(st.st_rdev) == minor_no;
}
bool IsFifo(const std::string& path) {
  struct stat st {};
  return ::lstat(path.c_str(), &st) == 0 && S_ISFIFO(st.st_mode);
}
bool IsRegular(const std::string& path) {
  struct stat st {};
  return ::lstat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}
std::string LinkTarget(const std::string& path) {
  char buf[4096];
  const ssize_t n = ::readlink(path.c_str(), buf, sizeof buf);
  return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
}
// Names in the scratch directory that start with `prefix` (leftover temporaries).
int CountStartingWith(const std::string& dir, const std::string& prefix) {
  const tn::test::ToolResult r = tn::test::RunShell("ls -a '" + dir + "'");
  int n = 0;
  std::size_t at = 0;
  while (at < r.out.size()) {
    const std::size_t nl = r.out.find('\n', at);
    const std::string name = r.out.substr(at, nl == std::string::npos ? std::string::npos : nl - at);
    if (name.rfind(prefix, 0) == 0) ++n;
    at = nl == std::string::npos ? r.out.size() : nl + 1;
  }
  return n;
}

// Small valid inputs for every tool, made once per process.
struct Inputs {
  std::string rec, imu, gnss, config, broad, decode, nav, empty;
  std::string nmea_on, nmea_status;  // console scripts: OUTPUT NMEA 10 (then STATUS)
};
const Inputs& In() {
  static const Inputs in = [] {
    Inputs i;
    ::umask(022);  // new outputs: 0644 (the tools' children inherit it)
    i.rec = Tmp("in_rec.tnr");
    EXPECT_EQ(tn::test::RunCommand(kTnav + " log synth " + i.rec + " --duration-s 6").exit_code, 0);
    // 2 s at rest at 200 Hz: dv_z = -g dt (FRD, docs/conventions.md), GNSS at 1 Hz.
    std::string imu, gnss, broad, decode;
    for (int k = 1; k <= 400; ++k) imu += std::to_string(k * 0.005) + " 0 0 0 0 0 -0.04903325\n";
    for (int k = 0; k < 3; ++k) gnss += std::to_string(k) + " 52 13 100 1 1 1\n";
    broad =
        "t_s,gyr_x_radps,gyr_y_radps,gyr_z_radps,acc_x_mps2,acc_y_mps2,acc_z_mps2,mag_x_ut,mag_y_ut,mag_z_"
        "ut\n";
    for (int k = 0; k < 200; ++k) broad += std::to_string(k * 0.005) + ",0.001,0,0,0.05,0.02,9.81,16,0,-42\n";
    decode = "t_s";
    for (int s = 1; s <= 4; ++s) {
      for (const char* ax : {"x", "y", "z"}) decode += ",a" + std::to_string(s) + ax + "_mps2";
    }
    decode += "\n";
    for (int k = 0; k < 3; ++k)
      decode += std::to_string(0.005 * k) + ",0,0,-9.80665,0,0,-9.80665,0,0,-9.80665,0,0,-9.80665\n";
    i.imu = Tmp("in_imu.txt");
    i.gnss = Tmp("in_gnss.txt");
    i.config = Tmp("in_config.json");
    i.broad = Tmp("in_broad.csv");
    i.decode = Tmp("in_decode.csv");
    i.nav = Tmp("in_sol.nav");
    i.empty = Tmp("in_empty.txt");
    WriteFile(i.imu, imu);
    WriteFile(i.gnss, gnss);
    WriteFile(i.config, "{\"imu-rate-hz\": 200}\n");
    WriteFile(i.broad, broad);
    WriteFile(i.decode, decode);
    WriteFile(i.empty, "");
    i.nmea_on = Tmp("in_nmea_on.txt");
    i.nmea_status = Tmp("in_nmea_status.txt");
    WriteFile(i.nmea_on, "OUTPUT NMEA 10\n");
    WriteFile(i.nmea_status, "OUTPUT NMEA 10\nSTATUS\n");
    EXPECT_EQ(
        tn::test::RunCommand(kTnav + " ins --imu " + i.imu + " --gnss " + i.gnss + " --out " + i.nav +
                             " --init-lla-deg-m 52,13,100 --init-vel-ned-mps 0,0,0 --init-att-deg 0,0,0")
            .exit_code,
        0);
    return i;
  }();
  return in;
}

const std::string kInit = " --init-lla-deg-m 52,13,100 --init-vel-ned-mps 0,0,0 --init-att-deg 0,0,0";

// Every tool with an output file: its command line writing to OUT (stdin redirected from a file, so `timeout`
// bounds the tool itself), and the name suffix the tool needs.
struct Tool {
  const char* name;
  const char* suffix;
  std::function<std::string(const std::string& out)> cmd;
};
const std::vector<Tool>& Tools() {
  static const std::vector<Tool> tools = {
      {"faults", ".tnr", [](const std::string& o) { return kTnav + " faults " + In().rec + " " + o; }},
      {"ins", ".nav",
       [](const std::string& o) {
         return kTnav + " ins --imu " + In().imu + " --gnss " + In().gnss + kInit + " --out " + o;
       }},
      {"ins broad", ".nav",
       [](const std::string& o) {
         return kTnav + " ins --imu " + In().broad + " --imu-format broad --out " + o;
       }},
      {"decode", ".csv",
       [](const std::string& o) { return kTnav + " decode --input " + In().decode + " --output " + o; }},
      {"log convert", ".csv",
       [](const std::string& o) { return kTnav + " log convert " + In().rec + " " + o; }},
      {"log synth", ".tnr",
       [](const std::string& o) { return kTnav + " log synth " + o + " --duration-s 1"; }},
      {"log synth --truth", ".csv",
       [](const std::string& o) {
         return kTnav + " log synth " + Tmp("synth_side.tnr") + " --duration-s 1 --truth " + o;
       }},
      {"plot", ".png", [](const std::string& o) { return kTnav + " plot ins " + In().nav + " --out " + o; }},
      {"sim --out", ".csv",
       [](const std::string& o) {
         return kSim + " --replay " + In().rec + " --out " + o + " < " + In().empty;
       }},
      {"sim --telemetry", ".nmea",
       [](const std::string& o) {
         return kSim + " --replay " + In().rec + " --telemetry " + o + " < " + In().nmea_on;
       }},
  };
  return tools;
}

// A directory per tool and case, so the names do not meet.
std::string Dir(const Tool& t, const char* what) {
  std::string d = Tmp(std::string(what) + "_");
  for (const char* c = t.name; *c; ++c) d += (*c == ' ' || *c == '-') ? '_' : *c;
  ::mkdir(d.c_str(), 0755);
  return d + "/";
}

tn::test::ToolResult RunTool(const std::string& cmd, int timeout_s = 60) {
  return tn::test::RunCommand("timeout " + std::to_string(timeout_s) + " " + cmd);
}

// The contract for an output that cannot be written: exit 1, one error line naming the tool.
void ExpectWriteError(const tn::test::ToolResult& r, const Tool& t, const std::string& why) {
  EXPECT_EQ(r.exit_code, 1) << t.name << " (" << why << "): " << r.err;
  std::string last = r.err;
  if (!last.empty() && last.back() == '\n') last.pop_back();
  last = last.substr(last.find_last_of('\n') == std::string::npos ? 0 : last.find_last_of('\n') + 1);
  EXPECT_NE(last.find(": error: "), std::string::npos) << t.name << " (" << why << "): " << r.err;
}

bool MakeNode(const std::string& path, unsigned minor_no) {
  return ::mknod(path.c_str(), S_IFCHR | 0666, makedev(1, minor_no)) == 0;
}

TEST(ToolOutputs, ACharacterDeviceIsWrittenThroughNeverReplaced) {
  for (const Tool& t : Tools()) {
    const std::string node = Dir(t, "null") + "null" + t.suffix;
    if (!MakeNode(node, 3)) GTEST_SKIP() << "mknod not permitted here (needs root or CAP_MKNOD)";
    const tn::test::ToolResult r = RunTool(t.cmd(node));
    EXPECT_EQ(r.exit_code, 0) << t.name << ": " << r.err;
    EXPECT_TRUE(IsCharDevice(node, 3)) << t.name << " replaced the null device node " << node;
  }
}

TEST(ToolOutputs, AFullDeviceIsAFailedWrite) {
  for (const Tool& t : Tools()) {
    const std::string node = Dir(t, "full") + "full" + t.suffix;
    if (!MakeNode(node, 7)) GTEST_SKIP() << "mknod not permitted here (needs root or CAP_MKNOD)";
    const tn::test::ToolResult r = RunTool(t.cmd(node));
    ExpectWriteError(r, t, "full device");
    EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << t.name << ": " << r.err;
    EXPECT_TRUE(IsCharDevice(node, 7)) << t.name << " replaced the full device node " << node;
  }
}

TEST(ToolOutputs, AFifoNobodyReadsIsRefusedAtOnce) {
  for (const Tool& t : Tools()) {
    const std::string fifo = Dir(t, "fifo") + "fifo" + t.suffix;
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
    const tn::test::ToolResult r = RunTool(t.cmd(fifo), 10);  // the old tools blocked here for ever
    ExpectWriteError(r, t, "FIFO");
    EXPECT_NE(r.err.find("nobody reads"), std::string::npos) << t.name << ": " << r.err;
    EXPECT_TRUE(IsFifo(fifo)) << t.name << " replaced the FIFO " << fifo;
  }
}

TEST(ToolOutputs, ASymlinkAtTheNameIsNeitherFollowedNorReplaced) {
  for (const Tool& t : Tools()) {
    const std::string dir = Dir(t, "link"), precious = dir + "precious", link = dir + "link" + t.suffix;
    WriteFile(precious, kPrecious);
    ASSERT_EQ(::symlink(precious.c_str(), link.c_str()), 0);
    const tn::test::ToolResult r = RunTool(t.cmd(link));
    ExpectWriteError(r, t, "symlink");
    EXPECT_NE(r.err.find("symbolic link"), std::string::npos) << t.name << ": " << r.err;
    EXPECT_EQ(tn::test::ReadWholeFile(precious), kPrecious) << t.name << " wrote through the link";
    EXPECT_EQ(LinkTarget(link), precious) << t.name << " replaced the link";
    EXPECT_EQ(CountStartingWith(dir, "link" + std::string(t.suffix) + ".tmp."), 0)
        << t.name << ": a temporary left";
  }
}

TEST(ToolOutputs, APlantedPartLinkIsNotFollowed) {
  for (const Tool& t : Tools()) {
    const std::string dir = Dir(t, "part"), precious = dir + "precious", out = dir + "o" + t.suffix;
    WriteFile(precious, kPrecious);
    ASSERT_EQ(::symlink(precious.c_str(), (out + ".part").c_str()), 0);
    const tn::test::ToolResult r = RunTool(t.cmd(out));
    EXPECT_EQ(r.exit_code, 0) << t.name << ": " << r.err;
    EXPECT_EQ(tn::test::ReadWholeFile(precious), kPrecious)
        << t.name << " followed the planted " << out << ".part";
    EXPECT_TRUE(IsRegular(out)) << t.name;
    EXPECT_EQ(LinkTarget(out + ".part"), precious) << t.name;
  }
}

TEST(ToolOutputs, AReplacedFileKeepsItsModeAndANewOneIs0644) {
  for (const Tool& t : Tools()) {
    const std::string dir = Dir(t, "mode"), kept = dir + "kept" + t.suffix, fresh = dir + "new" + t.suffix;
    WriteFile(kept, "old\n");
    ASSERT_EQ(::chmod(kept.c_str(), 0640), 0);
    EXPECT_EQ(RunTool(t.cmd(kept)).exit_code, 0) << t.name;
    EXPECT_EQ(RunTool(t.cmd(fresh)).exit_code, 0) << t.name;
    struct stat a {
    }, b{};
    ASSERT_EQ(::stat(kept.c_str(), &a), 0);
    ASSERT_EQ(::stat(fresh.c_str(), &b), 0);
    EXPECT_NE(tn::test::ReadWholeFile(kept), "old\n") << t.name << " did not write " << kept;
    EXPECT_EQ(a.st_mode & 07777, 0640u) << t.name;
    EXPECT_EQ(b.st_mode & 07777, 0644u) << t.name;
    EXPECT_EQ(CountStartingWith(dir, "kept" + std::string(t.suffix) + ".tmp."), 0)
        << t.name << ": a temporary left";
  }
}

// Input = output: refused before anything is opened (exit 2), the input byte for byte as it was. Paths that
// name the input another way (./x, a hard link, a symlink) are the same file.
TEST(ToolOutputs, AnInputIsNeverAnOutput) {
  const Inputs& in = In();
  const std::string rec = Tmp("same_rec.tnr"), settings = Tmp("same_settings.bin");
  ASSERT_EQ(RunTool(kSim + " --duration-s 1 --settings " + settings + " < " + in.empty).exit_code, 0);
  ASSERT_EQ(::link(in.rec.c_str(), rec.c_str()), 0);
  const std::string rec_alias_csv = Tmp("same_rec_alias.csv"), nav_png = Tmp("same_sol.png");
  ASSERT_EQ(::symlink(in.rec.c_str(), rec_alias_csv.c_str()), 0);
  WriteFile(nav_png, tn::test::ReadWholeFile(in.nav));
  struct Case {
    std::string cmd, input;
  };
  const std::vector<Case> cases = {
      {kSim + " --replay " + in.rec + " --telemetry " + in.rec, in.rec},
      {kSim + " --replay " + in.rec + " --out " + rec, in.rec},
      {kSim + " --replay " + in.rec + " --settings " + settings + " --out " + settings, settings},
      {kSim + " --replay " + in.rec + " --settings " + settings + " --telemetry " + settings, settings},
      {kTnav + " ins --imu " + in.imu + " --gnss " + in.gnss + kInit + " --out " + in.imu, in.imu},
      {kTnav + " ins --imu " + in.imu + " --gnss " + in.gnss + kInit + " --out " + in.gnss, in.gnss},
      {kTnav + " ins --imu " + in.imu + " --gnss " + in.gnss + " --config " + in.config + kInit + " --out " +
           in.config,
       in.config},
      {kTnav + " ins --imu " + in.broad + " --imu-format broad --out " + in.broad, in.broad},
      {kTnav + " decode --input " + in.decode + " --output " + in.decode, in.decode},
      {kTnav + " faults " + in.rec + " " + rec, in.rec},
      {kTnav + " log convert " + in.rec + " " + rec_alias_csv, in.rec},
      {kTnav + " plot ins " + nav_png + " --out " + nav_png, nav_png},
  };
  std::map<std::string, std::string>
      pristine;  // each case starts from the input as made (in place: links stay)
  for (const Case& c : cases) pristine.emplace(c.input, tn::test::ReadWholeFile(c.input));
  for (const Case& c : cases) {
    const std::string& before = pristine.at(c.input);
    ASSERT_FALSE(before.empty()) << c.input;
    WriteFile(c.input, before);
    const tn::test::ToolResult r = RunTool(c.cmd + " < " + in.empty);
    EXPECT_EQ(r.exit_code, 2) << c.cmd << ": " << r.err;
    EXPECT_NE(r.err.find("is an input and cannot be an output"), std::string::npos) << c.cmd << ": " << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << c.cmd << ": " << r.err;
    EXPECT_TRUE(tn::test::ReadWholeFile(c.input) == before) << c.cmd << " changed its input " << c.input;
  }
  EXPECT_EQ(LinkTarget(rec_alias_csv), in.rec);
}

TEST(ToolOutputs, TwoOutputsNamingOneFileAreRefused) {
  const std::string s = Tmp("two_outputs.tnr");
  tn::test::ToolResult r = RunTool(kTnav + " log synth " + s + " --duration-s 1 --truth " + s);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("is named as two outputs"), std::string::npos) << r.err;
  EXPECT_FALSE(IsRegular(s)) << "nothing is written when the arguments are refused";
  // The same directory and name written two ways is one file.
  const std::string rel = "cd '" + tn::test::ProcessTempDir() + "' && ";
  r = RunTool("sh -c \"" + rel + kTnav + " plot ins " + In().nav +
              " --out two_outputs.png --out ./two_outputs.png\"");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("is named as two outputs"), std::string::npos) << r.err;
}

// Telemetry to a full device: the failed writes are refused bytes (the queue fills and STATUS counts the
// drops), and the run ends with exit 1 and one error line at the end. OUTPUT NMEA 10 queues about 1.5 kB per
// simulated second: the 2048-byte queue (firmware/app/telemetry/output.hpp kQueueBytes) is full before STATUS
// at t = 4 s.
TEST(ToolOutputs, TelemetryWriteFailuresAreSeen) {
  std::vector<std::string> targets = {"/dev/full"};
  const std::string node = Tmp("telemetry_full.nmea");
  if (MakeNode(node, 7)) targets.push_back(node);
  for (const std::string& target : targets) {
    const tn::test::ToolResult r = RunTool(kSim + " --replay " + In().rec + " --line-gap-s 2 --telemetry " +
                                           target + " < " + In().nmea_status);
    EXPECT_EQ(r.exit_code, 1) << target << ": " << r.err;
    EXPECT_EQ(r.err,
              "tetranav-sim: error: cannot write telemetry to '" + target + "': No space left on device\n");
    const std::size_t at = r.out.find("\ntelemetry NMEA 10 Hz");
    ASSERT_NE(at, std::string::npos) << r.out;
    const std::string line = r.out.substr(at + 1, r.out.find('\n', at + 1) - at - 1);
    EXPECT_NE(line.find("sent_bytes 0 "), std::string::npos) << line;
    const std::size_t d = line.find("dropped_bytes ");
    ASSERT_NE(d, std::string::npos) << line;
    EXPECT_GT(std::stol(line.substr(d + 14)), 0) << line;
  }
  EXPECT_TRUE(targets.size() == 1 || IsCharDevice(node, 7));
}

// The helper itself: what appears at the final name while the output is written is not replaced (the check
// right before the rename), and the temporary is removed.
TEST(ToolOutputs, CommitDoesNotReplaceWhatAppearedMeanwhile) {
  const std::string dir = Tmp("race/"), out = dir + "o.csv", precious = dir + "precious";
  ::mkdir(dir.c_str(), 0755);
  WriteFile(precious, kPrecious);
  tn::host::OutputFile f;
  std::string err;
  ASSERT_TRUE(f.Open(out, err)) << err;
  std::fputs("row\n", f.get());
  EXPECT_EQ(CountStartingWith(dir, "o.csv.tmp."), 1) << "the temporary is beside the target";
  ASSERT_EQ(::symlink(precious.c_str(), out.c_str()), 0);
  EXPECT_FALSE(f.Commit(err));
  EXPECT_NE(err.find("not replaced"), std::string::npos) << err;
  EXPECT_EQ(LinkTarget(out), precious);
  EXPECT_EQ(tn::test::ReadWholeFile(precious), kPrecious);
  EXPECT_EQ(CountStartingWith(dir, "o.csv.tmp."), 0);
}

}  // namespace
