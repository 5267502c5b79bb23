// libFuzzer target for the console line editor (firmware/app/console.cpp): raw bytes as a terminal or a
// script sends them (escape sequences, BS/DEL, Ctrl-C, CR/LF mixes, control and non-ASCII bytes, overlong
// lines). Built and run by tests/fuzz/run_fuzz_console.sh (ctest firmware.console_fuzz) with
// -fsanitize=fuzzer,address,undefined. Besides memory safety it checks the editor's contract:
// - what a terminal shows of the echo (BS moves left, characters overwrite) is, word for word, the line the
//   command receives (echoed == executed);
// - every executed line has at most kMaxLine characters and only printable ASCII;
// - the pending line never exceeds kMaxLine.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <initializer_list>

#include "firmware/app/console.hpp"

namespace {

void Check(bool ok) {
  if (!ok) __builtin_trap();
}

// A one-line terminal: the completed echo line (up to the CR LF the console writes before running a line).
class Terminal final : public tn::app::TextOut {
 public:
  char last_line[tn::app::Console::kMaxLine + 1] = {};
  std::size_t last_len = 0;

 private:
  void DoWrite(const char* data, std::size_t len) override {
    for (std::size_t i = 0; i < len; ++i) {
      const char c = data[i];
      if (c == '\r') continue;
      if (c == '\n') {
        std::memcpy(last_line, screen_, width_);
        last_len = width_;
        width_ = cursor_ = 0;
        continue;
      }
      if (c == '\b') {
        if (cursor_ > 0) --cursor_;
        continue;
      }
      // Longer output lines (help texts, errors) are not echo lines: keep the first kMaxLine columns only.
      if (cursor_ < sizeof(screen_)) {
        screen_[cursor_] = c;
        if (cursor_ + 1 > width_) width_ = cursor_ + 1;
      }
      ++cursor_;
    }
  }
  char screen_[tn::app::Console::kMaxLine] = {};
  std::size_t width_ = 0, cursor_ = 0;
};

Terminal* g_term = nullptr;
bool g_echo = false;
unsigned g_runs = 0;

// The k-th space-separated word of s[0, n) (false when there are fewer).
bool Word(const char* s, std::size_t n, std::size_t k, const char*& w, std::size_t& wl) {
  std::size_t i = 0;
  for (std::size_t idx = 0;; ++idx) {
    while (i < n && s[i] == ' ') ++i;
    if (i == n) return false;
    const std::size_t start = i;
    while (i < n && s[i] != ' ') ++i;
    if (idx == k) {
      w = s + start;
      wl = i - start;
      return true;
    }
  }
}

tn::app::CommandResult Run(const tn::app::CommandArgs& args, tn::app::CommandContext&) {
  ++g_runs;
  Check(args.argc >= 1 && args.argc <= tn::app::CommandArgs::kMaxArgs);
  std::size_t total = 0;
  for (std::size_t k = 0; k < args.argc; ++k) {
    const std::size_t len = std::strlen(args.argv[k]);
    Check(len > 0);
    total += len + 1;
    for (std::size_t i = 0; i < len; ++i) {
      const auto c = static_cast<unsigned char>(args.argv[k][i]);
      Check(c > 0x20 && c < 0x7F);
    }
    if (g_echo) {
      const char* w = nullptr;
      std::size_t wl = 0;
      Check(Word(g_term->last_line, g_term->last_len, k, w, wl));
      Check(wl == len && std::memcmp(w, args.argv[k], len) == 0);
    }
  }
  Check(total <= tn::app::Console::kMaxLine + 1);
  if (g_echo) {
    const char* w = nullptr;
    std::size_t wl = 0;
    Check(!Word(g_term->last_line, g_term->last_len, args.argc, w, wl));  // no extra word on screen
  }
  return (g_runs & 1) ? tn::app::CommandResult::kOk : tn::app::CommandResult::kBadArgs;
}

// Commands "A".."Z" (sorted, as the generated registry is), so single-letter lines run.
struct Registry {
  char names[26][2];
  tn::app::ConsoleCommand cmds[26];
  const tn::app::ConsoleCommand* ptrs[26];
  Registry() {
    for (int i = 0; i < 26; ++i) {
      names[i][0] = static_cast<char>('A' + i);
      names[i][1] = '\0';
      cmds[i] = tn::app::ConsoleCommand{names[i], names[i], "fuzz", Run};
      ptrs[i] = &cmds[i];
    }
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Registry reg;
  const tn::app::CommandRegistry registry{reg.ptrs, 26};
  for (const bool echo : {true, false}) {
    Terminal term;
    g_term = &term;
    g_echo = echo;
    tn::app::Console console(term, registry, {}, echo);
    // Fed in irregular chunks (as a UART delivers them).
    for (std::size_t i = 0; i < size;) {
      const std::size_t n = 1 + (data[i] % 7u) < size - i ? 1 + (data[i] % 7u) : size - i;
      console.Feed(data + i, n);
      i += n;
      std::size_t pending = 0;
      static_cast<void>(console.PendingLine(pending));
      Check(pending <= tn::app::Console::kMaxLine);
    }
  }
  // Execute(): the same bytes as one line (up to the first NUL).
  char line[256];
  const std::size_t n = size < sizeof(line) - 1 ? size : sizeof(line) - 1;
  std::memcpy(line, data, n);
  line[n] = '\0';
  Terminal term;
  g_term = &term;
  g_echo = false;
  tn::app::Console console(term, registry, {}, false);
  console.Execute(line);
  return 0;
}
