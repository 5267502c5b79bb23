// tnav ins, loading: the option values and the text readers (IMU, GNSS, magnetometer, barometer, outage
// windows). Streaming: one row at a time, bounded lines (host_sim/host_io.hpp); every bad row names its file
// and line. The engine (tnav_ins_engine.hpp) reads through these; the outputs are tnav_ins_write.hpp's.
#pragma once

#include <sys/stat.h>

#include <cstdio>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "host_sim/host_io.hpp"
#include "host_sim/tools/csv_util.hpp"
#include "host_sim/tools/tnav_ins_input.hpp"

namespace tn::host::tools::ins_io {

namespace input = tn::host::tools::ins_input;

using Options = std::map<std::string, std::string>;

inline int ArgError(const std::string& msg) {
  std::fprintf(stderr, "tnav ins: error: %s\n", msg.c_str());
  return 2;
}

// The one number rule of every tnav option (csv::ParseDecimal: no hex, no inf or nan, no trailing text).
inline bool ParseDouble(const std::string& s, double* v) {
  return s.find('\0') == std::string::npos && tn::host::tools::csv::ParseDecimal(s.c_str(), v);
}

// "a" or "a,b,c" -> n numbers (a single number is repeated when n == 3 and allow_scalar).
inline bool ParseList(const std::string& s, int n, double* out, bool allow_scalar) {
  std::vector<double> v;
  size_t pos = 0;
  while (true) {
    const size_t c = s.find(',', pos);
    double x;
    if (!ParseDouble(s.substr(pos, c == std::string::npos ? std::string::npos : c - pos), &x)) return false;
    v.push_back(x);
    if (c == std::string::npos) break;
    pos = c + 1;
  }
  if (static_cast<int>(v.size()) == n) {
    for (int i = 0; i < n; ++i) out[i] = v[static_cast<size_t>(i)];
    return true;
  }
  if (allow_scalar && v.size() == 1) {
    for (int i = 0; i < n; ++i) out[i] = v[0];
    return true;
  }
  return false;
}

// ------------------------------------------------------------------------------------------------ text input
// Streams a whitespace/comma separated numeric text file (host_io.hpp's input rules and bounded lines),
// checking column counts and finiteness (input::ParseRow) and each row's time (input::CheckTime).
class TableReader {
 public:
  TableReader() = default;
  TableReader(const TableReader&) = delete;
  TableReader& operator=(const TableReader&) = delete;
  ~TableReader() { tn::host::CloseInput(f_); }
  /// Opens `path`; false with *err ("IMU: cannot open 'x': No such file or directory", "IMU: 'x' is a
  /// directory, not a file").
  bool Open(const std::string& path, const char* what, std::string* err, bool allow_nan = false) {
    path_ = path;
    what_ = what;
    allow_nan_ = allow_nan;
    std::string e;
    f_ = tn::host::OpenInput(path, e);
    if (f_ == nullptr) {
      *err = std::string(what) + ": " + e;
      return false;
    }
    struct stat st {};
    if (::fstat(::fileno(f_), &st) == 0 && S_ISREG(st.st_mode)) size_bytes_ = static_cast<double>(st.st_size);
    lines_ = tn::host::LineReader(f_);
    return true;
  }
  // Reads the next data row; false at the end or on error (then error() is non-empty).
  bool Next(std::vector<double>* v) {
    std::string& line = line_;  // members: no allocation per row
    std::string& why = why_;
    tn::host::LineReader::Status st;
    while ((st = lines_.Next(line)) == tn::host::LineReader::kLine) {
      const input::RowStatus r = input::ParseRow(line, v, &why, allow_nan_);
      if (r == input::RowStatus::kSkip) continue;
      if (r == input::RowStatus::kBad) {
        set_error(why);
        return false;
      }
      if (!v->empty() && !(why = input::CheckTime((*v)[0])).empty()) {
        set_error(why);
        return false;
      }
      return true;
    }
    if (st == tn::host::LineReader::kError) error_ = path_ + ": " + lines_.error();
    return false;
  }
  std::string Where() const { return path_ + ":" + std::to_string(lines_.line_no()) + ": "; }
  const std::string& error() const { return error_; }
  void set_error(const std::string& e) { error_ = Where() + e; }
  double progress() const {
    return size_bytes_ > 0 ? static_cast<double>(lines_.bytes()) / size_bytes_ : 0.0;
  }
  const char* what() const { return what_; }

 private:
  std::FILE* f_ = nullptr;
  tn::host::LineReader lines_{nullptr};
  std::string line_, why_;
  std::string path_;
  const char* what_ = "";
  bool allow_nan_ = false;
  std::string error_;
  double size_bytes_ = 0;
};

// One auxiliary stream (GNSS, mag, baro) with one row of look-ahead and its checks.
struct AuxStream {
  TableReader reader;
  bool open = false;
  bool have = false;
  std::vector<double> row;
  double last_t_s = -1e300;
  int cols_a = 0, cols_b = 0;  // accepted column counts
  bool Advance() {
    have = false;
    if (!reader.Next(&row)) return reader.error().empty();
    if (static_cast<int>(row.size()) != cols_a && static_cast<int>(row.size()) != cols_b) {
      reader.set_error("expected " + std::to_string(cols_a) +
                       (cols_b != cols_a ? " or " + std::to_string(cols_b) : std::string()) +
                       " columns, got " + std::to_string(row.size()));
      return false;
    }
    if (!(row[0] > last_t_s)) {
      reader.set_error(row[0] == last_t_s ? "repeated time " : "time goes backwards ");
      return false;
    }
    last_t_s = row[0];
    have = true;
    return true;
  }
};

struct Outages {
  std::vector<std::pair<double, double>> windows;  // a few lines: the list is small by nature
  bool Inside(double t) const {
    for (const auto& w : windows) {
      if (t >= w.first && t <= w.second) return true;
    }
    return false;
  }
};

inline bool ReadOutages(const std::string& path, Outages* o, std::string* err) {
  TableReader r;
  if (!r.Open(path, "outages", err)) return false;
  std::vector<double> v;
  while (r.Next(&v)) {
    if (v.size() != 2 || !(v[1] > v[0])) {
      *err = r.Where() + "expected 'start_s end_s' with end > start";
      return false;
    }
    o->windows.emplace_back(v[0], v[1]);
  }
  if (!r.error().empty()) {
    *err = r.error();
    return false;
  }
  return true;
}

}  // namespace tn::host::tools::ins_io
