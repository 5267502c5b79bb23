#include "host_sim/recording_io.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

#include "host_sim/tools/csv_util.hpp"

namespace tn::host {
namespace {
using drivers::recording::FileHeader;
using drivers::recording::Frame;
using drivers::recording::FrameType;

struct Group {
  FrameType type;
  std::vector<std::string> columns;
};

std::vector<Group> MakeGroups(unsigned array_n) {
  std::vector<Group> g;
  Group arr{FrameType::kAccelArray, {}};
  for (unsigned i = 1; i <= array_n; ++i) {
    for (const char* ax : {"x", "y", "z"}) arr.columns.push_back("a" + std::to_string(i) + ax + "_mps2");
  }
  g.push_back(arr);
  g.push_back({FrameType::kGyro, {"g1_radps", "g2_radps", "g3_radps"}});
  g.push_back({FrameType::kAccelTriad, {"ax_mps2", "ay_mps2", "az_mps2"}});
  g.push_back({FrameType::kMag, {"mx_nt", "my_nt", "mz_nt"}});
  g.push_back({FrameType::kAir, {"static_pa", "diff_pa", "static_temp_c"}});
  g.push_back({FrameType::kHumidity, {"air_temp_c", "rh_pct"}});
  g.push_back({FrameType::kImuTemp, {"imu_temp_c"}});
  return g;
}

// The column groups for 0..kMaxArraySensors array sensors, built once (CsvRow and the parser use them per
// row).
const std::vector<Group>& Groups(unsigned array_n) {
  static const std::vector<std::vector<Group>> all = [] {
    std::vector<std::vector<Group>> v;
    for (unsigned n = 0; n <= drivers::recording::kMaxArraySensors; ++n) v.push_back(MakeGroups(n));
    return v;
  }();
  return all[array_n <= drivers::recording::kMaxArraySensors ? array_n : 0];
}

std::string FormatFloat(float v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(v));
  return buf;
}

std::string QuoteText(const char* text, std::size_t len) {
  std::string s = "\"";
  for (std::size_t i = 0; i < len; ++i) {
    if (text[i] == '"') s += '"';
    s += text[i];
  }
  return s + "\"";
}

// Splits one CSV line with RFC 4180 quoting. Returns false on an unterminated quote.
bool SplitCsv(const std::string& line, std::vector<std::string>& out) {
  out.clear();
  std::string cur;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cur += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cur += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return !quoted;
}

bool ParseUnsigned(const std::string& s, unsigned long long max, unsigned long long& v) {
  if (s.empty() || s[0] == '-' || s[0] == '+') return false;
  errno = 0;
  char* end = nullptr;
  v = std::strtoull(s.c_str(), &end, 10);
  return errno == 0 && end && *end == '\0' && v <= max;
}

// A decimal number (no hex, no nan/inf) that fits a float.
bool ParseFloat(const std::string& s, float& v) {
  double d = 0.0;
  if (!tn::host::tools::csv::ParseDecimal(s.c_str(), &d) || std::fabs(d) > 3.4028234663852886e38)
    return false;
  v = static_cast<float>(d);
  return true;
}

bool FrameTypeFromName(const std::string& name, FrameType& t) {
  for (std::uint8_t i = 1; i <= 9; ++i) {
    if (name == drivers::recording::TypeName(static_cast<FrameType>(i))) {
      t = static_cast<FrameType>(i);
      return true;
    }
  }
  return false;
}

}  // namespace

drivers::recording::HeaderError DecodeOrRepairHeader(std::uint8_t* data, std::size_t len, FileHeader& h,
                                                     int& repaired_bits) {
  repaired_bits = 0;
  const drivers::recording::HeaderError he = drivers::recording::DecodeHeader(data, len, h);
  if (he == drivers::recording::HeaderError::kOk || he == drivers::recording::HeaderError::kTooShort)
    return he;
  if (drivers::recording::MagicDistance(data) > 2) return he;  // not a damaged tetranav header: do not guess
  const int fixed = drivers::recording::RepairHeader(data);
  if (fixed == 0) return he;
  repaired_bits = fixed;
  return drivers::recording::DecodeHeader(data, len, h);
}

namespace {
constexpr std::size_t kReadBlock = 64 * 1024;

std::string HeaderMessage(drivers::recording::HeaderError he) {
  std::string m = drivers::recording::ToString(he);
  if (he == drivers::recording::HeaderError::kBadCrc ||
      he == drivers::recording::HeaderError::kUnsupportedVersion ||
      he == drivers::recording::HeaderError::kBadMagic || he == drivers::recording::HeaderError::kBadField) {
    m += " (more than two damaged bits, or not a tetranav recording)";
  }
  return m;
}
}  // namespace

bool RecordingReader::Fill() {
  if (eof_) return false;
  if (pos_ > 0) {
    std::memmove(buf_.data(), buf_.data() + pos_, len_ - pos_);
    base_ += pos_;
    len_ -= pos_;
    pos_ = 0;
  }
  if (len_ == buf_.size()) return true;
  errno = 0;
  const std::size_t n = std::fread(buf_.data() + len_, 1, buf_.size() - len_, f_);
  len_ += n;
  if (n == 0) {
    if (std::ferror(f_)) {
      error_ = "read error on '" + path_ + "': " + std::strerror(errno ? errno : EIO);
      return false;
    }
    eof_ = true;
  }
  return true;
}

bool RecordingReader::Open(const std::string& path, std::string& error, bool regular_only) {
  path_ = path;
  f_ = regular_only ? OpenRegularInput(path, error) : OpenInput(path, error);
  if (f_ == nullptr) return false;
  buf_.assign(kReadBlock, 0);
  while (len_ < drivers::recording::kHeaderSize && !eof_) {
    if (!Fill()) {
      error = error_;
      return false;
    }
  }
  if (len_ == 0) {
    error = "'" + path + "' is empty (no recording header)";
    return false;
  }
  const drivers::recording::HeaderError he = DecodeOrRepairHeader(buf_.data(), len_, header_, repaired_bits_);
  if (he != drivers::recording::HeaderError::kOk) {
    error = HeaderMessage(he);
    return false;
  }
  pos_ = drivers::recording::kHeaderSize;
  return true;
}

RecordingReader::Status RecordingReader::Next(Frame& f) {
  if (!error_.empty()) return kError;
  for (;;) {
    std::size_t pos = pos_;
    if (drivers::recording::NextFrame(buf_.data(), len_, pos, eof_, f, stats_)) {
      const std::size_t size = drivers::recording::kFrameHeadSize + f.text_len + 4u * f.value_count +
                               drivers::recording::kFrameCrcSize;
      frame_offset_ = base_ + pos - size;
      pos_ = pos;
      return kFrame;
    }
    pos_ = pos;
    if (eof_) return kEnd;
    if (!Fill()) return kError;
  }
}

bool ParseRecording(const std::vector<std::uint8_t>& bytes, Recording& rec, std::string& error) {
  Recording r;
  std::vector<std::uint8_t> copy(
      bytes.begin(),
      bytes.begin() + static_cast<std::ptrdiff_t>(std::min(bytes.size(), drivers::recording::kHeaderSize)));
  int repaired = 0;
  const drivers::recording::HeaderError he =
      DecodeOrRepairHeader(copy.data(), copy.size(), r.header, repaired);
  if (he != drivers::recording::HeaderError::kOk) {
    error = HeaderMessage(he);
    return false;
  }
  std::size_t pos = drivers::recording::kHeaderSize;
  Frame f;
  while (drivers::recording::NextFrame(bytes.data(), bytes.size(), pos, true, f, r.stats))
    r.frames.push_back(f);
  rec = std::move(r);
  return true;
}

bool ReadRecordingFile(const std::string& path, Recording& rec, std::string& error) {
  RecordingReader reader;
  if (!reader.Open(path, error)) return false;
  Recording r;
  r.header = reader.header();
  Frame f;
  RecordingReader::Status st;
  while ((st = reader.Next(f)) == RecordingReader::kFrame) r.frames.push_back(f);
  if (st == RecordingReader::kError) {
    error = reader.error();
    return false;
  }
  r.stats = reader.stats();
  rec = std::move(r);
  return true;
}

bool RecordingWriter::Open(const std::string& path, const FileHeader& h, std::string& error) {
  frames_ = 0;
  std::uint8_t head[drivers::recording::kHeaderSize];
  if (!drivers::recording::EncodeHeader(h, head, sizeof head)) {
    error = "header encode failed";
    return false;
  }
  if (!out_.Open(path, error, true)) return false;
  if (std::fwrite(head, 1, sizeof head, out_.get()) != sizeof head) {
    error = "cannot write '" + path + "': " + std::strerror(errno);
    out_.Abandon();
    return false;
  }
  return true;
}

bool RecordingWriter::Write(const Frame& f, std::string& error) {
  std::uint8_t buf[drivers::recording::kMaxFrameSize];
  const std::size_t n = drivers::recording::EncodeFrame(f, buf, sizeof buf);
  if (n == 0) {
    error = "frame " + std::to_string(frames_) + " (" + drivers::recording::TypeName(f.type) +
            ") has an invalid payload";
    return false;
  }
  if (out_.get() == nullptr || std::fwrite(buf, 1, n, out_.get()) != n) {
    error = std::string("write error: ") + std::strerror(errno ? errno : EIO);
    return false;
  }
  ++frames_;
  return true;
}

bool RecordingWriter::Commit(std::string& error) { return out_.Commit(error); }

bool SerializeRecording(const Recording& rec, std::vector<std::uint8_t>& out, std::string& error) {
  out.assign(drivers::recording::kHeaderSize, 0);
  if (!drivers::recording::EncodeHeader(rec.header, out.data(), out.size())) {
    error = "header encode failed";
    return false;
  }
  std::uint8_t buf[drivers::recording::kMaxFrameSize];
  for (std::size_t i = 0; i < rec.frames.size(); ++i) {
    const std::size_t n = drivers::recording::EncodeFrame(rec.frames[i], buf, sizeof buf);
    if (n == 0) {
      error = "frame " + std::to_string(i) + " (" + drivers::recording::TypeName(rec.frames[i].type) +
              ") has an invalid payload";
      return false;
    }
    out.insert(out.end(), buf, buf + n);
  }
  return true;
}

bool WriteRecordingFile(const std::string& path, const Recording& rec, std::string& error) {
  RecordingWriter w;
  if (!w.Open(path, rec.header, error)) return false;
  for (const Frame& f : rec.frames) {
    if (!w.Write(f, error)) return false;
  }
  return w.Commit(error);
}

std::string CsvHead(const FileHeader& h) {
  std::ostringstream os;
  os << "# tetranav recording, format version " << h.version << "\n";
  os << "# sensor_set=" << h.sensor_set << "\n";
  os << "# array_sensor_count=" << unsigned{h.array_sensor_count} << "\n";
  os << "# array_cube_side_m=" << FormatFloat(h.array_cube_side_m) << "\n";
  os << "# accel_rate_hz=" << h.accel_rate_hz << "\n";
  os << "# gyro_rate_hz=" << h.gyro_rate_hz << "\n";
  os << "# mag_rate_hz=" << h.mag_rate_hz << "\n";
  os << "# air_rate_hz=" << h.air_rate_hz << "\n";
  os << "# gps_baud=" << h.gps_baud << "\n";
  os << "# calibration_id=" << h.calibration_id << "\n";
  os << "# start_unix_s=" << h.start_unix_s << "\n";
  os << "# description=" << std::string(h.description, strnlen(h.description, sizeof h.description)) << "\n";
  os << "t_s,sensor";
  for (const Group& g : Groups(h.array_sensor_count)) {
    for (const std::string& c : g.columns) os << ',' << c;
  }
  os << ",text\n";
  return os.str();
}

std::string CsvRow(const Frame& f, unsigned array_sensor_count) {
  std::string row;
  char tbuf[48];
  std::snprintf(tbuf, sizeof tbuf, "%llu.%06llu,", static_cast<unsigned long long>(f.t_us / 1000000u),
                static_cast<unsigned long long>(f.t_us % 1000000u));
  row += tbuf;
  row += drivers::recording::TypeName(f.type);
  for (const Group& g : Groups(array_sensor_count)) {
    for (std::size_t c = 0; c < g.columns.size(); ++c) {
      row += ',';
      if (g.type == f.type && c < f.value_count) row += FormatFloat(f.values[c]);
    }
  }
  row += ',';
  if (f.text_len > 0) row += QuoteText(f.text, f.text_len);
  row += '\n';
  return row;
}

std::string RecordingToCsv(const Recording& rec) {
  std::string out = CsvHead(rec.header);
  for (const Frame& f : rec.frames) out += CsvRow(f, rec.header.array_sensor_count);
  return out;
}

namespace {

// One "# key=value" line into the header. "" or why it is refused.
std::string ApplyMetadata(const std::string& line, FileHeader& h) {
  const std::size_t eq = line.find('=');
  if (eq == std::string::npos) return std::string();  // a comment, such as the first line
  if (line.size() < 2 || line[1] != ' ' || eq < 2) return "metadata must read '# key=value'";
  const std::string key = line.substr(2, eq - 2);
  const std::string val = line.substr(eq + 1);
  unsigned long long u = 0;
  float fv = 0.0f;
  if (key == "description") {
    std::memset(h.description, 0, sizeof h.description);
    std::memcpy(h.description, val.data(), std::min(val.size(), sizeof h.description - 1));
    return std::string();
  }
  if (key == "array_cube_side_m") {
    if (!ParseFloat(val, fv) || !(fv >= 0.0f && fv < 10.0f)) return "bad array_cube_side_m";
    h.array_cube_side_m = fv;
    return std::string();
  }
  const bool is32 =
      key == "sensor_set" || key == "gps_baud" || key == "calibration_id" || key == "start_unix_s";
  const unsigned long long max = key == "array_sensor_count" ? drivers::recording::kMaxArraySensors
                                 : is32                      ? 0xFFFFFFFFull
                                                             : 0xFFFFull;
  if (!ParseUnsigned(val, max, u)) return "bad value for " + key;
  if (key == "sensor_set")
    h.sensor_set = static_cast<std::uint32_t>(u);
  else if (key == "array_sensor_count")
    h.array_sensor_count = static_cast<std::uint8_t>(u);
  else if (key == "accel_rate_hz")
    h.accel_rate_hz = static_cast<std::uint16_t>(u);
  else if (key == "gyro_rate_hz")
    h.gyro_rate_hz = static_cast<std::uint16_t>(u);
  else if (key == "mag_rate_hz")
    h.mag_rate_hz = static_cast<std::uint16_t>(u);
  else if (key == "air_rate_hz")
    h.air_rate_hz = static_cast<std::uint16_t>(u);
  else if (key == "gps_baud")
    h.gps_baud = static_cast<std::uint32_t>(u);
  else if (key == "calibration_id")
    h.calibration_id = static_cast<std::uint32_t>(u);
  else if (key == "start_unix_s")
    h.start_unix_s = static_cast<std::uint32_t>(u);
  else
    return "unknown metadata key '" + key + "'";
  return std::string();
}

// The column names of format version 1 for a header's array size.
std::vector<std::string> ExpectedColumns(unsigned array_sensor_count) {
  std::vector<std::string> expected{"t_s", "sensor"};
  for (const Group& g : Groups(array_sensor_count)) {
    expected.insert(expected.end(), g.columns.begin(), g.columns.end());
  }
  expected.push_back("text");
  return expected;
}

// Time: seconds with up to 6 decimals, parsed exactly as integer microseconds. False if malformed.
bool ParseTimeUs(const std::string& ts, std::uint64_t* t_us) {
  const std::size_t dot = ts.find('.');
  unsigned long long sec = 0, frac = 0;
  std::string frac_s = dot == std::string::npos ? "0" : ts.substr(dot + 1);
  if (frac_s.empty() || frac_s.size() > 6) return false;
  while (frac_s.size() < 6) frac_s += '0';
  if (!ParseUnsigned(ts.substr(0, dot), 18446744073709ull, sec) || !ParseUnsigned(frac_s, 999999, frac)) {
    return false;
  }
  *t_us = sec * 1000000ull + frac;
  return true;
}

// One data row's cells (as many as the column names) into a frame. "" or why it is refused.
std::string FrameFromCells(const std::vector<std::string>& cells, unsigned array_sensor_count, Frame& f) {
  f = Frame{};
  if (!ParseTimeUs(cells[0], &f.t_us)) return "bad t_s";
  if (!FrameTypeFromName(cells[1], f.type)) return "unknown sensor '" + cells[1] + "'";
  std::size_t col = 2;
  for (const Group& g : Groups(array_sensor_count)) {
    for (std::size_t c = 0; c < g.columns.size(); ++c, ++col) {
      if (cells[col].empty()) continue;
      if (g.type != f.type) return "value in column " + g.columns[c] + " for a " + cells[1] + " row";
      float v = 0.0f;
      if (!ParseFloat(cells[col], v)) return "bad number in column " + g.columns[c];
      if (c != f.value_count) return "missing value before column " + g.columns[c];
      f.values[f.value_count++] = v;
    }
  }
  const std::string& text = cells[col];
  if (text.size() > drivers::recording::kMaxPayload) return "text longer than 128 bytes";
  f.text_len = static_cast<std::uint8_t>(text.size());
  std::memcpy(f.text, text.data(), text.size());
  std::uint8_t probe[drivers::recording::kMaxFrameSize];
  if (drivers::recording::EncodeFrame(f, probe, sizeof probe) == 0) return "row does not form a valid frame";
  return std::string();
}

}  // namespace

bool CsvRecordingParser::Line(const std::string& line_in, Frame& f, bool* have_frame, std::string& error) {
  ++line_no_;
  *have_frame = false;
  auto fail = [&](const std::string& why) {
    error = "line " + std::to_string(line_no_) + ": " + why;
    return false;
  };
  std::string line = line_in;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line.empty()) return true;
  if (line.find('\0') != std::string::npos) return fail("NUL byte (not a text CSV)");
  if (line[0] == '#') {
    if (have_names_) return fail("'#' line after the column names");
    const std::string why = ApplyMetadata(line, header_);
    return why.empty() || fail(why);
  }
  if (!SplitCsv(line, cells_)) return fail("unterminated quote");
  if (!have_names_) {
    names_ = cells_;
    if (names_ != ExpectedColumns(header_.array_sensor_count))
      return fail("column names do not match format version 1 for this header");
    have_names_ = true;
    return true;
  }
  if (cells_.size() != names_.size()) return fail("expected " + std::to_string(names_.size()) + " cells");
  const std::string why = FrameFromCells(cells_, header_.array_sensor_count, f);
  if (!why.empty()) return fail(why);
  *have_frame = true;
  return true;
}

bool CsvToRecording(const std::string& csv, Recording& rec, std::string& error) {
  Recording r;
  CsvRecordingParser parser;
  std::istringstream is(csv);
  std::string line;
  Frame f;
  bool have_frame = false;
  while (std::getline(is, line)) {
    if (!parser.Line(line, f, &have_frame, error)) return false;
    if (have_frame) r.frames.push_back(f);
  }
  if (!parser.have_names()) {
    error = "no column-name line";
    return false;
  }
  r.header = parser.header();
  rec = std::move(r);
  return true;
}

}  // namespace tn::host
