// The numbers of one key in the JSON the tools print (and in the reference files beside the test data):
// enough of a reader for flat objects and nested arrays of numbers, so the tests need no JSON library.
#pragma once

#include <cstddef>
#include <cstdlib>
#include <string>
#include <vector>

namespace tn::test {

/// The first `count` numbers after `"key":` (blanks allowed before the colon), searching from *pos (0 when
/// null); *pos is advanced past them. Fewer when the text ends first, none when the key is missing.
inline std::vector<double> JsonNumbers(const std::string& text, const std::string& key, int count,
                                       std::size_t* pos = nullptr) {
  std::vector<double> v;
  const std::string quoted = "\"" + key + "\"";
  std::size_t at = pos != nullptr ? *pos : 0;
  for (;;) {
    at = text.find(quoted, at);
    if (at == std::string::npos) return v;
    at += quoted.size();
    while (at < text.size() && (text[at] == ' ' || text[at] == '\t')) ++at;
    if (at < text.size() && text[at] == ':') break;
  }
  const char* b = text.c_str();
  const char* p = b + at + 1;
  while (static_cast<int>(v.size()) < count && *p) {
    if ((*p >= '0' && *p <= '9') || *p == '-' || *p == '.') {
      char* end = nullptr;
      v.push_back(std::strtod(p, &end));
      p = end;
    } else {
      ++p;
    }
  }
  if (pos != nullptr) *pos = static_cast<std::size_t>(p - b);
  return v;
}

}  // namespace tn::test
