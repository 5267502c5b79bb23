// QEMU replay image (build/qemu/bin/tetranav-replay.elf; run it with toolchain/qemu_replay.sh): the whole
// application (task table, scheduler, console, NavSystem, RECORD, SELF_CALIBRATE) on a recorded sensor stream
// read from the host through semihosting, at emulated real time (the release grid is TIM2 virtual time).
// Writes the same navigation CSV as `tetranav-sim --replay REC --out CSV` (app::nav::WriteNavCsvRow, one row
// every 0.1 s of recording time) through semihosting, prints the run's counts, and exits with its status
// through SYS_EXIT_EXTENDED:
//   0 the recording was replayed to its end; 1 the recording or the CSV could not be opened, or the recording
//   cannot drive the navigation; 2 bad command line or script; 3 frames were dropped (the application fell
//   behind the recording: the run is not a replay of it).
// Command line (semihosting SYS_GET_CMDLINE, QEMU -semihosting-config arg=...):
//   tetranav-replay REC.tnr OUT.csv ICOUNT_SHIFT [SCRIPT]
// ICOUNT_SHIFT is QEMU's -icount shift=N (TIM2 is divided by 2^N so task times stay instruction counts).
// SCRIPT: console input, one "T_S COMMAND" per line (T_S in seconds of recording time, "end": once the
// recording has ended, or "start": run before the first sample, as a setting stored beforehand would be, e.g.
// "start AIR FUSION ON SCALE" for `tetranav-sim --settings FILE` with that setting stored); without a script,
// STATUS runs at the end. The console is USART1 (QEMU -serial). The CSV has the wind columns when the
// airspeed update is on at the first sample (as tetranav-sim's: app::nav::NavCsvHeader(true)).
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "firmware/app/app.hpp"
#include "firmware/app/console.hpp"
#include "firmware/app/nav/array_filter_memory.hpp"
#include "firmware/app/nav/nav_csv.hpp"
#include "firmware/app/nav/nav_system.hpp"
#include "firmware/app/nav/recording_feed.hpp"
#include "firmware/app/services.hpp"
#include "firmware/boards/stm32f405/board.hpp"
#include "firmware/boards/stm32f405/semihosting.hpp"
#include "firmware/boards/stm32f405/stack_paint.hpp"

namespace {

using namespace tn;
namespace sh = board::semihosting;

constexpr std::uint64_t kCsvPeriodUs = 100000;  // tetranav-sim's default --csv-period-s 0.1
constexpr std::uint64_t kTailUs = 500000;       // console time after the end (the end commands print)

class SemihostFile final : public app::nav::ByteSource {
 public:
  explicit SemihostFile(int handle) : handle_(handle) {}
  std::size_t Read(std::uint8_t* out, std::size_t cap) override { return sh::Read(handle_, out, cap); }

 private:
  int handle_;
};

/// Buffered SYS_WRITE to one host file.
class SemihostOut final : public app::TextOut {
 public:
  explicit SemihostOut(int handle) : handle_(handle) {}
  bool Flush() {
    if (len_ > 0 && sh::Write(handle_, buf_, len_) != 0) failed_ = true;
    len_ = 0;
    return !failed_;
  }
  bool failed() const { return failed_; }

 private:
  void DoWrite(const char* data, std::size_t len) override {
    for (std::size_t i = 0; i < len; ++i) {
      if (len_ == sizeof buf_) static_cast<void>(Flush());
      buf_[len_++] = data[i];
    }
  }
  int handle_;
  char buf_[2048];
  std::size_t len_ = 0;
  bool failed_ = false;
};

/// SYS_WRITE0 lines (QEMU's semihosting console, its stdout).
class HostConsole final : public app::TextOut {
  void DoWrite(const char* data, std::size_t len) override {
    char b[129];
    while (len > 0) {
      const std::size_t n = len < 128 ? len : 128;
      std::memcpy(b, data, n);
      b[n] = '\0';
      sh::Write0(b);
      data += n;
      len -= n;
    }
  }
};

/// The console's byte stream: scripted input (released by time) before what arrives on USART1; output to
/// USART1.
class ScriptedConsole final : public drivers::Uart {
 public:
  explicit ScriptedConsole(drivers::Uart& usart) : usart_(usart) {}
  /// Queues one line (CR LF appended); false when it does not fit.
  bool Type(const char* line, std::size_t len) {
    if (len + 2 > sizeof pending_ - count_) return false;
    std::memcpy(pending_ + count_, line, len);
    count_ += len;
    pending_[count_++] = '\r';
    pending_[count_++] = '\n';
    return true;
  }

 private:
  std::size_t DoWrite(const std::uint8_t* data, std::size_t len) override { return usart_.Write(data, len); }
  std::size_t DoRead(std::uint8_t* out, std::size_t max_len) override {
    if (count_ > 0) {
      const std::size_t n = count_ < max_len ? count_ : max_len;
      std::memcpy(out, pending_, n);
      std::memmove(pending_, pending_ + n, count_ - n);
      count_ -= n;
      return n;
    }
    return usart_.Read(out, max_len);
  }
  drivers::Status DoSetBaud(std::uint32_t baud) override { return usart_.SetBaud(baud); }
  std::uint32_t DoErrorCount() const override { return usart_.ErrorCount(); }

  drivers::Uart& usart_;
  std::uint8_t pending_[512] = {};
  std::size_t count_ = 0;
};

/// Timed console lines from the script file.
struct Script {
  static constexpr std::size_t kMaxLines = 16;
  static constexpr std::size_t kMaxText = 96;
  struct Line {
    bool at_start = false;
    bool at_end = false;
    std::uint64_t t_us = 0;
    char text[kMaxText + 1] = {};
    std::size_t len = 0;
    bool done = false;
  };
  Line lines[kMaxLines];
  std::size_t count = 0;

  /// Parses "T_S COMMAND" / "end COMMAND" lines; '#' lines and blank lines are skipped.
  bool Parse(const char* text, std::size_t len) {
    std::size_t i = 0;
    while (i < len) {
      std::size_t e = i;
      while (e < len && text[e] != '\n') ++e;
      std::size_t b = i, n = e - i;
      while (n > 0 && (text[b + n - 1] == '\r' || text[b + n - 1] == ' ')) --n;
      i = e + 1;
      if (n == 0 || text[b] == '#') continue;
      std::size_t sp = 0;
      while (sp < n && text[b + sp] != ' ') ++sp;
      if (sp == n || sp > 15 || n - sp - 1 > kMaxText || count == kMaxLines) return false;
      char when[16];
      std::memcpy(when, text + b, sp);
      when[sp] = '\0';
      Line& l = lines[count];
      if (std::strcmp(when, "end") == 0) {
        l.at_end = true;
      } else if (std::strcmp(when, "start") == 0) {
        l.at_start = true;
      } else {
        float t_s = 0;
        if (!app::ParseFloat(when, t_s) || !(t_s >= 0.0f) || t_s > 1.0e6f) return false;
        l.t_us = static_cast<std::uint64_t>(t_s * 1.0e6f);
      }
      l.len = n - sp - 1;
      std::memcpy(l.text, text + b + sp + 1, l.len);
      ++count;
    }
    return true;
  }
  /// Executes the "start" lines at once (their answers go to the console).
  void RunAtStart(app::Console& console) {
    for (std::size_t i = 0; i < count; ++i) {
      if (!lines[i].at_start) continue;
      console.Execute(lines[i].text);
      lines[i].done = true;
    }
  }
  /// Types every line that is due.
  void Release(ScriptedConsole& console, std::uint64_t now_us, bool ended) {
    for (std::size_t i = 0; i < count; ++i) {
      Line& l = lines[i];
      if (l.done || l.at_start || (l.at_end ? !ended : now_us < l.t_us)) continue;
      if (console.Type(l.text, l.len)) l.done = true;
    }
  }
};

// argv split of the semihosting command line (no quoting: the script gives plain relative names).
struct Args {
  char buf[256] = {};
  const char* argv[6] = {};
  int argc = 0;
  bool Load() {
    if (sh::GetCmdline(buf, sizeof buf) < 0) return false;
    char* p = buf;
    while (*p != '\0' && argc < 6) {
      while (*p == ' ') *p++ = '\0';
      if (*p == '\0') break;
      argv[argc++] = p;
      while (*p != '\0' && *p != ' ') ++p;
    }
    return true;
  }
};

[[noreturn]] void Fail(std::uint32_t code, const char* what, const char* detail) {
  sh::Write0("tetranav-replay: error: ");
  sh::Write0(what);
  if (detail != nullptr) {
    sh::Write0(": ");
    sh::Write0(detail);
  }
  sh::Write0("\n");
  sh::Exit(code);
}

Script g_script;

}  // namespace

int main() {
  static Args args;
  if (!args.Load() || args.argc < 4 || args.argc > 5) {
    Fail(2, "usage", "tetranav-replay REC.tnr OUT.csv ICOUNT_SHIFT [SCRIPT]");
  }
  std::uint32_t shift = 0;
  if (!app::ParseUint(args.argv[3], 10, shift)) Fail(2, "bad ICOUNT_SHIFT (0..10)", args.argv[3]);
  if (args.argc == 5) {
    const int h = sh::Open(args.argv[4], 1);
    if (h < 0) Fail(1, "cannot open script", args.argv[4]);
    static char text[2048];
    const long flen = sh::Flen(h);
    if (flen < 0 || static_cast<unsigned long>(flen) >= sizeof text) Fail(2, "script too long", args.argv[4]);
    const std::size_t n = sh::Read(h, text, static_cast<std::size_t>(flen));
    static_cast<void>(sh::Close(h));
    if (!g_script.Parse(text, n))
      Fail(2, "bad script line (T_S|start|end COMMAND, at most 16 lines)", args.argv[4]);
  } else {
    g_script.Parse("end STATUS\n", 11);
  }

  const int rec_handle = sh::Open(args.argv[1], 1);
  if (rec_handle < 0) Fail(1, "cannot open recording", args.argv[1]);
  static SemihostFile rec(rec_handle);
  static app::nav::StreamedRecordingFeed feed;
  const char* why = "";
  if (feed.Open(rec, why) != tn::app::Status::kOk) Fail(1, "cannot replay", why);
  const int csv_handle = sh::Open(args.argv[2], 4);
  if (csv_handle < 0) Fail(1, "cannot write", args.argv[2]);
  static SemihostOut csv(csv_handle);

  board::InitIcount(shift);
  static ScriptedConsole console(board::ConsoleUsart());
  static app::OwnedServices services;  // the unit's services with the pose memory (no CCM in QEMU)
  services.services.stack_probe = board::BoardStackProbe();
  static app::App app(app::Platform{board::PlatformName(), board::SystemClock(), board::Cycles(), console,
                                    &board::StorageSlot(0), &board::StorageSlot(1), false},
                      services.services);
  static app::nav::ArrayFilterMemory array_filter;
  static app::nav::NavSystem nav(feed, app::nav::NavParams{}, &array_filter);
  if (nav.Install(app) != tn::app::Status::kOk) Fail(1, "cannot replay", "sensor geometry rejected");

  app.Start();
  g_script.RunAtStart(app.console());
  const bool csv_air = nav.air_fusion().enabled;  // the wind columns, as tetranav-sim --settings writes them
  csv.Str(app::nav::NavCsvHeader(csv_air));
  std::uint64_t next_row_us = 0, last_row_us = 0, rows = 0, end_us = 0;
  bool ended = false;
  static app::nav::NavState at_end;  // the counts when the recording ended (tetranav-sim stops there)
  for (;;) {
    // Rows use the time read before polling: every task released by then has run when the row is written.
    // Times are the scheduler's uptime: its release grid starts at 0 there, as tetranav-sim's clock does.
    const std::uint64_t now = app.scheduler().UptimeUs();
    while (app.Poll()) {
    }
    if (!ended) {
      if (now >= next_row_us) {
        const std::uint64_t t = nav.state().t_us;
        if (t != last_row_us || rows == 0)
          app::nav::WriteNavCsvRow(csv, static_cast<double>(t) * 1e-6, nav.state(), csv_air);
        last_row_us = t;
        ++rows;
        next_row_us += kCsvPeriodUs;
      }
      if (feed.Exhausted() && now >= feed.LastFrameUs()) {
        ended = true;
        end_us = now;
        at_end = nav.state();
        if (nav.state().t_us != last_row_us) {
          app::nav::WriteNavCsvRow(csv, static_cast<double>(nav.state().t_us) * 1e-6, nav.state(), csv_air);
        }
        if (!csv.Flush() || sh::Close(csv_handle) != 0) Fail(1, "cannot write", args.argv[2]);
      }
    }
    g_script.Release(console, now, ended);
    if (ended && now >= end_us + kTailUs) break;
  }
  board::ConsoleUsart().Flush();
  static_cast<void>(sh::Close(rec_handle));
  HostConsole out;
  app::nav::WriteNavCounts(out, at_end);
  out.Line();
  const app::nav::StreamStats& st = feed.stream_stats();
  const drivers::recording::ScanStats& sc = feed.scan_stats();
  out.Str("replay: frames ")
      .Uint(st.served)
      .Str(" dropped ")
      .Uint(st.dropped)
      .Str(" damaged ")
      .Uint(sc.crc_errors + sc.bad_length + sc.truncated + sc.unknown_type)
      .Str(" end_us ")
      .Uint(end_us)
      .Str(" stack_used_bytes ")
      .Uint(board::StackHighWaterBytes())
      .Line();
  sh::Exit(st.dropped > 0 ? 3u : 0u);
}
