// tnav panel: a live instrument panel in the browser (docs/panel.md). Serves one page on 127.0.0.1 and feeds
// it over a WebSocket, either from a replay of a recording through the whole application (as tetranav-sim
// --replay) or from a real unit's console (POS/ATT/AIR/STATUS/CAL SHOW polled and parsed).
#include <fcntl.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>

#include "firmware/app/app.hpp"
#include "firmware/app/calibration/calibration_set.hpp"
#include "firmware/app/nav/nav_system.hpp"
#include "firmware/app/ram_storage.hpp"
#include "firmware/app/services.hpp"
#include "host_sim/file_storage.hpp"
#include "host_sim/panel_protocol.hpp"
#include "host_sim/replay_feed.hpp"
#include "host_sim/sim_platform.hpp"
#include "host_sim/tools/csv_util.hpp"
#include "host_sim/tools/panel_server.hpp"
#include "host_sim/tools/tnav_command.hpp"

namespace {

namespace proto = tn::host::panel;
using Clock = std::chrono::steady_clock;

constexpr const char* kUsage =
    "usage: tnav panel --replay FILE.tnr [--speed X] [--duration-s T] [--port P] [--rate-hz R]\n"
    "                  [--request-timeout-s S] [--settings FILE]\n"
    "       tnav panel --serial DEVICE [--baud B] [--port P] [--rate-hz R] [--request-timeout-s S]\n"
    "\n"
    "Serves a live instrument panel on 127.0.0.1 port P (default 8080; 0 picks a free one) and prints\n"
    "the address to open, http://127.0.0.1:P/?token=T, on stdout. T is new at each start, or\n"
    "$TNAV_PANEL_TOKEN (16..128 of A-Z a-z 0-9 _ -) to keep one across restarts. The WebSocket feed\n"
    "/ws?token=T and the latest message /state?token=T need it; a request naming another host or coming\n"
    "from another web page is refused, and one not finished within --request-timeout-s S (default 5,\n"
    "0.05..60) is closed.\n"
    "  --replay FILE   runs the whole application on the recording (as tetranav-sim --replay) paced at\n"
    "                  --speed X times real time (default 1; 0: as fast as possible) and publishes the\n"
    "                  navigation state --rate-hz times per simulated second (default 20, 1..50). At\n"
    "                  the end of the recording (or at --duration-s T) the last state stays on the page.\n"
    "                  FILE must be a regular file (a FIFO or a device is refused). --settings FILE:\n"
    "                  the unit's stored settings (calibration, AIR FUSION) from tetranav-sim --settings\n"
    "                  FILE (default: none stored).\n"
    "  --serial DEV    polls a unit's console (POS, ATT, AIR at --rate-hz, default 5 (1..10); STATUS each\n"
    "                  second; CAL SHOW every 10 s) at --baud B (default 115200, 8N1) and publishes what\n"
    "                  it parses; reopens the device when it goes away. DEV must be a terminal (a serial\n"
    "                  port, a pty): anything else is refused and never written.\n"
    "Stops on Ctrl-C (SIGINT) or SIGTERM. Exit: 0 stopped, 1 bad input (recording, device), 2 bad\n"
    "arguments.\n";

volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

int ArgError(const std::string& msg) {
  std::fprintf(stderr, "tnav panel: error: %s\n", msg.c_str());
  return 2;
}
int DataError(const std::string& msg) {
  std::fprintf(stderr, "tnav panel: error: %s\n", msg.c_str());
  return 1;
}

bool ParseNumber(const char* s, double lo, double hi, double& out) {
  double v = 0;
  if (s == nullptr || !tn::host::tools::csv::ParseDecimal(s, &v) || v < lo || v > hi) return false;
  out = v;
  return true;
}

struct Options {
  std::string replay, serial, settings;
  double speed = 1.0, duration_s = -1.0, rate_hz = -1.0, baud = 115200, port = 8080, request_timeout_s = 5.0;
};

/// `json` with the feed's state ("live", "ended", "lost") added.
std::string WithFeed(const std::string& json, const char* feed) {
  return json.substr(0, json.size() - 1) + ",\"feed\":\"" + feed + "\"}";
}

void Announce(const tn::host::tools::panel::PanelServer& server, const std::string& what) {
  std::printf("panel: %s (%s)\n", server.Url().c_str(), what.c_str());
  std::fflush(stdout);
}

/// The application on one recording, built as tetranav-sim --replay builds it (settings in RAM, or in
/// --settings FILE so a stored AIR FUSION or calibration applies). Heap-allocated once: it is large.
class ReplayUnit {
 public:
  ReplayUnit(std::FILE* sink, tn::drivers::NvStorage* slot_a, tn::drivers::NvStorage* slot_b,
             tn::host::ReplayFeed& feed)
      : uart_(sink),
        app_(tn::app::Platform{"host-sim", clock_, cycles_, uart_, slot_a, slot_b, false},
             services_.services),
        nav_(feed) {}
  tn::host::SimClock& clock() { return clock_; }
  tn::app::App& app() { return app_; }
  tn::app::nav::NavSystem& nav() { return nav_; }

 private:
  tn::host::SimClock clock_;
  tn::host::HostCycleCounter cycles_;
  tn::host::StdioUart uart_;
  tn::app::OwnedServices services_;
  tn::app::App app_;
  tn::app::nav::NavSystem nav_;
};

/// Loads the recording and builds the unit on it; 0 on success, else the exit code (error printed).
int StartReplayUnit(const Options& opt, std::FILE* sink, tn::host::ReplayFeed& feed,
                    std::unique_ptr<ReplayUnit>& unit) {
  std::string err;
  unsigned damaged = 0;
  // LoadReplayFile takes a regular file only and never blocks on a FIFO (host_io.hpp's OpenRegularInput).
  if (!tn::host::LoadReplayFile(opt.replay, feed, err, damaged)) {
    return DataError("cannot replay " + opt.replay + ": " + err);
  }
  if (damaged > 0)
    std::fprintf(stderr, "tnav panel: warning: %s: skipped %u damaged frames\n", opt.replay.c_str(), damaged);
  static tn::app::RamStorage<tn::host::kSettingsSlotBytes> ram_a;
  static tn::app::RamStorage<tn::host::kSettingsSlotBytes> ram_b;
  tn::drivers::NvStorage* slot_a = &ram_a;
  tn::drivers::NvStorage* slot_b = &ram_b;
  static std::unique_ptr<tn::host::SettingsFile> settings;
  if (!opt.settings.empty()) {
    settings = std::make_unique<tn::host::SettingsFile>(opt.settings);
    if (!settings->ok()) return DataError("--settings: " + settings->error());
    slot_a = &settings->slot_a;
    slot_b = &settings->slot_b;
  }
  unit = std::make_unique<ReplayUnit>(sink, slot_a, slot_b, feed);
  if (unit->nav().Install(unit->app()) != tn::app::Status::kOk) {
    return DataError("cannot replay " + opt.replay + ": sensor geometry rejected");
  }
  return 0;
}

/// Publishes the unit's state (the page's "live" feed) and returns its JSON.
std::string PublishReplay(ReplayUnit& unit, tn::host::tools::panel::PanelServer& server) {
  proto::PanelState s = proto::FromNavState(unit.nav().state());
  s.cal_valid_mask = static_cast<int>(tn::app::calibration::Active(unit.app()).valid_mask);
  std::string json = proto::ToJson(s, "replay");
  server.Broadcast(WithFeed(json, "live"));
  return json;
}

/// Runs the unit one SysTick at a time up to `target_us`, publishing every `period_us` of simulated time (at
/// the point of the tick where tetranav-sim writes its --out rows).
void AdvanceReplay(ReplayUnit& unit, tn::host::tools::panel::PanelServer& server, std::uint64_t target_us,
                   std::uint64_t period_us, std::uint64_t& next_pub_us, std::string& last) {
  constexpr std::uint64_t kTickUs = 1000;  // one SysTick, as tetranav-sim
  tn::host::SimClock& clock = unit.clock();
  while (clock.NowUs() < target_us) {
    while (unit.app().Poll()) {
    }
    if (clock.NowUs() >= next_pub_us) {
      last = PublishReplay(unit, server);
      next_pub_us += period_us;
    }
    clock.Advance(kTickUs);
  }
}

int RunReplay(const Options& opt, tn::host::tools::panel::PanelServer& server) {
  static tn::host::ReplayFeed feed;
  std::FILE* sink = std::fopen("/dev/null", "w");  // the application's console output is not shown
  if (sink == nullptr) return DataError("cannot open /dev/null");
  std::unique_ptr<ReplayUnit> unit;
  if (const int rc = StartReplayUnit(opt, sink, feed, unit); rc != 0) {
    std::fclose(sink);
    return rc;
  }
  const std::uint64_t end_us =
      opt.duration_s >= 0.0 ? static_cast<std::uint64_t>(std::llround(opt.duration_s * 1e6)) : feed.EndUs();
  const double rate = opt.rate_hz > 0 ? opt.rate_hz : 20.0;
  const auto period_us = static_cast<std::uint64_t>(std::llround(1e6 / rate));
  char what[64];
  std::snprintf(what, sizeof what, "replay at %gx", opt.speed);
  Announce(server, what);
  unit->app().Start();
  std::uint64_t next_pub_us = 0;
  std::string last;
  const Clock::time_point wall_start = Clock::now();
  Clock::time_point last_resend = wall_start;
  bool ended = false;
  while (g_stop == 0) {
    if (!ended) {
      // Simulated time the wall clock allows now (at most 0.2 s of it per round, so the server stays quick).
      std::uint64_t target_us = unit->clock().NowUs() + 200000;
      if (opt.speed > 0.0) {
        const double wall_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
        target_us = std::min<std::uint64_t>(target_us, static_cast<std::uint64_t>(wall_s * opt.speed * 1e6));
      }
      AdvanceReplay(*unit, server, std::min(target_us, end_us), period_us, next_pub_us, last);
      if (unit->clock().NowUs() >= end_us) {
        while (unit->app().Poll()) {
        }
        last = PublishReplay(*unit, server);
        server.Broadcast(WithFeed(last, "ended"));
        ended = true;
        std::printf("panel: replay ended at t_s=%.3f\n",
                    static_cast<double>(unit->nav().state().t_us) * 1e-6);
        std::fflush(stdout);
      }
    } else if (Clock::now() - last_resend > std::chrono::seconds(1)) {
      server.Broadcast(WithFeed(last, "ended"));
      last_resend = Clock::now();
    }
    server.Poll(ended ? 100 : (opt.speed > 0.0 ? 2 : 0));  // --speed 0: never sleep while replaying
  }
  std::fclose(sink);
  return 0;
}

speed_t BaudConstant(double baud) {
  switch (static_cast<long>(baud)) {
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    case 460800:
      return B460800;
    case 921600:
      return B921600;
    default:
      return 0;
  }
}

/// Opens the console device raw (8N1, no echo, no flow control) and non-blocking; -1 on failure. Only a
/// terminal (a character device that answers tcgetattr: a serial port, a pty) is used: the panel types
/// commands into it, which would overwrite an ordinary file.
int OpenSerial(const std::string& path, speed_t baud, std::string& err) {
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (fd < 0) {
    err = std::strerror(errno);
    return -1;
  }
  struct stat st {};
  termios tio{};
  if (::fstat(fd, &st) != 0 || !S_ISCHR(st.st_mode) || ::tcgetattr(fd, &tio) != 0) {
    ::close(fd);
    err = "not a terminal (a serial port such as /dev/ttyUSB0 or a pty); nothing written";
    return -1;
  }
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~static_cast<tcflag_t>(CRTSCTS | CSTOPB | PARENB);
  ::cfsetispeed(&tio, baud);
  ::cfsetospeed(&tio, baud);
  ::tcsetattr(fd, TCSANOW, &tio);
  return fd;
}

/// Splits the unit's bytes into lines and reads each into `state`; a malformed record (ReadConsoleLine's
/// kMalformed) changes nothing but the bad-line count. True if `state` changed.
bool ConsumeConsole(const char* buf, std::size_t n, std::string& line, proto::PanelState& state) {
  bool changed = false;
  for (std::size_t i = 0; i < n; ++i) {
    const char ch = buf[i];
    if (ch == '\n' || ch == '\r') {
      const proto::ConsoleLine what =
          line.empty() ? proto::ConsoleLine::kOther : proto::ReadConsoleLine(line.c_str(), state);
      if (what == proto::ConsoleLine::kMalformed) ++state.bad_lines;
      changed = changed || what != proto::ConsoleLine::kOther;
      line.clear();
    } else if (line.size() < 511) {
      line += ch;
    } else {
      line.clear();  // an over-long line is dropped whole
    }
  }
  return changed;
}

int RunSerial(const Options& opt, tn::host::tools::panel::PanelServer& server) {
  const speed_t baud = BaudConstant(opt.baud);
  if (baud == 0)
    return ArgError("bad --baud value (9600, 19200, 38400, 57600, 115200, 230400, 460800, 921600)");
  std::string err;
  int fd = OpenSerial(opt.serial, baud, err);
  if (fd < 0) return DataError("cannot open " + opt.serial + ": " + err);
  Announce(server, "unit on " + opt.serial);
  const double rate = opt.rate_hz > 0 ? opt.rate_hz : 5.0;
  const auto poll_period = std::chrono::microseconds(static_cast<long>(1e6 / rate));
  proto::PanelState state;
  std::string line, json = proto::ToJson(state, "serial");
  Clock::time_point next_poll = Clock::now(), next_status = next_poll, next_cal = next_poll,
                    next_reopen = next_poll, last_rx = next_poll - std::chrono::seconds(10);
  bool lost = false;  // "lost" until the unit's first line arrives
  const auto send = [&](const char* cmd) {
    if (fd >= 0 && ::write(fd, cmd, std::strlen(cmd)) < 0 && errno != EAGAIN) {
      ::close(fd);
      fd = -1;
    }
  };
  while (g_stop == 0) {
    const Clock::time_point now = Clock::now();
    if (fd < 0 && now >= next_reopen) {
      fd = OpenSerial(opt.serial, baud, err);
      next_reopen = now + std::chrono::seconds(1);
    }
    if (fd >= 0) {
      if (now >= next_cal) {
        send("CAL SHOW\r\n");
        next_cal = now + std::chrono::seconds(10);
      }
      if (now >= next_status) {
        send("STATUS\r\n");
        next_status = now + std::chrono::seconds(1);
      }
      if (now >= next_poll) {
        send("POS\r\nATT\r\nAIR\r\n");
        next_poll = now + poll_period;
      }
    }
    bool changed = false;
    if (fd >= 0) {
      char buf[1024];
      const ssize_t n = ::read(fd, buf, sizeof buf);
      if (n > 0) {
        last_rx = now;
        changed = ConsumeConsole(buf, static_cast<std::size_t>(n), line, state);
      } else if (n == 0 || (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) {
        ::close(fd);  // the device went away (USB unplugged, pty closed): reopen every second
        fd = -1;
        next_reopen = now + std::chrono::seconds(1);
      }
    }
    const bool now_lost = fd < 0 || now - last_rx > std::chrono::seconds(3);
    if (changed) json = proto::ToJson(state, "serial");
    if (changed || now_lost != lost) server.Broadcast(WithFeed(json, now_lost ? "lost" : "live"));
    lost = now_lost;
    server.Poll(10);
  }
  if (fd >= 0) ::close(fd);
  return 0;
}

/// A token given in $TNAV_PANEL_TOKEN (it goes into URLs as it is).
bool ValidToken(const std::string& token) {
  bool ok = token.size() >= 16 && token.size() <= 128;
  for (const char c : token) {
    const bool alnum = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9');
    ok = ok && (alnum || c == '_' || c == '-');
  }
  return ok;
}

int RunPanel(int argc, char** argv) {
  Options opt;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const char* v = i + 1 < argc && std::strncmp(argv[i + 1], "--", 2) != 0 ? argv[i + 1] : nullptr;
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (a == "--replay" && v != nullptr) {
      opt.replay = argv[++i];
    } else if (a == "--serial" && v != nullptr) {
      opt.serial = argv[++i];
    } else if (a == "--settings" && v != nullptr) {
      opt.settings = argv[++i];
    } else if (a == "--speed") {
      if (!ParseNumber(v, 0, 1e6, opt.speed)) return ArgError("bad --speed value (0..1e6)");
      ++i;
    } else if (a == "--duration-s") {
      if (!ParseNumber(v, 0, 1e7, opt.duration_s)) return ArgError("bad --duration-s value");
      ++i;
    } else if (a == "--rate-hz") {
      if (!ParseNumber(v, 1, 50, opt.rate_hz)) return ArgError("bad --rate-hz value (1..50)");
      ++i;
    } else if (a == "--baud") {
      if (!ParseNumber(v, 1, 1e7, opt.baud)) return ArgError("bad --baud value");
      ++i;
    } else if (a == "--request-timeout-s") {
      if (!ParseNumber(v, 0.05, 60, opt.request_timeout_s)) {
        return ArgError("bad --request-timeout-s value (0.05..60)");
      }
      ++i;
    } else if (a == "--port") {
      if (!ParseNumber(v, 0, 65535, opt.port) || opt.port != std::floor(opt.port)) {
        return ArgError("bad --port value (0..65535)");
      }
      ++i;
    } else {
      std::fputs(kUsage, stderr);
      return ArgError("unknown or incomplete option '" + a + "'");
    }
  }
  if (opt.replay.empty() == opt.serial.empty())
    return ArgError("give exactly one of --replay FILE and --serial DEV");
  if (!opt.settings.empty() && opt.replay.empty()) return ArgError("--settings needs --replay");
  if (!opt.serial.empty() && opt.rate_hz > 10) return ArgError("bad --rate-hz value for --serial (1..10)");
  // Without SA_RESTART, so a signal also ends a blocking call (EINTR) and the loops see g_stop at once.
  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
  std::signal(SIGPIPE, SIG_IGN);
  tn::host::tools::panel::PanelServer::Params params;
  params.request_timeout_ms = static_cast<int>(std::lround(opt.request_timeout_s * 1000.0));
  std::string err;
  if (const char* env = std::getenv("TNAV_PANEL_TOKEN")) {  // one token across restarts: the page reconnects
    if (!ValidToken(env)) return ArgError("bad TNAV_PANEL_TOKEN (16..128 characters of A-Z a-z 0-9 _ -)");
    params.token = env;
  } else if (!tn::host::tools::panel::MakeToken(params.token, err)) {
    return DataError(err);
  }
  tn::host::tools::panel::PanelServer server(tn::host::tools::panel::kPanelPage, params);
  if (!server.Listen(static_cast<std::uint16_t>(opt.port), err)) return DataError(err);
  return opt.replay.empty() ? RunSerial(opt, server) : RunReplay(opt, server);
}

}  // namespace

TNAV_COMMAND(panel, "live instrument panel in the browser (replay or a unit's console)", RunPanel);
