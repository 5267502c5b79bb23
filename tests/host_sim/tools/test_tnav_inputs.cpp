// Bounded inputs of tnav ins, tnav calibrate and tnav plot (README "Host tools: inputs and limits"): one line
// reader with a 64 KiB line limit (a 2 GB file of one line stops at once, in bounded memory), devices, /proc
// files and directories refused with their cause, FIFOs read, implausible times and readings refused with the
// line named, temporary outputs removed when a signal ends the run, the one decimal number rule for options,
// and a strict JSON --config. Every tool is run as a child process whose memory and run time are bounded
// here.
#include <dirent.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/host_sim/tool_run.hpp"

namespace {

using tn::test::TempPath;

const std::string kTnav = std::string(TETRANAV_BIN_DIR) + "/tnav";

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
}

// 200 IMU rows at 200 Hz, at rest and level (FRD: specific force -g on z, increments over 5 ms).
std::string StillImu(int rows = 200) {
  std::string s;
  char b[96];
  for (int k = 1; k <= rows; ++k) {
    std::snprintf(b, sizeof b, "%.3f 0 0 0 0 0 -0.04903325\n", 0.005 * k);
    s += b;
  }
  return s;
}

const std::string& StillImuFile() {
  static const std::string path = [] {
    const std::string p = TempPath("still_imu.txt");
    WriteFile(p, StillImu());
    return p;
  }();
  return path;
}

struct Child {
  int exit_code = -1;  // -1: killed (by the test's limits or a signal)
  int signal = 0;      // the signal that ended it, if any
  bool over_memory = false, over_time = false;
  long peak_rss_kb = 0;  // the child's own peak (getrusage of the waited child)
  std::string err;
};

// The child's resident set (kB) from /proc/PID/status, 0 if unknown.
long RssKb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::atol(line.c_str() + 6);
  }
  return 0;
}

// Runs tnav with `args` in a forked child (stdout to /dev/null, stderr captured). The child is killed when
// its resident set passes `max_rss_kb` or it runs longer than `max_s`: the old readers grew to gigabytes and
// spun forever, and a test must not take the machine with them.
Child RunTnav(const std::vector<std::string>& args, long max_rss_kb = 200 * 1024, double max_s = 20.0) {
  static int call = 0;
  const std::string err_path = TempPath("inputs_stderr_" + std::to_string(++call) + ".txt");
  std::vector<std::string> argv_s = {kTnav};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_s) argv.push_back(&a[0]);
  argv.push_back(nullptr);
  Child r;
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int e = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    const int n = ::open("/dev/null", O_WRONLY);
    if (e >= 0) ::dup2(e, 2);
    if (n >= 0) ::dup2(n, 1);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  if (pid < 0) {
    ADD_FAILURE() << "fork failed";
    return r;
  }
  const auto t0 = std::chrono::steady_clock::now();
  int status = 0;
  struct rusage ru {};
  for (;;) {
    const pid_t w = ::wait4(pid, &status, WNOHANG, &ru);
    if (w == pid) break;
    if (RssKb(pid) > max_rss_kb) {
      r.over_memory = true;
      ::kill(pid, SIGKILL);
    } else if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > max_s) {
      r.over_time = true;
      ::kill(pid, SIGKILL);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  r.peak_rss_kb = ru.ru_maxrss;
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  r.err = tn::test::ReadWholeFile(err_path);
  std::remove(err_path.c_str());
  return r;
}

bool Has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// A sparse file of `bytes` zero bytes: one line without a newline, the whole file long.
std::string SparseFile(const std::string& name, off_t bytes) {
  const std::string path = TempPath(name);
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  EXPECT_GE(fd, 0);
  EXPECT_EQ(::ftruncate(fd, bytes), 0);
  ::close(fd);
  return path;
}

// ------------------------------------------------------------------------------------------------ bounded
// lines GIVEN a 2 GB sparse file (one line of NUL bytes) WHEN each tool reads it THEN it stops at the 64 KiB
// line limit with exit 1, naming the line, and its peak memory stays far below the file (the old readers
// reached 1 GB in 5 s).
TEST(TnavInputs, TwoGigabyteLineIsRefusedInBoundedMemory) {
  const std::string big = SparseFile("giant_line.csv", off_t{2} << 30);
  const std::string out = TempPath("giant.nav");
  const std::vector<std::vector<std::string>> runs = {
      {"ins", "--imu", big, "--out", out},
      {"ins", "--imu", StillImuFile(), "--gnss", big, "--out", out},
      {"ins", "score", big, big},
      {"calibrate", "accel", "--input", big},
      {"plot", "calibration", big, "--out", TempPath("giant.png")},
      {"plot", "ins", big, big, "--out", TempPath("giant_ins.png")},
  };
  for (const auto& args : runs) {
    const Child r = RunTnav(args);
    const std::string what = args[0] + " " + args[1];
    EXPECT_FALSE(r.over_memory) << what;
    EXPECT_FALSE(r.over_time) << what;
    EXPECT_EQ(r.exit_code, 1) << what << ": " << r.err;
    EXPECT_TRUE(Has(r.err, "line 1: longer than 65536 bytes")) << what << ": " << r.err;
    EXPECT_LT(r.peak_rss_kb, 200 * 1024) << what;
  }
}

// ------------------------------------------------------------------------------------------------ what a
// file is
TEST(TnavInputs, DevicesProcFilesAndDirectoriesAreRefusedWithTheirCause) {
  const std::string out = TempPath("kind.nav");
  const std::string dir = TempPath("a_dir");
  ::mkdir(dir.c_str(), 0755);
  struct Case {
    std::vector<std::string> args;
    const char* expect;
  };
  const Case cases[] = {
      {{"ins", "--imu", "/dev/zero", "--out", out}, "'/dev/zero' is a device or socket, not a file"},
      {{"ins", "--imu", "/proc/self/status", "--out", out}, "'/proc/self/status' is a /proc or /sys file"},
      {{"ins", "--imu", dir, "--out", out}, "is a directory, not a file"},
      {{"ins", "--imu", StillImuFile(), "--gnss", "/dev/zero", "--out", out}, "is a device or socket"},
      {{"calibrate", "accel", "--input", "/dev/zero"}, "'/dev/zero' is a device or socket, not a file"},
      {{"calibrate", "accel", "--input", "/proc/self/status"}, "is a /proc or /sys file"},
      {{"plot", "calibration", "/dev/zero", "--out", TempPath("z.png")}, "is a device or socket, not a file"},
  };
  for (const Case& c : cases) {
    const Child r = RunTnav(c.args);
    const std::string what = c.args[0] + " " + c.args[2];
    EXPECT_FALSE(r.over_memory || r.over_time) << what;
    EXPECT_EQ(r.exit_code, 1) << what << ": " << r.err;
    EXPECT_TRUE(Has(r.err, c.expect)) << what << ": " << r.err;
    EXPECT_FALSE(Has(r.err, "no IMU samples")) << what << ": " << r.err;
  }
}

// A missing input is unreadable input (exit 1) with the system's reason, not a bad argument (exit 2).
TEST(TnavInputs, MissingInputExitsOneWithTheReason) {
  const std::string missing = TempPath("no_such_file.txt"), out = TempPath("missing.nav");
  const std::vector<std::vector<std::string>> runs = {
      {"ins", "--imu", missing, "--out", out},
      {"ins", "--imu", StillImuFile(), "--gnss", missing, "--out", out},
      {"ins", "--imu", StillImuFile(), "--config", missing, "--out", out},
      {"ins", "score", missing, StillImuFile()},
  };
  for (const auto& args : runs) {
    const Child r = RunTnav(args);
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_TRUE(Has(r.err, "cannot open '" + missing + "': No such file or directory")) << r.err;
  }
}

// A FIFO (a shell's process substitution) is read like a file: the old reader sought in it, failed and said
// "no IMU samples in the selected time range".
TEST(TnavInputs, FifoIsRead) {
  const std::string fifo = TempPath("imu.fifo"), out = TempPath("fifo.nav");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // O_RDWR: the open does not wait for a reader, and the FIFO stays open for the child's open (O_CLOEXEC: the
  // child must not hold a write end itself, or it would never see the end of the input).
  const int fd = ::open(fifo.c_str(), O_RDWR | O_CLOEXEC);
  ASSERT_GE(fd, 0);
  std::thread writer([&] {
    const std::string rows = StillImu();
    std::size_t done = 0;
    while (done < rows.size()) {
      const ssize_t n = ::write(fd, rows.data() + done, rows.size() - done);
      if (n <= 0) break;
      done += static_cast<std::size_t>(n);
    }
  });
  // The end of input is the last writer's close: hand the FIFO to the child with the rows, then close ours.
  // The child must have opened the FIFO by then (else its open waits for a writer that never comes): 3 s
  // leaves room for a slow start on a loaded machine (300 ms did not, under a parallel build).
  std::thread closer([&] {
    writer.join();
    std::this_thread::sleep_for(std::chrono::milliseconds(3000));
    ::close(fd);
  });
  const Child r = RunTnav({"ins", "--imu", fifo, "--out", out});
  closer.join();
  EXPECT_FALSE(r.over_time);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::ifstream nav(out);
  std::string line;
  long rows = 0;
  while (std::getline(nav, line)) rows += line.empty() || line[0] == '#' ? 0 : 1;
  EXPECT_EQ(rows, 200);
}

// ------------------------------------------------------------------------------------------------ times
// 100 IMU rows from t0_s on, at rest.
std::string AfterJump(double t0_s) {
  std::string s;
  char b[96];
  for (int k = 0; k < 100; ++k) {
    std::snprintf(b, sizeof b, "%.3f 0 0 0 0 0 -0.04903325\n", t0_s + 0.005 * k);
    s += b;
  }
  return s;
}

// An IMU row at t = 2e13 s made the filter bridge a gap of 2e13 s in 0.5 s steps (forever). Refused in the
// reader, naming the line: a time beyond 1e10 s, or a step of more than an hour between two samples.
// GIVEN a filter started from a known state (--init-*: it runs from the first sample) and rows after the far
// one (the delayed filter steps a sample once later ones arrive).
TEST(TnavInputs, ImplausibleImuTimesAreRefusedNamingTheLine) {
  const std::string far = TempPath("imu_far.txt"), jump = TempPath("imu_jump.txt"), out = TempPath("far.nav");
  WriteFile(far, StillImu() + AfterJump(2e13));
  WriteFile(jump, StillImu() + AfterJump(1e6));
  const std::vector<std::string> init = {"--init-lla-deg-m", "30,114,20", "--init-vel-ned-mps", "0,0,0",
                                         "--init-att-deg",   "0,0,0"};
  std::vector<std::string> args = {"ins", "--imu", far, "--out", out};
  args.insert(args.end(), init.begin(), init.end());
  const Child a = RunTnav(args);
  EXPECT_FALSE(a.over_time);
  EXPECT_EQ(a.exit_code, 1) << a.err;
  EXPECT_TRUE(Has(a.err, far + ":201: time 2e+13 s is implausible")) << a.err;
  args[2] = jump;
  const Child b = RunTnav(args);
  EXPECT_FALSE(b.over_time);
  EXPECT_EQ(b.exit_code, 1) << b.err;
  EXPECT_TRUE(Has(b.err, jump + ":201: IMU time step of 999999 s")) << b.err;
  EXPECT_TRUE(Has(b.err, "is implausible (more than 3600 s)")) << b.err;
}

// ------------------------------------------------------------------------------------------------ signals
bool HasTempOutput(const std::string& dir, const std::string& prefix) {
  DIR* d = ::opendir(dir.c_str());
  if (d == nullptr) return false;
  bool found = false;
  while (const dirent* e = ::readdir(d)) found = found || std::string(e->d_name).rfind(prefix, 0) == 0;
  ::closedir(d);
  return found;
}

// GIVEN tnav ins writing its outputs (waiting on a FIFO for more IMU rows) WHEN SIGTERM, SIGINT or SIGHUP
// ends it THEN it dies of that signal and no OUT.nav.tmp.* file is left (they were left before).
TEST(TnavInputs, SignalRemovesTemporaryOutputs) {
  for (const int sig : {SIGTERM, SIGINT, SIGHUP}) {
    const std::string dir = TempPath("sig_" + std::to_string(sig));
    ::mkdir(dir.c_str(), 0755);
    const std::string fifo = dir + "/imu.fifo", out = dir + "/o.nav";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    const int fd = ::open(fifo.c_str(), O_RDWR | O_CLOEXEC);
    ASSERT_GE(fd, 0);
    const std::string rows = StillImu(20);
    ASSERT_EQ(::write(fd, rows.data(), rows.size()), static_cast<ssize_t>(rows.size()));
    const pid_t pid = ::fork();
    if (pid == 0) {
      const int n = ::open("/dev/null", O_WRONLY);
      ::dup2(n, 1);
      ::dup2(n, 2);
      ::execl(kTnav.c_str(), kTnav.c_str(), "ins", "--imu", fifo.c_str(), "--out", out.c_str(), nullptr);
      ::_exit(127);
    }
    ASSERT_GT(pid, 0);
    bool appeared = false;
    for (int k = 0; k < 1000 && !appeared; ++k) {  // at most 5 s
      appeared = HasTempOutput(dir, "o.nav.tmp.") && HasTempOutput(dir, "o.nav.std.tmp.") &&
                 HasTempOutput(dir, "o.nav.err.tmp.");
      if (!appeared) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    EXPECT_TRUE(appeared) << "signal " << sig;
    ::kill(pid, sig);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ::close(fd);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << "signal " << sig << " status " << status;
    EXPECT_FALSE(HasTempOutput(dir, "o.nav.tmp.")) << "signal " << sig;
    EXPECT_FALSE(HasTempOutput(dir, "o.nav")) << "no partial solution either, signal " << sig;
  }
}

// ------------------------------------------------------------------------------------------------ numbers
// README: a number is decimal ("0x1p1" is not 2). Refused as a bad argument, naming the option.
TEST(TnavInputs, HexNumbersAreRefused) {
  const std::string out = TempPath("hex.nav");
  struct Case {
    std::vector<std::string> args;
    const char* option;
  };
  const Case cases[] = {
      {{"ins", "--imu", StillImuFile(), "--out", out, "--start-s", "0x1p1"}, "--start-s"},
      {{"ins", "--imu", StillImuFile(), "--out", out, "--end-s", "0x10"}, "--end-s"},
      {{"ins", "--imu", StillImuFile(), "--out", out, "--imu-rate-hz", "0xc8"}, "--imu-rate-hz"},
      {{"ins", "--imu", StillImuFile(), "--out", out, "--arw-deg-rt-h", "0x2"}, "--arw-deg-rt-h"},
      {{"ins", "--imu", StillImuFile(), "--out", out, "--lever-arm-m", "0,0,0x1"}, "--lever-arm-m"},
      {{"ins", "score", StillImuFile(), StillImuFile(), "--skip-s", "0x1"}, "--skip-s"},
      {{"faults", TempPath("in.tnr"), TempPath("out.tnr"), "--gps-outage", "0x1p1,1"}, "--gps-outage"},
      {{"faults", TempPath("in.tnr"), TempPath("out.tnr"), "--gps-jump", "1,2,0x10"}, "--gps-jump"},
  };
  for (const Case& c : cases) {
    const Child r = RunTnav(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.option << ": " << r.err;
    EXPECT_TRUE(Has(r.err, c.option)) << r.err;
  }
}

// ------------------------------------------------------------------------------------------------ --config
// Strict JSON with typed keys: each case ran before (exit 0), taking the last duplicate, ignoring what
// followed the object or the wrong type.
TEST(TnavInputs, ConfigIsStrictJsonWithTypedKeys) {
  struct Case {
    const char* name;
    const char* json;
    const char* expect;  // after "PATH:LINE: "
  };
  const Case cases[] = {
      {"duplicate", "{\"arw_deg_rt_h\": 2,\n \"arw_deg_rt_h\": 3}", ":2: duplicate key 'arw_deg_rt_h'"},
      {"duplicate spelled twice", "{\"no_still\": true, \"no-still\": false}",
       ":1: duplicate key 'no-still' (also given as 'no_still')"},
      {"trailing garbage", "{\"nhc\": true} trailing", ":1: unexpected content after the JSON object"},
      {"second object", "{\"nhc\": true}\n{\"nhc\": false}", ":2: unexpected content after the JSON object"},
      {"switch as a number", "{\"smooth\": 1}", ":1: 'smooth' takes true or false, not a number"},
      {"number as a string", "{\"arw_deg_rt_h\": \"2\"}",
       ":1: 'arw_deg_rt_h' takes a number or an array of 3 numbers, not a string"},
      {"array of one", "{\"arw_deg_rt_h\": [2]}",
       ":1: 'arw_deg_rt_h' takes a number or an array of 3 numbers, not an array of 1"},
      {"vector as a number", "{\"lever_arm_m\": 1}",
       ":1: 'lever_arm_m' takes an array of 3 numbers, not a number"},
      {"hex number", "{\"start_s\": 0x10}", ":1: 'start_s': not a JSON number"},
      {"leading plus", "{\"start_s\": +1}", ":1: 'start_s' takes a number, not a JSON value"},
      {"file as a number", "{\"gnss\": 5}", ":1: 'gnss' takes a string, not a number"},
      {"null", "{\"end_s\": null}", ":1: 'end_s' takes a number, not null"},
      {"nested object", "{\"end_s\": {\"a\": 1}}", ":1: 'end_s' takes a number, not an object"},
      {"unknown key", "{\"arw\": 2}", ":1: unknown config key 'arw'"},
      {"unterminated", "{\"nhc\": true", ":1: expected ',' or '}' after the value of 'nhc'"},
  };
  const std::string out = TempPath("cfg.nav");
  for (const Case& c : cases) {
    const std::string cfg = TempPath("strict.json");
    WriteFile(cfg, c.json);
    const Child r = RunTnav({"ins", "--imu", StillImuFile(), "--out", out, "--config", cfg});
    EXPECT_EQ(r.exit_code, 1) << c.name << ": " << r.err;
    EXPECT_TRUE(Has(r.err, cfg + c.expect)) << c.name << ": " << r.err;
  }
  // A well-formed config still runs (escapes decoded, arrays of 3 for vectors, false switches off).
  const std::string cfg = TempPath("good.json");
  WriteFile(cfg,
            "{\"arw_deg_rt_h\": [0.3, 0.3, 0.3], \"lever_arm_m\": [0, 0, 0.1], \"nhc\": false,\n"
            " \"imu_frame\": \"fr\\u0064\", \"end_s\": 1E1}\n");
  const Child r = RunTnav({"ins", "--imu", StillImuFile(), "--out", out, "--config", cfg});
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

// ------------------------------------------------------------------------------------------------ calibrate
// One 1e308 reading used to leave only non-finite sums ("readings lie in one plane"): refused, naming the
// line.
TEST(TnavInputs, CalibrateRefusesAnImplausibleReadingNamingTheLine) {
  std::string csv = "x,y,z\n";
  const double g = 9.80665;
  const double dirs[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  char b[96];
  for (int rep = 0; rep < 4; ++rep) {
    for (const auto& d : dirs) {
      std::snprintf(b, sizeof b, "%.5f,%.5f,%.5f\n", g * d[0], g * d[1], g * d[2]);
      csv += b;
    }
  }
  csv += "1e308,0,0\n";  // line 26
  const std::string path = TempPath("huge_reading.csv");
  WriteFile(path, csv);
  const Child r = RunTnav({"calibrate", "accel", "--input", path});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_TRUE(Has(r.err, "line 26: column 'x' value 1e+308 is implausible")) << r.err;
  EXPECT_FALSE(Has(r.err, "one plane")) << r.err;
}

// A reference gravity of 1e-300 m/s^2 gave a denormal fit (or exit 1 with nothing said): a bad argument.
TEST(TnavInputs, CalibrateRefusesAnImplausibleGravity) {
  const std::string path = TempPath("g_session.csv");
  WriteFile(path, "x,y,z\n9.8,0,0\n-9.8,0,0\n0,9.8,0\n0,-9.8,0\n0,0,9.8\n0,0,-9.8\n");
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"calibrate", "accel", "--input", path, "--g-mps2", "1e-300"},
        std::vector<std::string>{"plot", "calibration", path, "--g-mps2", "1e-300"}}) {
    const Child r = RunTnav(args);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_TRUE(Has(r.err, "--g-mps2 must be in [1, 100] m/s^2")) << r.err;
  }
}

}  // namespace
