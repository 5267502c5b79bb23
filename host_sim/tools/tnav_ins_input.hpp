// The text inputs of `tnav ins` (tnav_ins.cpp, tnav_ins_broad.cpp): the numeric row parser of the IMU, GNSS,
// magnetometer, barometer, outage and solution files, the time limits every row is held to, and the strict
// JSON reader of --config with the type of every key. Kept apart from the tool so that the fuzzer
// (tests/fuzz/fuzz_csv.cpp) compiles it alone. Numbers follow the one rule of every tnav tool
// (csv::ParseDecimal: no hex, no inf or nan, nothing after the number).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "host_sim/host_io.hpp"
#include "host_sim/tools/csv_util.hpp"

namespace tn::host::tools::ins_input {

/// Largest |time| a row may carry (s): GPS seconds of week, seconds since 1980 and Unix time all fit, and a
/// microsecond still resolves at this magnitude in double (ulp 2e-6 s).
inline constexpr double kMaxAbsTime_s = 1e10;
/// Longest interval between two IMU samples (s). A longer gap is bridged by the filter in 0.5 s predictions
/// (math/ins/ins_filter_core_impl.hpp FilterStep), so a time like 2e13 s would run practically forever; one
/// hour is 7200 predictions (milliseconds).
inline constexpr double kMaxImuStep_s = 3600.0;
/// Largest --config file (bytes): a config is a few dozen keys.
inline constexpr std::size_t kMaxConfigBytes = 1u << 20;

// ------------------------------------------------------------------------------------------------ rows
/// csv::ParseDecimal's number, with an exact fast path for the common cell: at most 15 digits and a power
/// of ten of at most 22 after them are both exact doubles, so one multiplication or division, rounded once
/// by IEEE 754, is the correctly rounded value csv::ParseDecimal (from_chars, strtod) gives (Clinger, "How
/// to read floating point numbers accurately", PLDI 1990). The tools' own text (%.9e, %.4f) takes it; any
/// other cell, and anything that is not a number, goes to csv::ParseDecimal itself.
inline bool ParseCell(const char* s, double* out) {
  const char* p = s;
  const bool negative = *p == '-';
  if (*p == '+' || *p == '-') ++p;
  std::uint64_t mantissa = 0;
  int digits = 0, exp10 = 0;
  for (; *p >= '0' && *p <= '9' && digits < 16; ++p, ++digits)
    mantissa = mantissa * 10 + static_cast<std::uint64_t>(*p - '0');
  if (*p == '.') {
    for (++p; *p >= '0' && *p <= '9' && digits < 16; ++p, ++digits, --exp10)
      mantissa = mantissa * 10 + static_cast<std::uint64_t>(*p - '0');
  }
  if (*p == 'e' || *p == 'E') {
    const char* q = p + 1;
    const bool exp_negative = *q == '-';
    if (*q == '+' || *q == '-') ++q;
    int e = 0, exp_digits = 0;
    for (; *q >= '0' && *q <= '9' && exp_digits < 4; ++q, ++exp_digits) e = e * 10 + (*q - '0');
    if (exp_digits > 0) {
      exp10 += exp_negative ? -e : e;
      p = q;
    }
  }
  static constexpr double kPow10[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                        1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                        1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
  if (*p != '\0' || digits == 0 || digits > 15 || exp10 < -22 || exp10 > 22) return csv::ParseDecimal(s, out);
  const double m = static_cast<double>(mantissa);
  const double v = exp10 >= 0 ? m * kPow10[exp10] : m / kPow10[-exp10];
  *out = negative ? -v : v;
  return true;
}

enum class RowStatus { kData, kSkip, kBad };

/// One line of a numeric text file: cells separated by blanks or commas; a blank line or a '#' or '%' comment
/// is kSkip. kData fills *v with every cell; kBad sets *why ("not a finite number 'x'"). With `allow_nan` a
/// cell "nan", "NaN" or "-nan" (a solution row before alignment) is read as NaN.
inline RowStatus ParseRow(const std::string& line, std::vector<double>* v, std::string* why,
                          bool allow_nan = false) {
  const auto blank = [](char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
  };
  std::size_t i = 0;
  while (i < line.size() && blank(line[i])) ++i;
  if (i == line.size() || line[i] == '#' || line[i] == '%') return RowStatus::kSkip;
  v->clear();
  // Each cell is copied into a small NUL-terminated buffer (a std::string only for a cell longer than it):
  // no allocation per row, the hot path of every text input.
  char small[64];
  std::string big;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ',' || blank(line[i]))) ++i;
    if (i >= line.size()) break;
    std::size_t j = i;
    while (j < line.size() && line[j] != ',' && !blank(line[j])) ++j;
    const std::size_t len = j - i;
    const char* cell = small;
    if (len < sizeof small) {
      std::memcpy(small, line.data() + i, len);
      small[len] = '\0';
    } else {
      big.assign(line, i, len);
      cell = big.c_str();
    }
    double x = 0;
    const bool nan_cell =
        allow_nan && ((len == 3 && (std::memcmp(cell, "nan", 3) == 0 || std::memcmp(cell, "NaN", 3) == 0)) ||
                      (len == 4 && std::memcmp(cell, "-nan", 4) == 0));
    if (nan_cell) {
      x = std::nan("");
    } else if (std::memchr(line.data() + i, '\0', len) != nullptr || !ParseCell(cell, &x)) {
      const std::string c(line, i, len);
      *why = "not a finite number '" + c.substr(0, 40) + (c.size() > 40 ? "...'" : "'");
      return RowStatus::kBad;
    }
    v->push_back(x);
    i = j;
  }
  return RowStatus::kData;
}

/// The time check of every row: "" or why `t_s` is refused (not finite, or beyond kMaxAbsTime_s).
inline std::string CheckTime(double t_s) {
  if (std::isfinite(t_s) && std::fabs(t_s) <= kMaxAbsTime_s) return "";
  char b[96];
  std::snprintf(b, sizeof b, "time %g s is implausible (|t| above %g s)", t_s, kMaxAbsTime_s);
  return b;
}

/// The check of one IMU interval: "" or why the step from `t_prev_s` to `t_s` is refused (above
/// kMaxImuStep_s).
inline std::string CheckImuStep(double t_prev_s, double t_s) {
  if (t_s - t_prev_s <= kMaxImuStep_s) return "";
  char b[160];
  std::snprintf(b, sizeof b, "IMU time step of %g s (from %.6f s to %.6f s) is implausible (more than %g s)",
                t_s - t_prev_s, t_prev_s, t_s, kMaxImuStep_s);
  return b;
}

// ------------------------------------------------------------------------------------------------ options
/// What a key holds, on the command line and in --config.
enum class Kind {
  kSwitch,   // no value on the command line; true or false in JSON
  kNumber,   // one number
  kNumbers,  // one number, or three (per axis: "1,2,3" / [1, 2, 3])
  kTriple,   // exactly three numbers ("X,Y,Z" / [x, y, z])
  kText,     // a file name or a word (a JSON string)
};

struct OptionSpec {
  const char* name;  // flag without the leading dashes
  Kind kind;
};

inline constexpr OptionSpec kOptions[] = {
    {"imu", Kind::kText},
    {"gnss", Kind::kText},
    {"mag", Kind::kText},
    {"baro", Kind::kText},
    {"out", Kind::kText},
    {"imu-format", Kind::kText},
    {"imu-frame", Kind::kText},
    {"imu-rate-hz", Kind::kNumber},
    {"arw-deg-rt-h", Kind::kNumbers},
    {"vrw-mps-rt-h", Kind::kNumbers},
    {"gyro-bias-std-deg-h", Kind::kNumbers},
    {"accel-bias-std-mgal", Kind::kNumbers},
    {"bias-corr-time-s", Kind::kNumbers},
    {"gyro-bias-init-deg-h", Kind::kTriple},
    {"gyro-bias-init-std-deg-h", Kind::kNumbers},
    {"accel-bias-init-mps2", Kind::kTriple},
    {"accel-bias-init-std-mgal", Kind::kNumbers},
    {"lever-arm-m", Kind::kTriple},
    {"init-lla-deg-m", Kind::kTriple},
    {"init-vel-ned-mps", Kind::kTriple},
    {"init-att-deg", Kind::kTriple},
    {"start-s", Kind::kNumber},
    {"end-s", Kind::kNumber},
    {"gnss-outages", Kind::kText},
    {"config", Kind::kText},
    {"json", Kind::kSwitch},
    {"float", Kind::kSwitch},
    {"nhc", Kind::kSwitch},
    {"no-still", Kind::kSwitch},
    {"scale-factors", Kind::kSwitch},
    {"gyro-scale-init-std-ppm", Kind::kNumber},
    {"accel-scale-init-std-ppm", Kind::kNumber},
    {"smooth", Kind::kSwitch},
    {"log", Kind::kText},
    {"params", Kind::kText},
    {"array-aiding", Kind::kText},
    {"airspeed", Kind::kText},
    {"airspeed-scale-state", Kind::kSwitch},
    {"sideslip", Kind::kSwitch},
    {"date", Kind::kText},
    {"declination-deg", Kind::kNumber},
    {"gnss-latency-s", Kind::kText},
    {"no-mag", Kind::kSwitch},
    {"mag-heading-std-deg", Kind::kNumber},
    {"adapt-noise", Kind::kText},
    {"bias-hold", Kind::kText},
    {"noise-scale-max", Kind::kNumber},
    {"adapt-after", Kind::kNumber},
};

inline const OptionSpec* FindOption(const std::string& name) {
  for (const OptionSpec& o : kOptions) {
    if (name == o.name) return &o;
  }
  return nullptr;
}

/// One key of a --config file: `flag` is the option's name ('_' written as '-'), `value` its command-line
/// spelling (a number as written, three numbers as "a,b,c", a string's text, a switch "true" or "false").
struct ConfigEntry {
  std::string key;  // as written in the file
  std::string flag;
  std::string value;
};

namespace detail {

class JsonReader {
 public:
  JsonReader(const std::string& text, const std::string& path) : s_(text), path_(path) {}

  bool Parse(std::vector<ConfigEntry>* out, std::string* err) {
    err_ = err;
    Skip();
    if (!Eat('{')) return Fail("expected a JSON object '{...}'");
    Skip();
    if (!Eat('}')) {
      for (;;) {
        Skip();
        ConfigEntry e;
        if (Peek() != '"') return Fail("expected a quoted key");
        if (!String(&e.key)) return false;
        e.flag = e.key;
        for (char& c : e.flag) {
          if (c == '_') c = '-';
        }
        const OptionSpec* spec = FindOption(e.flag);
        if (spec == nullptr) return Fail("unknown config key '" + e.key + "'");
        if (e.flag == "config") return Fail("'config': a config cannot name another config");
        for (const ConfigEntry& prev : *out) {
          if (prev.flag == e.flag) {
            return Fail("duplicate key '" + e.key + "'" +
                        (prev.key != e.key ? " (also given as '" + prev.key + "')" : ""));
          }
        }
        Skip();
        if (!Eat(':')) return Fail("expected ':' after '" + e.key + "'");
        Skip();
        if (!Value(*spec, e.key, &e.value)) return false;
        out->push_back(e);
        Skip();
        if (Eat(',')) continue;
        if (Eat('}')) break;
        return Fail("expected ',' or '}' after the value of '" + e.key + "'");
      }
    }
    Skip();
    if (i_ < s_.size()) return Fail("unexpected content after the JSON object (one object per file)");
    return true;
  }

 private:
  char Peek() const { return i_ < s_.size() ? s_[i_] : '\0'; }
  bool Eat(char c) {
    if (i_ < s_.size() && s_[i_] == c) {
      ++i_;
      return true;
    }
    return false;
  }
  void Skip() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\t' || s_[i_] == '\n' || s_[i_] == '\r')) {
      if (s_[i_] == '\n') ++line_;
      ++i_;
    }
  }
  bool Fail(const std::string& why) {
    *err_ = path_ + ":" + std::to_string(line_) + ": " + why;
    return false;
  }
  static int Hex(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  }
  bool Hex4(unsigned* u) {
    *u = 0;
    for (int k = 0; k < 4; ++k) {
      const int h = i_ < s_.size() ? Hex(s_[i_]) : -1;
      if (h < 0) return false;
      *u = *u * 16 + static_cast<unsigned>(h);
      ++i_;
    }
    return true;
  }
  // A JSON string (RFC 8259 section 7) at s_[i_] == '"', escapes decoded, UTF-8 out.
  bool String(std::string* out) {
    ++i_;
    out->clear();
    for (;;) {
      if (i_ >= s_.size()) return Fail("unterminated string");
      const unsigned char c = static_cast<unsigned char>(s_[i_++]);
      if (c == '"') return true;
      if (c < 0x20) return Fail("control character in a string (write it as an escape)");
      if (c != '\\') {
        out->push_back(static_cast<char>(c));
        continue;
      }
      const char e = i_ < s_.size() ? s_[i_++] : '\0';
      switch (e) {
        case '"':
          out->push_back('"');
          break;
        case '\\':
          out->push_back('\\');
          break;
        case '/':
          out->push_back('/');
          break;
        case 'b':
          out->push_back('\b');
          break;
        case 'f':
          out->push_back('\f');
          break;
        case 'n':
          out->push_back('\n');
          break;
        case 'r':
          out->push_back('\r');
          break;
        case 't':
          out->push_back('\t');
          break;
        case 'u': {
          unsigned u = 0;
          if (!Hex4(&u)) return Fail("bad \\u escape in a string");
          if (u >= 0xD800 && u <= 0xDBFF) {
            unsigned lo = 0;
            if (!Eat('\\') || !Eat('u') || !Hex4(&lo) || lo < 0xDC00 || lo > 0xDFFF) {
              return Fail("unpaired surrogate in a \\u escape");
            }
            u = 0x10000 + ((u - 0xD800) << 10) + (lo - 0xDC00);
          } else if (u >= 0xDC00 && u <= 0xDFFF) {
            return Fail("unpaired surrogate in a \\u escape");
          }
          if (u == 0) return Fail("\\u0000 in a string");
          if (u < 0x80) {
            out->push_back(static_cast<char>(u));
          } else if (u < 0x800) {
            out->push_back(static_cast<char>(0xC0 | (u >> 6)));
            out->push_back(static_cast<char>(0x80 | (u & 0x3F)));
          } else if (u < 0x10000) {
            out->push_back(static_cast<char>(0xE0 | (u >> 12)));
            out->push_back(static_cast<char>(0x80 | ((u >> 6) & 0x3F)));
            out->push_back(static_cast<char>(0x80 | (u & 0x3F)));
          } else {
            out->push_back(static_cast<char>(0xF0 | (u >> 18)));
            out->push_back(static_cast<char>(0x80 | ((u >> 12) & 0x3F)));
            out->push_back(static_cast<char>(0x80 | ((u >> 6) & 0x3F)));
            out->push_back(static_cast<char>(0x80 | (u & 0x3F)));
          }
          break;
        }
        default:
          return Fail("bad escape in a string");
      }
    }
  }
  // A JSON number (RFC 8259 section 6: no leading '+', no leading zeros, no hex), finite as a double.
  bool Number(const std::string& key, std::string* out) {
    const std::size_t b = i_;
    auto digits = [&] {
      const std::size_t d = i_;
      while (i_ < s_.size() && s_[i_] >= '0' && s_[i_] <= '9') ++i_;
      return i_ - d;
    };
    Eat('-');
    if (Peek() == '0') {
      ++i_;
    } else if (digits() == 0) {
      return Fail("'" + key + "': not a JSON number");
    }
    if (Eat('.') && digits() == 0) return Fail("'" + key + "': not a JSON number");
    if (Peek() == 'e' || Peek() == 'E') {
      ++i_;
      if (!Eat('+')) Eat('-');
      if (digits() == 0) return Fail("'" + key + "': not a JSON number");
    }
    out->assign(s_, b, i_ - b);
    double x = 0;
    if (!csv::ParseDecimal(out->c_str(), &x))
      return Fail("'" + key + "': number " + *out + " is out of range");
    const char n = Peek();
    if (n != ',' && n != '}' && n != ']' && n != ' ' && n != '\t' && n != '\n' && n != '\r' && n != '\0') {
      return Fail("'" + key + "': not a JSON number");
    }
    return true;
  }
  // What the value at i_ is, for messages.
  std::string WhatIsHere() const {
    switch (Peek()) {
      case '"':
        return "a string";
      case '[':
        return "an array";
      case '{':
        return "an object";
      case 't':
      case 'f':
        return "a boolean";
      case 'n':
        return "null";
      case '-':
      case '0':
      case '1':
      case '2':
      case '3':
      case '4':
      case '5':
      case '6':
      case '7':
      case '8':
      case '9':
        return "a number";
      default:
        return "a JSON value";
    }
  }
  bool Literal(const char* word) {
    const std::string w = word;
    if (s_.compare(i_, w.size(), w) != 0) return false;
    i_ += w.size();
    return true;
  }
  bool Value(const OptionSpec& spec, const std::string& key, std::string* out) {
    const char* want = "";
    switch (spec.kind) {
      case Kind::kSwitch:
        if (Literal("true")) {
          *out = "true";
          return true;
        }
        if (Literal("false")) {
          *out = "false";
          return true;
        }
        want = "true or false";
        break;
      case Kind::kText:
        if (Peek() == '"') {
          if (!String(out)) return false;
          if (out->empty()) return Fail("'" + key + "': empty string");
          return true;
        }
        want = "a string";
        break;
      case Kind::kNumber:
      case Kind::kNumbers:
      case Kind::kTriple: {
        if (spec.kind != Kind::kTriple && (Peek() == '-' || (Peek() >= '0' && Peek() <= '9'))) {
          return Number(key, out);
        }
        want = spec.kind == Kind::kNumber    ? "a number"
               : spec.kind == Kind::kNumbers ? "a number or an array of 3 numbers"
                                             : "an array of 3 numbers";
        if (spec.kind == Kind::kNumber || Peek() != '[') break;
        ++i_;
        out->clear();
        int n = 0;
        for (;;) {
          Skip();
          std::string x;
          if (!(Peek() == '-' || (Peek() >= '0' && Peek() <= '9'))) {
            return Fail("'" + key + "' takes " + want + "; element " + std::to_string(n + 1) + " is " +
                        WhatIsHere());
          }
          if (!Number(key, &x)) return false;
          if (n++ > 0) out->push_back(',');
          out->append(x);
          Skip();
          if (Eat(',')) continue;
          if (Eat(']')) break;
          return Fail("'" + key + "': expected ',' or ']' in the array");
        }
        if (n != 3) return Fail("'" + key + "' takes " + want + ", not an array of " + std::to_string(n));
        return true;
      }
    }
    return Fail("'" + key + "' takes " + want + ", not " + WhatIsHere());
  }

  const std::string& s_;
  const std::string& path_;
  std::size_t i_ = 0;
  int line_ = 1;
  std::string* err_ = nullptr;
};

}  // namespace detail

/// Parses a --config text: one strict JSON object (RFC 8259) of known keys, each of its kind (kOptions: a
/// number where a number is meant, an array of three numbers for a vector, a string for a file or a word,
/// true/false for a switch); a duplicate key (also as "a_b" and "a-b"), an unknown key, "config", or anything
/// after the object is an error. False with *err "PATH:LINE: why" naming the key.
inline bool ParseConfig(const std::string& text, const std::string& path, std::vector<ConfigEntry>* out,
                        std::string* err) {
  out->clear();
  if (text.find('\0') != std::string::npos) {
    *err = path + ": a NUL byte (not a text file)";
    return false;
  }
  return detail::JsonReader(text, path).Parse(out, err);
}

/// Reads and parses a --config file (at most kMaxConfigBytes, lines of at most 64 KiB; host_io.hpp's input
/// rules). False with *err ("config: cannot open 'x': No such file or directory", "x:3: duplicate key
/// 'nhc'").
inline bool ReadConfigFile(const std::string& path, std::vector<ConfigEntry>* out, std::string* err) {
  std::string e;
  std::FILE* f = OpenInput(path, e);
  if (f == nullptr) {
    *err = "config: " + e;
    return false;
  }
  const InputCloser closer(f);
  LineReader in(f);
  std::string text, line;
  LineReader::Status st;
  while ((st = in.Next(line)) == LineReader::kLine) {
    if (text.size() + line.size() + 1 > kMaxConfigBytes) {
      *err = path + ": larger than " + std::to_string(kMaxConfigBytes) + " bytes (not a config)";
      return false;
    }
    if (in.line_no() > 1) text += '\n';
    text += line;
  }
  if (st == LineReader::kError) {
    *err = path + ": " + in.error();
    return false;
  }
  return ParseConfig(text, path, out, err);
}

}  // namespace tn::host::tools::ins_input
