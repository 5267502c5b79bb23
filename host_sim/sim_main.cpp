// tetranav-sim: the firmware application (same task table, scheduler and console as the board) on the host,
// with a simulated clock in 1 ms ticks that runs as fast as the host allows.
//
// Console input is read from stdin one line at a time; before each line (and at the start) the simulation
// advances --line-gap-s simulated seconds, so a scripted session is deterministic:
//   printf 'VERSION\nSTATUS\n' | tetranav-sim --duration-s 5
// runs VERSION at t = 1 s, STATUS at t = 2 s, then simulates until t = 5 s and exits 0.
//
// With --replay FILE the navigation hooks (firmware/app/nav) run on a recorded sensor stream
// (host_sim/replay_feed.hpp) until the recording ends (or --duration-s); --out NAV.csv writes the navigation
// solution every --csv-period-s; at the end "where it was: ..." and the speed-up factor are printed.
//
// --telemetry FILE|PTY|udp:127.0.0.1:PORT is the board's telemetry UART (OUTPUT NMEA|MAVLINK,
// docs/telemetry.md, host_sim/telemetry_port.hpp); with PTY the slave's path is printed on stderr
// ("telemetry: pty /dev/pts/N").
// --speed X paces the simulation at X simulated seconds per wall second (for live clients such as gpsd).
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "firmware/app/app.hpp"
#include "firmware/app/nav/array_filter_memory.hpp"
#include "firmware/app/nav/nav_system.hpp"
#include "firmware/app/ram_storage.hpp"
#include "firmware/app/services.hpp"
#include "firmware/app/telemetry/output.hpp"
#include "host_sim/file_storage.hpp"
#include "host_sim/host_io.hpp"
#include "host_sim/recording_io.hpp"
#include "host_sim/replay_feed.hpp"
#include "host_sim/sim_platform.hpp"
#include "host_sim/telemetry_port.hpp"
#include "host_sim/tools/args.hpp"

namespace {

struct SimOptions {
  double duration_s = -1.0;  ///< < 0: until stdin ends
  double line_gap_s = 1.0;
  bool echo = false;
  std::string replay_path;  ///< --replay FILE
  std::string out_path;     ///< --out NAV.csv
  double csv_period_s = 0.1;
  std::string telemetry;          ///< --telemetry FILE|PTY|udp:127.0.0.1:PORT
  double telemetry_wait_s = 0.0;  ///< PTY: wall seconds to wait for a reader before starting
  double speed = 0.0;             ///< simulated seconds per wall second (0: as fast as possible)
  std::string settings_path;      ///< --settings FILE (empty: settings in RAM, lost at exit)
  bool csv_air = false;           ///< the CSV's wind columns: the AIR FUSION setting stored at the start
};

void Usage(std::FILE* f) {
  std::fprintf(
      f,
      "usage: tetranav-sim [--duration-s N] [--line-gap-s S] [--echo] [--replay FILE [--out NAV.csv]\n"
      "                    [--csv-period-s S]]\n"
      "  Runs the tetranav application on a simulated clock; console on stdin/stdout.\n"
      "  --duration-s N   stop after N simulated seconds (default: when stdin ends)\n"
      "  --line-gap-s S   simulated seconds before each input line (default 1)\n"
      "  --echo           echo console input\n"
      "  --replay FILE    run the navigation on a recorded sensor stream (tnav log synth makes one);\n"
      "                   ends with the recording unless --duration-s is given\n"
      "  --out NAV.csv    with --replay: write the navigation solution as CSV\n"
      "  --csv-period-s S with --out: simulated seconds between rows (default 0.1)\n"
      "  --telemetry T    the telemetry UART (OUTPUT NMEA|MAVLINK): a file, PTY (a new pseudo-terminal, "
      "path\n"
      "                   printed on stderr) or udp:127.0.0.1:PORT; 115200 baud line model\n"
      "  --telemetry-wait-s S  with PTY: wait up to S wall seconds for a reader to open it\n"
      "  --speed X        pace the run at X simulated seconds per wall second (default: flat out)\n"
      "  --settings FILE  keep the settings (calibration) in FILE, created when missing, so they survive\n"
      "                   between runs (default: in memory only)\n");
}

int Fail(const char* msg, const char* arg) {
  std::fprintf(stderr, "tetranav-sim: error: %s%s%s\n", msg, arg ? " " : "", arg ? arg : "");
  return 2;
}

bool OpenSettingsFile(const std::string& path, tn::drivers::NvStorage*& a, tn::drivers::NvStorage*& b) {
  static tn::host::SettingsFile file(path);
  if (!file.ok()) {
    std::fprintf(stderr, "tetranav-sim: error: --settings: %s\n", file.error().c_str());
    return false;
  }
  a = &file.slot_a;
  b = &file.slot_b;
  return true;
}

// The command line. Returns -1 to go on, else the exit code.
int ReadSimOptions(int argc, char** argv, SimOptions* opt) {
  std::vector<std::string> extra;
  bool settings_given = false;
  tn::host::tools::args::Parser args("tetranav-sim");
  args.Number("--duration-s", &opt->duration_s, 0.0, 1.0e7)
      .Number("--line-gap-s", &opt->line_gap_s, 0.0, 1.0e7)
      .Flag("--echo", &opt->echo)
      .Text("--replay", &opt->replay_path)
      .Text("--out", &opt->out_path)
      .Number("--csv-period-s", &opt->csv_period_s, 0.001, 1.0e7)
      .Text("--telemetry", &opt->telemetry)
      .Number("--telemetry-wait-s", &opt->telemetry_wait_s, 0.0, 600.0)
      .Number("--speed", &opt->speed, 0.0, 1.0e7, nullptr, true)
      .Text("--settings", &opt->settings_path, &settings_given)
      .Positional(&extra, 0);
  if (const int rc = args.Run(argc, argv, 1, Usage); rc >= 0) return rc;
  if (settings_given && opt->settings_path.empty()) return Fail("--settings needs a file", nullptr);
  // The settings file is read and written in place: an input no output may name, as is the recording.
  const bool telemetry_file =
      !opt->telemetry.empty() && opt->telemetry != "PTY" && opt->telemetry.rfind("udp:", 0) != 0;
  std::string err;
  if (!tn::host::CheckOutputsAreNotInputs({opt->replay_path, opt->settings_path},
                                          {opt->out_path, telemetry_file ? opt->telemetry : std::string()},
                                          err)) {
    return Fail(err.c_str(), nullptr);
  }
  return -1;
}

// --telemetry: the board's telemetry UART on a file, a pty or a UDP port. Returns -1 to go on, else the exit
// code.
int OpenTelemetry(const SimOptions& opt, tn::host::SimClock& clock, tn::app::App& app,
                  std::unique_ptr<tn::host::TelemetryPort>* port) {
  std::string err;
  *port = tn::host::TelemetryPort::Open(opt.telemetry, clock, tn::app::telemetry::kBaud, err);
  tn::host::TelemetryPort* telemetry = port->get();
  if (telemetry == nullptr) {  // a bad udp: address is a bad argument; a file or pty that cannot be made, a
                               // failed write
    std::fprintf(stderr, "tetranav-sim: error: --telemetry: %s\n", err.c_str());
    return opt.telemetry.rfind("udp:", 0) == 0 ? 2 : 1;
  }
  tn::app::telemetry::SetPort(app, telemetry);
  if (telemetry->kind() == tn::host::TelemetryPort::Kind::kPty) {
    std::fprintf(stderr, "telemetry: pty %s\n", telemetry->path().c_str());
    std::fflush(stderr);
    if (opt.telemetry_wait_s > 0.0 && !telemetry->WaitForReader(opt.telemetry_wait_s)) {
      std::fprintf(stderr, "telemetry: nobody opened %s, running anyway\n", telemetry->path().c_str());
    }
  }
  return -1;
}

// --replay: the recording loaded into `feed`, the navigation hooks installed on it (`*nav`) and, with --out,
// the CSV opened with its header. The run lasts as long as the recording unless --duration-s was given.
// Returns -1 to go on, else the exit code.
int StartReplay(SimOptions* opt, tn::app::App& app, tn::host::ReplayFeed& feed, tn::app::nav::NavSystem** nav,
                tn::host::OutputFile* csv_file) {
  std::string err;
  unsigned damaged = 0;
  if (!tn::host::LoadReplayFile(opt->replay_path, feed, err, damaged)) {
    std::fprintf(stderr, "tetranav-sim: error: cannot replay %s: %s\n", opt->replay_path.c_str(),
                 err.c_str());
    return 1;
  }
  if (damaged > 0) {
    std::fprintf(stderr, "tetranav-sim: warning: %s: skipped %u damaged frames\n", opt->replay_path.c_str(),
                 damaged);
  }
  static tn::app::nav::ArrayFilterMemory array_filter;
  static tn::app::nav::NavSystem system(feed, tn::app::nav::NavParams{}, &array_filter);
  *nav = &system;
  if (system.Install(app) != tn::app::Status::kOk) {
    std::fprintf(stderr, "tetranav-sim: error: cannot replay %s: sensor geometry rejected\n",
                 opt->replay_path.c_str());
    return 1;
  }
  if (opt->duration_s < 0.0) opt->duration_s = static_cast<double>(feed.EndUs()) * 1e-6;
  if (!opt->out_path.empty()) {
    std::string out_open_err;
    if (!csv_file->Open(opt->out_path, out_open_err)) {
      std::fprintf(stderr, "tetranav-sim: error: %s\n", out_open_err.c_str());
      return 1;
    }
    opt->csv_air = system.air_fusion().enabled;  // the stored AIR FUSION setting: the wind columns
    tn::host::WriteNavCsvHeader(csv_file->get(), opt->csv_air);
  }
  return -1;
}

// The simulated clock driven one SysTick at a time: the application polled between ticks, a navigation CSV
// row every csv_period_s (when one is open), paced to --speed.
class SimLoop {
 public:
  SimLoop(const SimOptions& opt, tn::host::SimClock& clock, tn::app::App& app, tn::app::nav::NavSystem* nav,
          std::FILE* csv)
      : opt_(opt),
        clock_(clock),
        app_(app),
        nav_(nav),
        csv_(csv),
        csv_period_us_(static_cast<std::uint64_t>(std::llround(opt.csv_period_s * 1e6))),
        end_us_(opt.duration_s < 0.0 ? UINT64_MAX
                                     : static_cast<std::uint64_t>(std::llround(opt.duration_s * 1e6))) {}

  std::uint64_t end_us() const { return end_us_; }
  std::uint64_t last_row_us() const { return last_row_us_; }
  std::chrono::steady_clock::time_point wall_start() const { return wall_start_; }

  void Poll() {
    while (app_.Poll()) {
    }
  }

  // Advances the simulation to `until_us` (capped at the end time) one tick at a time.
  void RunUntil(std::uint64_t until_us) {
    if (until_us > end_us_) until_us = end_us_;
    while (clock_.NowUs() < until_us) {
      Poll();
      if (csv_ != nullptr && clock_.NowUs() >= next_row_us_) {
        const std::uint64_t t = nav_->state().t_us;
        if (t != last_row_us_ || rows_ == 0) {
          tn::host::WriteNavCsvRow(csv_, static_cast<double>(t) * 1e-6, nav_->state(), opt_.csv_air);
        }
        last_row_us_ = t;
        ++rows_;
        next_row_us_ += csv_period_us_;
      }
      clock_.Advance(kTickUs);
      if (opt_.speed > 0.0 && clock_.NowUs() % 10000 == 0) {  // pace every 10 simulated ms
        std::this_thread::sleep_until(
            wall_start_ +
            std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                std::chrono::duration<double>(static_cast<double>(clock_.NowUs()) * 1e-6 / opt_.speed)));
      }
    }
    Poll();
  }

  // The console session: --line-gap-s before each stdin line, then to the end time; the input already
  // queued is consumed (at most 100 ms of simulated time).
  void RunSession(tn::host::StdioUart& uart) {
    const auto gap_us = static_cast<std::uint64_t>(std::llround(opt_.line_gap_s * 1e6));
    constexpr std::size_t kMaxInputChunk = 512;  // bytes fed per input line at most (longer lines continue)
    while (clock_.NowUs() < end_us_) {
      RunUntil(clock_.NowUs() + gap_us);
      if (clock_.NowUs() >= end_us_) break;
      if (uart.FeedLine(stdin, kMaxInputChunk) == 0) break;
    }
    if (opt_.duration_s >= 0.0) RunUntil(end_us_);
    const std::uint64_t drain_until = clock_.NowUs() + 100000;
    while (uart.Pending() > 0 && clock_.NowUs() < drain_until) {
      Poll();
      clock_.Advance(kTickUs);
    }
  }

 private:
  static constexpr std::uint64_t kTickUs = 1000;  // one SysTick
  const SimOptions& opt_;
  tn::host::SimClock& clock_;
  tn::app::App& app_;
  tn::app::nav::NavSystem* nav_;
  std::FILE* csv_;
  const std::chrono::steady_clock::time_point wall_start_ = std::chrono::steady_clock::now();
  const std::uint64_t csv_period_us_;
  const std::uint64_t end_us_;
  std::uint64_t next_row_us_ = 0, last_row_us_ = 0, rows_ = 0;
};

// After a replay: the CSV's last row and its commit, "where it was", the counts and the speed-up, the feed's
// error or dropped frames. Returns -1 to go on, else the exit code.
int FinishReplay(const SimLoop& loop, const tn::host::SimClock& clock, const tn::app::nav::NavSystem& nav,
                 const tn::host::ReplayFeed& feed, tn::host::OutputFile* csv_file, bool csv_air) {
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - loop.wall_start()).count();
  const double sim_s = static_cast<double>(clock.NowUs()) * 1e-6;
  const double nav_s = static_cast<double>(nav.state().t_us) * 1e-6;
  if (csv_file->get() != nullptr) {
    if (nav.state().t_us != loop.last_row_us())
      tn::host::WriteNavCsvRow(csv_file->get(), nav_s, nav.state(), csv_air);
    std::string err;
    if (!csv_file->Commit(err)) {
      std::fprintf(stderr, "tetranav-sim: error: %s\n", err.c_str());
      return 1;
    }
  }
  std::printf("%s\n", tn::host::WhereItWas(nav_s, nav.state()).c_str());
  std::printf("%s\n", tn::host::NavCounts(nav.state()).c_str());
  std::printf("replay: %.1f simulated s in %.3f wall s, speed-up %.0fx\n", sim_s, wall_s,
              wall_s > 0.0 ? sim_s / wall_s : 0.0);
  if (!feed.error().empty()) {
    std::fprintf(stderr, "tetranav-sim: error: %s\n", feed.error().c_str());
    return 1;
  }
  if (feed.dropped() > 0) {
    std::fprintf(stderr, "tetranav-sim: warning: %zu frames dropped (a stream read by no task)\n",
                 feed.dropped());
  }
  return -1;
}

}  // namespace

int main(int argc, char** argv) {
  SimOptions opt;
  if (const int rc = ReadSimOptions(argc, argv, &opt); rc >= 0) return rc;

  tn::host::SimClock clock;
  tn::host::HostCycleCounter cycles;
  tn::host::StdioUart uart(stdout);
  static tn::app::RamStorage<tn::host::kSettingsSlotBytes> ram_a;
  static tn::app::RamStorage<tn::host::kSettingsSlotBytes> ram_b;
  tn::drivers::NvStorage* slot_a = &ram_a;
  tn::drivers::NvStorage* slot_b = &ram_b;
  if (!opt.settings_path.empty() && !OpenSettingsFile(opt.settings_path, slot_a, slot_b)) return 1;
  static tn::app::OwnedServices services;  // the unit's services (static: 52 KB)
  tn::app::App app(tn::app::Platform{"host-sim", clock, cycles, uart, slot_a, slot_b, opt.echo},
                   services.services);

  if (!opt.out_path.empty() && opt.replay_path.empty()) return Fail("--out needs --replay", nullptr);
  std::unique_ptr<tn::host::TelemetryPort> telemetry;
  if (!opt.telemetry.empty()) {
    if (const int rc = OpenTelemetry(opt, clock, app, &telemetry); rc >= 0) return rc;
  }
  static tn::host::ReplayFeed feed;
  tn::app::nav::NavSystem* nav = nullptr;
  tn::host::OutputFile csv_file;
  if (!opt.replay_path.empty()) {
    if (const int rc = StartReplay(&opt, app, feed, &nav, &csv_file); rc >= 0) return rc;
  }
  SimLoop loop(opt, clock, app, nav, csv_file.get());
  app.Start();
  loop.RunSession(uart);
  if (nav != nullptr) {
    if (const int rc = FinishReplay(loop, clock, *nav, feed, &csv_file, opt.csv_air); rc >= 0) return rc;
  }
  std::string out_err;
  if (telemetry != nullptr && !telemetry->Finish(out_err)) {
    std::fflush(stdout);  // the console's last lines before the one error line
    std::fprintf(stderr, "tetranav-sim: error: %s\n", out_err.c_str());
    return 1;
  }
  if (!tn::host::CloseStdout(out_err)) {
    std::fprintf(stderr, "tetranav-sim: error: %s\n", out_err.c_str());
    return 1;
  }
  return 0;
}
