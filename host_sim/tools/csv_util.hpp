// Number and CSV helpers shared by every tnav subcommand and tetranav-sim (arguments:
// host_sim/tools/args.hpp).
#pragma once

#include <Eigen/Core>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "host_sim/host_io.hpp"
#include "math/numeric.hpp"

namespace tn::host::tools::csv {

/// Strict decimal number, the one rule of every tnav argument and CSV cell: [+-] digits [. digits]
/// [e|E [+-] digits] (".5" and "5." allowed), nothing before or after. Hex ("0x10"), "inf", "nan", blanks
/// and trailing text are refused, as is a value that overflows a double.
inline bool ParseDecimal(const char* s, double* out) {
  const char* p = s;
  if (*p == '+' || *p == '-') ++p;
  std::size_t digits = 0;
  while (*p >= '0' && *p <= '9') ++p, ++digits;
  if (*p == '.') {
    ++p;
    while (*p >= '0' && *p <= '9') ++p, ++digits;
  }
  if (digits == 0) return false;
  if (*p == 'e' || *p == 'E') {
    ++p;
    if (*p == '+' || *p == '-') ++p;
    if (!(*p >= '0' && *p <= '9')) return false;
    while (*p >= '0' && *p <= '9') ++p;
  }
  if (*p != '\0') return false;
  // The syntax is checked above; from_chars (correctly rounded, like strtod) is the fast path, strtod the
  // path for what it reports out of range (an underflow is accepted as strtod gives it, an overflow refused).
  const char* first = *s == '+' ? s + 1 : s;
  double fast = 0;
  const std::from_chars_result r = std::from_chars(first, p, fast);
  if (r.ec == std::errc() && r.ptr == p) {
    *out = fast;
    return true;
  }
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(s, &end);
  if (end != p || !std::isfinite(v) || (errno == ERANGE && std::fabs(v) > 1.0)) return false;
  *out = v;
  return true;
}

/// One CSV cell as a number: ParseDecimal with surrounding blanks (and a CR) allowed.
inline bool ParseNumber(const std::string& s, double* out) {
  if (s.find('\0') != std::string::npos) return false;  // "1\0x" is not the number 1
  std::size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r')) --e;
  return ParseDecimal(s.substr(b, e - b).c_str(), out);
}

/// Finite check for results: a tool prints no NaN or infinity as if it were a value (math/numeric.hpp).
using tn::math::AllFinite;

/// Splits one CSV line at commas (no quoting), trimming blanks and CR; a trailing comma gives an empty cell.
inline std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::stringstream ss(line);
  while (std::getline(ss, cell, ',')) {
    while (!cell.empty() && (cell.back() == '\r' || cell.back() == ' ')) cell.pop_back();
    std::size_t b = 0;
    while (b < cell.size() && cell[b] == ' ') ++b;
    out.push_back(cell.substr(b));
  }
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

/// Splits a headerless line (x y z, Magneto / MotionCal style) at blanks, tabs or commas; empty cells are
/// skipped.
inline std::vector<std::string> SplitLoose(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  for (char c : line) {
    if (c == ' ' || c == '\t' || c == ',' || c == '\r') {
      if (!cell.empty()) out.push_back(cell);
      cell.clear();
    } else {
      cell += c;
    }
  }
  if (!cell.empty()) out.push_back(cell);
  return out;
}

}  // namespace tn::host::tools::csv
