// JSON text for the host tools' --json outputs and meta files: one quoting rule everywhere.
#pragma once

#include <cstdio>
#include <string>

namespace tn::host {

/// `s` as a JSON string literal: quotes, backslashes and control characters escaped (\uXXXX); other bytes as
/// they are (UTF-8 passes through).
inline std::string JsonString(const std::string& s) {
  std::string o = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      o += '\\';
      o += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
      o += b;
    } else {
      o += c;
    }
  }
  return o + "\"";
}

}  // namespace tn::host
