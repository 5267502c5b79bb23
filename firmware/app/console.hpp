// Serial console shared by the board image and the host build: line editing, tokenising and dispatch to the
// command registry (firmware/app/commands/cmd_*.cpp, one file per command, collected at build time).
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/app/format.hpp"
#include "firmware/app/status.hpp"

namespace tn::app {

struct AppData;
struct Services;
struct UnitContext;

/// Outcome of one command. kBadArgs makes the console print "ERROR bad arguments: usage: <usage>".
enum class [[nodiscard]] CommandResult : std::uint8_t{kOk, kBadArgs, kFailed};

/// Arguments of one command line. argv[0] is the command name as typed; words are split on spaces and tabs.
struct CommandArgs {
  static constexpr std::size_t kMaxArgs = 8;
  std::size_t argc = 0;
  const char* argv[kMaxArgs] = {};
};

/// What the commands reach of the unit, built by the composition root (the App, firmware/app/app.hpp) and
/// handed to the console. All null in console-only tests, else all set.
struct CommandUnit {
  /// The context the parts' functions take (unit_context.hpp): the platform (name, clock, console UART), the
  /// scheduler, the calibration storage, the SELF_CALIBRATE session, the recorder, the telemetry output.
  UnitContext* unit = nullptr;
  Services* services = nullptr;   ///< the parts themselves (services.hpp: NavSystem, session, recorder, ...)
  const AppData* data = nullptr;  ///< the tasks' counters (hooks.hpp; STATUS's fault line)
};

/// Everything a command may use: where to print and the unit (CommandUnit; the three pointers are all null in
/// console-only tests, else all set).
struct CommandContext {
  TextOut& out;
  UnitContext* unit;
  Services* services;
  const AppData* data;
};

using CommandFn = CommandResult (*)(const CommandArgs& args, CommandContext& ctx);

/// One console command. Each lives in firmware/app/commands/cmd_<id>.cpp and is defined with
/// TN_CONSOLE_COMMAND(<id>, ...) and named in firmware/CMakeLists.txt (`tn_cmd_files`); the build generates
/// the sorted registry from that list (no central switch to edit). Names are matched case-insensitively.
struct ConsoleCommand {
  const char* name;   ///< e.g. "STATUS"
  const char* usage;  ///< e.g. "STATUS" or "HELP [command]"
  const char* help;   ///< one line shown by HELP
  CommandFn run;
};

/// The registry: every command of the build, sorted by name (generated file, see firmware/CMakeLists.txt).
struct CommandRegistry {
  const ConsoleCommand* const* commands;
  std::size_t count;
  /// Case-insensitive lookup; null when unknown.
  const ConsoleCommand* Find(const char* name) const;
};
const CommandRegistry& BuiltinCommands();

/// Case-insensitive ASCII string equality.
bool EqualsIgnoreCase(const char* a, const char* b);
/// Parses a whole word as an unsigned decimal integer (no sign, no spaces, at most `max`); false on anything
/// else, leaving `out` unchanged.
bool ParseUint(const char* s, std::uint32_t max, std::uint32_t& out);
/// Parses a whole word as a decimal number ("-12.5", "3", "+0.25", "1e-3"); false (out unchanged) on anything
/// else or a non-finite result. No strtod: newlib's allocates.
bool ParseFloat(const char* s, float& out);
/// Firmware version string ("0.1.0"): VERSION and the boot banner.
const char* VersionString();
/// Prints "<command> no navigation installed": the navigation commands' answer when the unit has no NavSystem
/// (`command` is the command's name, e.g. "ATT").
void PrintNoNavigation(TextOut& out, const char* command);
/// Ends a stored setting's answer line: " stored", or " (active, not stored: <why>)" when `st` is not kOk.
void EndStoredLine(TextOut& out, Status st);

/// Line editor and dispatcher. Feed() takes raw received bytes:
/// - CR, LF or CR LF end a line (the LF of a CR LF pair is swallowed); empty lines are ignored;
/// - BS (0x08) and DEL (0x7F) delete the last character; Ctrl-C (0x03) abandons the line;
/// - a tab counts as a space; any other control or non-ASCII byte makes the line invalid;
/// - ANSI/VT100 escape sequences as terminals send them for cursor and editing keys (CSI "ESC [ params
/// final",
///   e.g. arrows ESC [ A..D, Home ESC [ H / ESC [ 1 ~, End ESC [ F / ESC [ 4 ~, Delete ESC [ 3 ~; SS3
///   "ESC O final", e.g. ESC O H; and two-byte "ESC x") are consumed whole and ignored: nothing is echoed,
///   the line is unchanged, so the echoed line is always the executed one and backspace keeps working. A
///   control byte inside a sequence ends it and is then handled as usual (CR still ends the line); the
///   parser keeps only its state (no buffer), so any length is bounded;
/// - a line longer than kMaxLine characters is discarded whole (never executed truncated).
/// Errors are one line each, starting with "ERROR ".
class Console {
 public:
  static constexpr std::size_t kMaxLine = 96;

  /// `unit`: handed to every command (CommandContext); the console itself does not use it (all null in
  /// console-only tests). `echo`: send typed characters back (for terminals; off for scripted pipes).
  Console(TextOut& out, const CommandRegistry& registry, const CommandUnit& unit, bool echo);

  /// Prints "READY" (call once input can be received).
  void PrintReady();
  void Feed(const std::uint8_t* data, std::size_t len);
  void FeedByte(std::uint8_t byte);
  /// Runs one complete line as if typed (no echo): the same checks (length, characters) as typed input.
  void Execute(const char* line);

  std::uint32_t LinesExecuted() const { return lines_executed_; }
  std::uint32_t Errors() const { return errors_; }
  /// Escape sequences consumed (and ignored) since start-up.
  std::uint32_t EscapesIgnored() const { return escapes_ignored_; }
  /// The line typed so far (for tests and the fuzz target): `len` bytes, not NUL-terminated.
  const char* PendingLine(std::size_t& len) const {
    len = len_;
    return line_;
  }

 private:
  enum class EscState : std::uint8_t { kNone, kEsc, kCsi, kSs3 };
  // True when `byte` belonged to an escape sequence (consumed).
  bool ConsumeEscape(std::uint8_t byte);
  void EndOfLine();
  void Dispatch(char* line);
  void Error(const char* what);
  void InvalidCharacter(std::uint8_t bad);

  TextOut& out_;
  const CommandRegistry& registry_;
  CommandUnit unit_;
  bool echo_;
  char line_[kMaxLine + 1] = {};
  std::size_t len_ = 0;
  bool overflow_ = false;
  bool invalid_ = false;
  std::uint8_t invalid_byte_ = 0;
  bool last_was_cr_ = false;
  EscState esc_ = EscState::kNone;
  std::uint32_t escapes_ignored_ = 0;
  std::uint32_t lines_executed_ = 0;
  std::uint32_t errors_ = 0;
};

}  // namespace tn::app

/// Defines console command `id` (must equal the file's cmd_<id>.cpp stem). Example:
///   static tn::app::CommandResult RunVersion(const tn::app::CommandArgs&, tn::app::CommandContext&);
///   TN_CONSOLE_COMMAND(version, "VERSION", "VERSION", "firmware name, version and platform", RunVersion);
#define TN_CONSOLE_COMMAND(id, name, usage, help, fn)         \
  extern const ::tn::app::ConsoleCommand tn_console_cmd_##id; \
  const ::tn::app::ConsoleCommand tn_console_cmd_##id = {name, usage, help, fn}
