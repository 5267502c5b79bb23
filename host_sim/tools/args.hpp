// Command-line parsing for every tnav subcommand and tetranav-sim, with one set of rules (tested once, in
// tests/host_sim/tools/test_tnav_args.cpp):
//   - `--help` / `-h` anywhere: Parse() returns kHelp (the caller prints its usage to stdout and exits 0);
//   - an unknown option, a missing value, an option given twice, a value that is not a strict decimal number
//     (csv::ParseDecimal: no hex, no nan/inf, no trailing text) or is out of its range: one line
//     "<tool>: error: <why>" on stderr and kError (the caller exits 2, "bad arguments");
//   - a value may start with '-' (`--lat-deg -33`); a lone "-" is a positional (stdin/stdout).
//
//   tn::host::tools::args::Parser p("tnav air");
//   p.Number("--static-pa", &pa, 0.0, 1e7).Flag("--json", &json).Positional(&files, 1);
//   if (const int rc = p.Run(argc, argv, 1, Usage); rc >= 0) return rc;   // --help: 0, bad arguments: 2
#pragma once

#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "host_sim/tools/csv_util.hpp"

namespace tn::host::tools::args {

class Parser {
 public:
  enum Result { kOk, kHelp, kError };
  /// `tool` prefixes every message ("tnav air" -> "tnav air: error: ...").
  explicit Parser(std::string tool) : tool_(std::move(tool)) {}

  /// An option without a value.
  Parser& Flag(const char* name, bool* out) {
    return Add(name, false, [out](const char*, std::string&) {
      *out = true;
      return true;
    });
  }
  /// A number in [lo, hi] (inclusive; `lo_open`: lo itself excluded). `given` (optional) is set when present.
  Parser& Number(const char* name, double* out, double lo, double hi, bool* given = nullptr,
                 bool lo_open = false) {
    return Add(name, true, [=](const char* v, std::string& why) {
      double x = 0;
      if (!tn::host::tools::csv::ParseDecimal(v, &x)) {
        why = std::string("'") + v + "' is not a decimal number";
        return false;
      }
      if (x < lo || x > hi || (lo_open && x == lo)) {
        why = std::string("'") + v + "' is outside " + (lo_open ? "(" : "[") + Fmt(lo) + ", " + Fmt(hi) + "]";
        return false;
      }
      *out = x;
      if (given) *given = true;
      return true;
    });
  }
  /// A whole number in [lo, hi] (written as a decimal integer: "12", not "12.0" or "1e3").
  Parser& Integer(const char* name, long long* out, long long lo, long long hi, bool* given = nullptr) {
    return Add(name, true, [=](const char* v, std::string& why) {
      double x = 0;
      const char* p = v;
      if (*p == '+' || *p == '-') ++p;
      bool digits_only = *p != '\0';
      for (; *p; ++p) digits_only = digits_only && *p >= '0' && *p <= '9';
      if (!digits_only || !tn::host::tools::csv::ParseDecimal(v, &x) || x < static_cast<double>(lo) ||
          x > static_cast<double>(hi)) {
        why = std::string("'") + v + "' is not a whole number in [" + std::to_string(lo) + ", " +
              std::to_string(hi) + "]";
        return false;
      }
      *out = static_cast<long long>(x);
      if (given) *given = true;
      return true;
    });
  }
  /// A text value (file name, mode). An empty value is refused.
  Parser& Text(const char* name, std::string* out, bool* given = nullptr) {
    return Add(name, true, [=](const char* v, std::string& why) {
      if (*v == '\0') {
        why = "empty value";
        return false;
      }
      *out = v;
      if (given) *given = true;
      return true;
    });
  }
  /// A value checked by `fn` (which sets `why` when it refuses).
  Parser& Custom(const char* name, std::function<bool(const char* value, std::string& why)> fn) {
    return Add(name, true, std::move(fn));
  }
  /// Arguments that are not options, at most `max` of them.
  Parser& Positional(std::vector<std::string>* out, std::size_t max) {
    positional_ = out;
    max_positional_ = max;
    return *this;
  }

  Result Parse(int argc, char** argv, int first = 1) {
    for (int i = first; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--help" || a == "-h") return kHelp;
    }
    for (int i = first; i < argc; ++i) {
      const std::string a = argv[i];
      if (a.size() > 1 && a[0] == '-') {
        Option* o = Find(a);
        if (o == nullptr) return Fail("unknown option '" + a + "'");
        if (o->seen) return Fail("option " + a + " given twice");
        o->seen = true;
        const char* v = "";
        if (o->takes_value) {
          if (i + 1 >= argc) return Fail("option " + a + " needs a value");
          v = argv[++i];
        }
        std::string why;
        if (!o->apply(v, why)) return Fail(a + ": " + why);
        continue;
      }
      if (positional_ == nullptr || positional_->size() >= max_positional_) {
        return Fail("unexpected argument '" + a + "'");
      }
      positional_->push_back(a);
    }
    return kOk;
  }

  /// Parse() for a tool's main: returns -1 to go on, or the exit code to return at once: 0 after printing
  /// `usage` to stdout for --help, 2 after the one-line error.
  int Run(int argc, char** argv, int first, const std::function<void(std::FILE*)>& usage) {
    switch (Parse(argc, argv, first)) {
      case kHelp:
        usage(stdout);
        return 0;
      case kError:
        return 2;
      case kOk:
        break;
    }
    return -1;
  }

  /// Prints "<tool>: error: msg" and returns 2 (for checks after Parse, e.g. a required option missing).
  int Error(const std::string& msg) const {
    std::fprintf(stderr, "%s: error: %s\n", tool_.c_str(), msg.c_str());
    return 2;
  }
  bool Seen(const char* name) const {
    for (const Option& o : options_) {
      if (o.name == name) return o.seen;
    }
    return false;
  }

 private:
  struct Option {
    std::string name;
    bool takes_value;
    std::function<bool(const char*, std::string&)> apply;
    bool seen = false;
  };
  static std::string Fmt(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", v);
    return b;
  }
  Parser& Add(const char* name, bool takes_value, std::function<bool(const char*, std::string&)> fn) {
    options_.push_back(Option{name, takes_value, std::move(fn)});
    return *this;
  }
  Option* Find(const std::string& name) {
    for (Option& o : options_) {
      if (o.name == name) return &o;
    }
    return nullptr;
  }
  Result Fail(const std::string& msg) const {
    Error(msg);
    return kError;
  }

  std::string tool_;
  std::vector<Option> options_;
  std::vector<std::string>* positional_ = nullptr;
  std::size_t max_positional_ = 0;
};

}  // namespace tn::host::tools::args
