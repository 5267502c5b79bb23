#include "firmware/app/console.hpp"

#include <cmath>
#include <cstring>

namespace tn::app {
namespace {

char Upper(char c) { return (c >= 'a' && c <= 'z') ? static_cast<char>(c - 'a' + 'A') : c; }
bool IsDigit(char c) { return c >= '0' && c <= '9'; }

// 10^n (n >= 0) by repeated multiplication: exact up to 10^22 (5^22 < 2^53), beyond that within a few double
// ulps (far below a float's resolution), infinity past 10^308 (where the loop stops). Instead of libm's
// double pow, whose code (3.6 KB with its scalbn) the console's number parser was the only user of on the
// unit.
double PowerOfTen(int n) {
  double p = 1.0;
  for (int i = 0; i < n && p <= 1.7976931348623157e308; ++i) p *= 10.0;
  return p;
}

}  // namespace

#ifndef TETRANAV_VERSION
#define TETRANAV_VERSION "0.0.0"
#endif

const char* VersionString() { return TETRANAV_VERSION; }

void PrintNoNavigation(TextOut& out, const char* command) {
  out.Str(command).Str(" no navigation installed").Line();
}

void EndStoredLine(TextOut& out, Status st) {
  if (st != Status::kOk) {
    out.Str(" (active, not stored: ").Str(ToString(st)).Str(")").Line();
    return;
  }
  out.Str(" stored").Line();
}

bool EqualsIgnoreCase(const char* a, const char* b) {
  if (a == nullptr || b == nullptr) return false;
  while (*a != '\0' && *b != '\0') {
    if (Upper(*a) != Upper(*b)) return false;
    ++a;
    ++b;
  }
  return *a == *b;
}

const ConsoleCommand* CommandRegistry::Find(const char* name) const {
  for (std::size_t i = 0; i < count; ++i) {
    if (EqualsIgnoreCase(commands[i]->name, name)) return commands[i];
  }
  return nullptr;
}

bool ParseUint(const char* s, std::uint32_t max, std::uint32_t& out) {
  if (s == nullptr || *s == '\0') return false;
  std::uint64_t v = 0;
  for (const char* p = s; *p != '\0'; ++p) {
    if (!IsDigit(*p)) return false;
    v = v * 10u + static_cast<std::uint64_t>(*p - '0');
    if (v > max) return false;
  }
  out = static_cast<std::uint32_t>(v);
  return true;
}

bool ParseFloat(const char* s, float& out) {
  if (s == nullptr || *s == '\0') return false;
  const char* p = s;
  bool negative = false;
  if (*p == '+' || *p == '-') negative = (*p++ == '-');
  // Mantissa digits accumulate in double (exact to 15 significant digits), scaled once at the end.
  double mantissa = 0.0;
  int exp10 = 0;
  int digits = 0;
  while (IsDigit(*p)) {
    if (digits < 17) {
      mantissa = mantissa * 10.0 + (*p - '0');
      ++digits;
    } else {
      ++exp10;
    }
    ++p;
  }
  int frac_digits = 0;
  if (*p == '.') {
    ++p;
    while (IsDigit(*p)) {
      if (digits < 17) {
        mantissa = mantissa * 10.0 + (*p - '0');
        ++digits;
        --exp10;
      }
      ++frac_digits;
      ++p;
    }
  }
  if (digits == 0 && frac_digits == 0) return false;
  if (*p == 'e' || *p == 'E') {
    ++p;
    bool exp_negative = false;
    if (*p == '+' || *p == '-') exp_negative = (*p++ == '-');
    if (!IsDigit(*p)) return false;
    int e = 0;
    while (IsDigit(*p)) {
      if (e < 1000) e = e * 10 + (*p - '0');
      ++p;
    }
    exp10 += exp_negative ? -e : e;
  }
  if (*p != '\0') return false;
  if (exp10 > 60 || exp10 < -60) {
    if (mantissa == 0.0) {
      out = negative ? -0.0f : 0.0f;
      return true;
    }
    if (exp10 > 0) return false;  // overflow
  }
  // One rounding for |exp10| <= 22 (the power is exact): a negative exponent divides by 10^-exp10.
  const double value = exp10 < 0 ? mantissa / PowerOfTen(-exp10) : mantissa * PowerOfTen(exp10);
  if (!std::isfinite(value) || std::fabs(value) > 3.4028234663852886e38) return false;
  out = static_cast<float>(negative ? -value : value);
  return true;
}

Console::Console(TextOut& out, const CommandRegistry& registry, const CommandUnit& unit, bool echo)
    : out_(out), registry_(registry), unit_(unit), echo_(echo) {}

void Console::PrintReady() { out_.Str("READY").Line(); }

void Console::Feed(const std::uint8_t* data, std::size_t len) {
  if (data == nullptr) return;
  for (std::size_t i = 0; i < len; ++i) FeedByte(data[i]);
}

bool Console::ConsumeEscape(std::uint8_t byte) {
  // ECMA-48 5.4: CSI = ESC [ P..P I..I F with parameter bytes 0x30-0x3F, intermediates 0x20-0x2F and a final
  // byte 0x40-0x7E; SS3 (ESC O) takes one final byte; ESC followed by 0x20-0x7E is a two-byte sequence.
  if (esc_ == EscState::kNone) {
    if (byte != 0x1B) return false;
    esc_ = EscState::kEsc;
    return true;
  }
  if (byte < 0x20 || byte >= 0x7F) {  // a control (or non-ASCII) byte aborts the sequence
    esc_ = EscState::kNone;
    if (byte == 0x1B) return ConsumeEscape(byte);  // a new sequence starts
    return false;
  }
  switch (esc_) {
    case EscState::kEsc:
      esc_ = byte == '[' ? EscState::kCsi : byte == 'O' ? EscState::kSs3 : EscState::kNone;
      break;
    case EscState::kCsi:
      if (byte >= 0x40) esc_ = EscState::kNone;  // final byte; parameters and intermediates are skipped
      break;
    case EscState::kSs3:
    case EscState::kNone:
      esc_ = EscState::kNone;
      break;
  }
  if (esc_ == EscState::kNone) ++escapes_ignored_;
  return true;
}

void Console::FeedByte(std::uint8_t byte) {
  if (ConsumeEscape(byte)) {
    last_was_cr_ = false;
    return;
  }
  const bool was_cr = last_was_cr_;
  last_was_cr_ = false;
  switch (byte) {
    case '\r':
      last_was_cr_ = true;
      EndOfLine();
      return;
    case '\n':
      if (!was_cr) EndOfLine();
      return;
    case 0x08:
    case 0x7F:
      if (len_ > 0 && !overflow_) {
        --len_;
        if (echo_) out_.Write("\b \b", 3);
      }
      return;
    case 0x03:
      len_ = 0;
      esc_ = EscState::kNone;
      overflow_ = false;
      invalid_ = false;
      if (echo_) out_.Str("^C").Line();
      return;
    default:
      break;
  }
  char c = static_cast<char>(byte);
  if (byte == '\t') c = ' ';
  if (byte < 0x20 && byte != '\t') {
    if (!invalid_) invalid_byte_ = byte;
    invalid_ = true;
    return;
  }
  if (byte >= 0x7F) {
    if (!invalid_) invalid_byte_ = byte;
    invalid_ = true;
    return;
  }
  if (len_ >= kMaxLine) {
    overflow_ = true;
    return;
  }
  line_[len_++] = c;
  if (echo_) out_.Char(c);
}

void Console::Error(const char* what) {
  ++errors_;
  out_.Str("ERROR ").Str(what).Line();
}

void Console::EndOfLine() {
  if (echo_) out_.Line();
  line_[len_] = '\0';
  const bool overflow = overflow_;
  const bool invalid = invalid_;
  const std::uint8_t bad = invalid_byte_;
  len_ = 0;
  overflow_ = false;
  invalid_ = false;
  if (overflow) {
    ++errors_;
    out_.Str("ERROR line too long (max ").Uint(kMaxLine).Str(" characters), discarded").Line();
    return;
  }
  if (invalid) {
    InvalidCharacter(bad);
    return;
  }
  Dispatch(line_);
}

void Console::InvalidCharacter(std::uint8_t bad) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  const char hex[5] = {'0', 'x', kHex[bad >> 4], kHex[bad & 0xF], '\0'};
  ++errors_;
  out_.Str("ERROR invalid character ").Str(hex).Str(" in line, discarded").Line();
}

void Console::Execute(const char* line) {
  if (line == nullptr) return;
  const std::size_t n = std::strlen(line);
  if (n > kMaxLine) {
    ++errors_;
    out_.Str("ERROR line too long (max ").Uint(kMaxLine).Str(" characters), discarded").Line();
    return;
  }
  // The same character rule as typed input: a control (other than tab) or non-ASCII byte rejects the line.
  for (std::size_t i = 0; i < n; ++i) {
    const auto b = static_cast<std::uint8_t>(line[i]);
    if ((b < 0x20 && b != '\t') || b >= 0x7F) {
      InvalidCharacter(b);
      return;
    }
  }
  std::memcpy(line_, line, n + 1);
  Dispatch(line_);
}

void Console::Dispatch(char* line) {
  CommandArgs args;
  char* p = line;
  while (*p != '\0') {
    while (*p == ' ' || *p == '\t') *p++ = '\0';
    if (*p == '\0') break;
    if (args.argc == CommandArgs::kMaxArgs) {
      Error("too many arguments (max 7)");
      return;
    }
    args.argv[args.argc++] = p;
    while (*p != '\0' && *p != ' ' && *p != '\t') ++p;
  }
  if (args.argc == 0) return;  // empty line
  const ConsoleCommand* cmd = registry_.Find(args.argv[0]);
  if (cmd == nullptr) {
    ++errors_;
    out_.Str("ERROR unknown command '").Str(args.argv[0]).Str("' (type HELP)").Line();
    return;
  }
  ++lines_executed_;
  CommandContext ctx{out_, unit_.unit, unit_.services, unit_.data};
  switch (cmd->run(args, ctx)) {
    case CommandResult::kOk:
      break;
    case CommandResult::kBadArgs:
      ++errors_;
      out_.Str("ERROR bad arguments, usage: ").Str(cmd->usage).Line();
      break;
    case CommandResult::kFailed:
      ++errors_;
      break;
  }
}

}  // namespace tn::app
