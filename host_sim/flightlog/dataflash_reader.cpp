// ArduPilot DataFlash reader (dataflash_reader.hpp): the message layer (binary and text) and the mapping of
// the sensor and onboard-solution messages to flight-log records.
#include "host_sim/flightlog/dataflash_reader.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>

#include "math/units.hpp"

namespace tn::flightlog {
namespace {

constexpr std::uint8_t kHead0 = 0xA3, kHead1 = 0x95;
constexpr std::uint8_t kFmtType = 128;
constexpr int kFmtLength = 89;  // 3 + 1 + 1 + 4 + 16 + 64
constexpr std::size_t kBufferBytes = 1u << 16;
constexpr std::size_t kMaxTextLine = 4096;
constexpr int kArrayLen = 32;  // 'a': int16[32]

// Stored size of one format character (0: not a format character).
int CharSize(char c) {
  switch (c) {
    case 'b':
    case 'B':
    case 'M':
      return 1;
    case 'h':
    case 'H':
    case 'c':
    case 'C':
      return 2;
    case 'i':
    case 'I':
    case 'f':
    case 'e':
    case 'E':
    case 'L':
    case 'n':
      return 4;
    case 'd':
    case 'q':
    case 'Q':
      return 8;
    case 'N':
      return 16;
    case 'Z':
      return 64;
    case 'a':
      return 2 * kArrayLen;
    default:
      return 0;
  }
}

// The scale a format character carries itself (c C e E: hundredths, L: 1e-7 degrees); 0 when none.
double CharScale(char c) {
  switch (c) {
    case 'c':
    case 'C':
    case 'e':
    case 'E':
      return 0.01;
    case 'L':
      return 1e-7;
    default:
      return 0.0;
  }
}

bool IsText(char c) { return c == 'n' || c == 'N' || c == 'Z'; }

std::uint64_t Le(const std::uint8_t* p, int n) {
  std::uint64_t v = 0;
  for (int i = n - 1; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

double DecodeNumber(char c, const std::uint8_t* p) {
  switch (c) {
    case 'b':
      return static_cast<double>(static_cast<std::int8_t>(p[0]));
    case 'B':
    case 'M':
      return static_cast<double>(p[0]);
    case 'h':
    case 'c':
      return static_cast<double>(static_cast<std::int16_t>(Le(p, 2)));
    case 'H':
    case 'C':
      return static_cast<double>(static_cast<std::uint16_t>(Le(p, 2)));
    case 'i':
    case 'e':
    case 'L':
      return static_cast<double>(static_cast<std::int32_t>(Le(p, 4)));
    case 'I':
    case 'E':
      return static_cast<double>(static_cast<std::uint32_t>(Le(p, 4)));
    case 'q':
      return static_cast<double>(static_cast<std::int64_t>(Le(p, 8)));
    case 'Q':
      return static_cast<double>(Le(p, 8));
    case 'f': {
      const std::uint32_t u = static_cast<std::uint32_t>(Le(p, 4));
      float v;
      std::memcpy(&v, &u, sizeof v);
      return static_cast<double>(v);
    }
    case 'd': {
      const std::uint64_t u = Le(p, 8);
      double v;
      std::memcpy(&v, &u, sizeof v);
      return v;
    }
    default:
      return kAbsent;
  }
}

// Copies at most n bytes of a fixed-width text field and terminates it (fields are NUL padded, not
// terminated).
void CopyText(char* dst, const char* src, std::size_t n) {
  std::size_t k = 0;
  while (k < n && src[k] != '\0') {
    dst[k] = src[k];
    ++k;
  }
  dst[k] = '\0';
}

std::string Offset(std::uint64_t at) { return "byte " + std::to_string(at) + ": "; }

// The message layer: definitions, the read buffer and the error accounting.
class Decoder {
 public:
  Decoder(std::FILE* f, DfVisitor& visitor, ReadReport& report) : f_(f), visitor_(visitor), report_(report) {
    DfFormat& fmt = formats_[kFmtType];
    (void)Define(fmt, kFmtType, kFmtLength, "FMT", "BBnNZ", "Type,Length,Name,Format,Columns", nullptr);
  }

  bool Run() {
    report_ = ReadReport{};
    Fill();
    const std::size_t n = end_ - pos_;
    bool text = false;
    std::size_t k = 0;
    if (n >= 3 && buf_[0] == 0xEF && buf_[1] == 0xBB && buf_[2] == 0xBF) k = 3;  // a UTF-8 byte-order mark
    if (n >= k + 4 && std::memcmp(&buf_[k], "FMT,", 4) == 0) text = true;
    report_.format = text ? Format::kDataFlashText : Format::kDataFlashBinary;
    if (text) {
      RunText();
    } else {
      RunBinary();
    }
    report_.bytes = base_ + end_;
    report_.ok = report_.messages > 0;
    if (!report_.ok && report_.first_error.empty()) {
      Error(0, text ? "no message could be decoded" : "not a DataFlash log (no 0xA3 0x95 message head)");
    }
    return report_.ok;
  }

 private:
  void Error(std::uint64_t at, const std::string& why) {
    if (!report_.first_error.empty()) return;
    report_.first_error_offset = at;
    report_.first_error = Offset(at) + why;
  }

  // Moves the unread bytes to the front and reads more; bounded by the buffer whatever the file's size.
  void Fill() {
    if (eof_) return;
    if (pos_ > 0) {
      std::memmove(buf_, buf_ + pos_, end_ - pos_);
      base_ += pos_;
      end_ -= pos_;
      pos_ = 0;
    }
    while (end_ < kBufferBytes && !eof_) {
      const std::size_t got = std::fread(buf_ + end_, 1, kBufferBytes - end_, f_);
      end_ += got;
      if (got == 0) {
        eof_ = true;
        if (std::ferror(f_))
          Error(base_ + end_, std::string("read error: ") + std::strerror(errno ? errno : EIO));
      }
    }
  }

  // A definition from FMT's fields; false (and the type left as it was) when it does not describe `length`.
  bool Define(DfFormat& out, int type, int length, const char* name, const char* format, const char* columns,
              std::string* why) {
    DfFormat d;
    d.type = static_cast<std::uint8_t>(type);
    d.length = static_cast<std::uint8_t>(length);
    CopyText(d.name, name, 4);
    CopyText(d.format, format, 16);
    CopyText(d.columns, columns, 64);
    const auto fail = [&](const std::string& m) {
      if (why != nullptr) *why = m;
      return false;
    };
    if (d.name[0] == '\0') return fail("no name");
    int size = 3, n = 0;
    for (const char* c = d.format; *c; ++c, ++n) {
      const int s = CharSize(*c);
      if (s == 0) return fail(std::string("format character '") + *c + "' is not a DataFlash type");
      d.offset[n] = size - 3;
      size += s;
    }
    d.n_fields = n;
    if (size != length) {
      return fail("format " + std::string(d.format) + " is " + std::to_string(size) + " bytes, FMT says " +
                  std::to_string(length));
    }
    int cols = 0;
    if (d.columns[0] != '\0') {
      char* p = d.columns;
      for (;;) {
        if (cols >= kDfMaxFields) return fail("more columns than format characters");
        d.field[cols++] = p;
        char* comma = std::strchr(p, ',');
        if (comma == nullptr) break;
        *comma = '\0';
        p = comma + 1;
      }
    }
    if (cols != n) {
      return fail(std::to_string(cols) + " column names for " + std::to_string(n) + " format characters");
    }
    for (int k = 0; k < n; ++k) d.unit_id[k] = d.mult_id[k] = '-';
    if (type == kFmtType && (length != kFmtLength || std::strcmp(d.format, "BBnNZ") != 0)) {
      return fail("the definition of FMT itself must stay BBnNZ, 89 bytes");
    }
    d.defined = true;
    // Field pointers point into the copy's own columns buffer.
    out = d;
    for (int k = 0; k < n; ++k) out.field[k] = out.columns + (d.field[k] - d.columns);
    return true;
  }

  // FMT, FMTU, UNIT and MULT take effect before the visitor sees them.
  void Apply(const DfMessage& m, std::uint64_t at) {
    const char* name = m.fmt->name;
    if (std::strcmp(name, "FMT") == 0) {
      const double type = m.value[0], length = m.value[1];
      std::string why;
      if (!(type >= 0 && type <= 255 && length >= 3 && length <= 255) ||
          !Define(formats_[static_cast<int>(type)], static_cast<int>(type), static_cast<int>(length),
                  m.text_value[2], m.text_value[3], m.text_value[4], &why)) {
        ++report_.bad_messages;
        Error(at, "damaged FMT (type " + std::to_string(static_cast<long long>(type)) +
                      "): " + (why.empty() ? "length out of range" : why));
      }
    } else if (std::strcmp(name, "FMTU") == 0) {
      const double type = m.Get("FmtType");
      const char* units = m.Text("UnitIds");
      const char* mults = m.Text("MultIds");
      if (!(type >= 0 && type <= 255)) return;
      DfFormat& d = formats_[static_cast<int>(type)];
      if (!d.defined) return;
      d.has_units = true;
      const std::size_t nu = std::strlen(units), nm = std::strlen(mults);
      for (int k = 0; k < d.n_fields; ++k) {
        d.unit_id[k] = static_cast<std::size_t>(k) < nu ? units[k] : '-';
        d.mult_id[k] = static_cast<std::size_t>(k) < nm ? mults[k] : '-';
      }
    } else if (std::strcmp(name, "UNIT") == 0) {
      const double id = m.Get("Id");
      if (id >= -128 && id <= 255)
        CopyText(unit_labels_[static_cast<std::uint8_t>(static_cast<int>(id))], m.Text("Label"), 64);
    } else if (std::strcmp(name, "MULT") == 0) {
      const double id = m.Get("Id");
      if (id >= -128 && id <= 255)
        multipliers_[static_cast<std::uint8_t>(static_cast<int>(id))] = m.Get("Mult");
    }
  }

  void Deliver(DfMessage& m, std::uint64_t at) {
    m.offset = at;
    m.unit_labels = unit_labels_;
    m.multipliers = multipliers_;
    Apply(m, at);
    ++report_.messages;
    visitor_.OnDfMessage(m);
  }

  // ---------------------------------------------------------------------------------------------- binary
  void RunBinary() {
    bool resyncing = false;  // the bytes before this point were not a message
    for (;;) {
      if (end_ - pos_ < 3 + 255 + 2) Fill();
      const std::size_t avail = end_ - pos_;
      if (avail == 0) break;
      const std::uint64_t at = base_ + pos_;
      const std::uint8_t* p = buf_ + pos_;
      if (avail < 3 || p[0] != kHead0 || p[1] != kHead1) {
        if (avail < 3 && p[0] == kHead0 && (avail == 1 || p[1] == kHead1)) {
          report_.truncated = true;
          Error(at, "the file ends inside a message head");
          report_.skipped_bytes += avail;
          pos_ = end_;
          break;
        }
        if (!resyncing) Error(at, "no message head (0xA3 0x95): bytes skipped to the next message");
        resyncing = true;
        ++report_.skipped_bytes;
        ++pos_;
        continue;
      }
      const DfFormat& fmt = formats_[p[2]];
      if (!fmt.defined) {
        ++report_.unknown_messages;
        Error(at,
              "message type " + std::to_string(p[2]) + " has no FMT definition: skipped to the next message");
        report_.skipped_bytes += 3;
        pos_ += 3;
        resyncing = true;
        continue;
      }
      if (avail < fmt.length) {
        report_.truncated = true;
        Error(at, "the file ends inside a message of type " + std::string(fmt.name) + " (" +
                      std::to_string(avail) + " of " + std::to_string(fmt.length) + " bytes)");
        report_.skipped_bytes += avail;
        pos_ = end_;
        break;
      }
      // Inside garbage a head can be a coincidence: there the message counts only when the next one follows
      // it.
      if (resyncing && avail >= fmt.length + 2u &&
          !(p[fmt.length] == kHead0 && p[fmt.length + 1] == kHead1)) {
        ++report_.skipped_bytes;
        ++pos_;
        continue;
      }
      resyncing = false;
      DfMessage m;
      m.fmt = &fmt;
      DecodeBinary(fmt, p + 3, m);
      Deliver(m, at);
      pos_ += fmt.length;
    }
  }

  void DecodeBinary(const DfFormat& fmt, const std::uint8_t* payload, DfMessage& m) {
    for (int k = 0; k < fmt.n_fields; ++k) {
      const char c = fmt.format[k];
      const std::uint8_t* q = payload + fmt.offset[k];
      m.text_value[k] = "";
      if (IsText(c)) {
        const std::size_t n = static_cast<std::size_t>(CharSize(c));
        CopyText(text_[k], reinterpret_cast<const char*>(q), n);
        m.text_value[k] = text_[k];
        m.value[k] = kAbsent;
      } else if (c == 'a') {
        for (int j = 0; j < kArrayLen; ++j) array_[k][j] = static_cast<std::int16_t>(Le(q + 2 * j, 2));
        m.array_value[k] = array_[k];
        m.value[k] = kAbsent;
      } else {
        const double s = CharScale(c);
        m.value[k] = s != 0.0 ? DecodeNumber(c, q) * s : DecodeNumber(c, q);
      }
    }
  }

  // ------------------------------------------------------------------------------------------------ text
  // Next line into line_ (without its end); false at the end of the input. A line longer than kMaxTextLine is
  // cut there (and reported by the caller as bad).
  bool NextLine(std::uint64_t* at, bool* too_long) {
    line_len_ = 0;
    *too_long = false;
    line_ended_ = false;
    if (pos_ >= end_) Fill();
    if (pos_ >= end_) return false;
    *at = base_ + pos_;
    for (;;) {
      if (pos_ >= end_) {
        Fill();
        if (pos_ >= end_) break;
      }
      const char c = static_cast<char>(buf_[pos_++]);
      if (c == '\n') {
        line_ended_ = true;
        break;
      }
      if (line_len_ < kMaxTextLine) {
        line_[line_len_++] = c;
      } else {
        *too_long = true;
      }
    }
    if (line_len_ > 0 && line_[line_len_ - 1] == '\r') --line_len_;
    line_[line_len_] = '\0';
    return true;
  }

  // Splits line_ at commas (cells trimmed of blanks) into cells_; returns their number (at most kMaxCells).
  static constexpr int kMaxCells = 80;
  int SplitLine() {
    int n = 0;
    char* p = line_;
    for (;;) {
      while (*p == ' ' || *p == '\t') ++p;
      char* comma = std::strchr(p, ',');
      char* e = comma != nullptr ? comma : p + std::strlen(p);
      char* t = e;
      while (t > p && (t[-1] == ' ' || t[-1] == '\t')) --t;
      *t = '\0';
      if (n < kMaxCells) cell_[n++] = p;
      if (comma == nullptr) break;
      p = comma + 1;
    }
    return n;
  }

  static bool ParseCell(const char* s, double* v) {
    const char* e = s + std::strlen(s);
    if (*s == '+') ++s;
    const std::from_chars_result r = std::from_chars(s, e, *v);
    return r.ec == std::errc() && r.ptr == e && s != e;
  }

  const DfFormat* FindByName(const char* name) const {
    for (const DfFormat& d : formats_) {
      if (d.defined && std::strcmp(d.name, name) == 0) return &d;
    }
    return nullptr;
  }

  void RunText() {
    std::uint64_t at = 0;
    bool too_long = false;
    if (end_ >= 3 && buf_[0] == 0xEF && buf_[1] == 0xBB && buf_[2] == 0xBF)
      pos_ = 3;  // UTF-8 byte-order mark
    // Messages by name: the last type found is kept, since a log's lines come in long runs of a few types.
    while (NextLine(&at, &too_long)) {
      if (too_long) {
        ++report_.bad_messages;
        Error(at, "line longer than " + std::to_string(kMaxTextLine) + " bytes");
        report_.skipped_bytes += line_len_;
        continue;
      }
      if (line_len_ == 0) continue;
      const std::size_t raw_len = line_len_;
      if (!line_ended_) {
        // A last line without its line end may be cut anywhere, inside a number too: not decoded.
        report_.truncated = true;
        Error(at, "the file ends inside a line (no line end): the line is not decoded");
        report_.skipped_bytes += raw_len;
        break;
      }
      const int n = SplitLine();
      if (std::strcmp(cell_[0], "FMT") == 0) {
        TextFmt(n, at);
        continue;
      }
      const DfFormat* fmt = FindCached(cell_[0]);
      if (fmt == nullptr) {
        ++report_.unknown_messages;
        Error(at, "message '" + std::string(cell_[0]).substr(0, 16) + "' has no FMT definition");
        report_.skipped_bytes += raw_len;
        continue;
      }
      DfMessage m;
      m.fmt = fmt;
      std::string why;
      if (!DecodeText(*fmt, n, m, &why)) {
        ++report_.bad_messages;
        Error(at, std::string(fmt->name) + ": " + why);
        report_.skipped_bytes += raw_len;
        continue;
      }
      Deliver(m, at);
    }
  }

  const DfFormat* FindCached(const char* name) {
    for (const DfFormat* d : recent_) {
      if (d != nullptr && d->defined && std::strcmp(d->name, name) == 0) return d;
    }
    const DfFormat* d = FindByName(name);
    if (d != nullptr) {
      recent_[recent_next_] = d;
      recent_next_ = (recent_next_ + 1) % kRecent;
    }
    return d;
  }

  // "FMT, type, length, NAME, format, col1,col2,..." (the columns hold commas: everything after the format).
  void TextFmt(int n, std::uint64_t at) {
    double type = 0, length = 0;
    if (n < 5 || !ParseCell(cell_[1], &type) || !ParseCell(cell_[2], &length) ||
        !(type >= 0 && type <= 255) || !(length >= 3 && length <= 255) || type != std::floor(type) ||
        length != std::floor(length)) {
      ++report_.bad_messages;
      Error(at, "damaged FMT line");
      return;
    }
    char columns[65] = {};
    std::size_t used = 0;
    for (int k = 5; k < n; ++k) {
      const std::size_t len = std::strlen(cell_[k]);
      if (used + len + 1 > 64) {
        used = 65;
        break;
      }
      if (k > 5) columns[used++] = ',';
      std::memcpy(columns + used, cell_[k], len);
      used += len;
    }
    std::string why = used > 64 ? "columns longer than 64 characters" : "";
    const int t = static_cast<int>(type);
    if (!why.empty() || std::strlen(cell_[3]) > 4 || std::strlen(cell_[4]) > 16 ||
        !Define(formats_[t], t, static_cast<int>(length), cell_[3], cell_[4], columns, &why)) {
      ++report_.bad_messages;
      Error(at, "damaged FMT (type " + std::to_string(t) +
                    "): " + (why.empty() ? "name or format too long" : why));
      return;
    }
    for (const DfFormat*& d : recent_) d = nullptr;  // a redefinition may rename a type
    // The FMT line is a message of its own, as in a binary log.
    DfMessage m;
    m.fmt = &formats_[kFmtType];
    m.value[0] = type;
    m.value[1] = length;
    m.value[2] = m.value[3] = m.value[4] = kAbsent;
    CopyText(text_[2], formats_[t].name, 4);
    CopyText(text_[3], formats_[t].format, 16);
    CopyText(text_[4], columns, 64);
    m.text_value[0] = m.text_value[1] = "";
    m.text_value[2] = text_[2];
    m.text_value[3] = text_[3];
    m.text_value[4] = text_[4];
    m.offset = at;
    m.unit_labels = unit_labels_;
    m.multipliers = multipliers_;
    ++report_.messages;
    visitor_.OnDfMessage(m);
  }

  bool DecodeText(const DfFormat& fmt, int n, DfMessage& m, std::string* why) {
    // A text field last may hold commas of its own: the cells beyond the count are joined back into it.
    if (n - 1 < fmt.n_fields ||
        (n - 1 > fmt.n_fields && !(fmt.n_fields > 0 && IsText(fmt.format[fmt.n_fields - 1])))) {
      *why = std::to_string(n - 1) + " values for " + std::to_string(fmt.n_fields) + " fields";
      return false;
    }
    for (int k = 0; k < fmt.n_fields; ++k) {
      const char c = fmt.format[k];
      const char* cell = cell_[k + 1];
      m.text_value[k] = "";
      if (IsText(c)) {
        std::string s = cell;
        if (k == fmt.n_fields - 1) {
          for (int j = k + 2; j < n; ++j) s += std::string(",") + cell_[j];
        }
        CopyText(text_[k], s.c_str(), static_cast<std::size_t>(CharSize(c)));
        m.text_value[k] = text_[k];
        m.value[k] = kAbsent;
      } else if (c == 'a') {
        const char* p = cell;
        for (int j = 0; j < kArrayLen; ++j) {
          while (*p == ' ') ++p;
          long v = 0;
          const std::from_chars_result r = std::from_chars(p, p + std::strlen(p), v);
          if (r.ec != std::errc() || v < -32768 || v > 32767) {
            *why = "field " + std::string(fmt.field[k]) + " is not 32 integers";
            return false;
          }
          array_[k][j] = static_cast<std::int16_t>(v);
          p = r.ptr;
        }
        m.array_value[k] = array_[k];
        m.value[k] = kAbsent;
      } else if (!ParseCell(cell, &m.value[k]) || !std::isfinite(m.value[k])) {
        *why = "field " + std::string(fmt.field[k]) + " '" + std::string(cell).substr(0, 24) +
               "' is not a number";
        return false;
      }
    }
    return true;
  }

  std::FILE* f_;
  DfVisitor& visitor_;
  ReadReport& report_;
  DfFormat formats_[256];
  std::uint8_t buf_[kBufferBytes];
  std::size_t pos_ = 0, end_ = 0;
  std::uint64_t base_ = 0;  // file offset of buf_[0]
  bool eof_ = false;
  char text_[kDfMaxFields][65] = {};
  std::int16_t array_[kDfMaxFields][kArrayLen] = {};
  char line_[kMaxTextLine + 1] = {};
  std::size_t line_len_ = 0;
  bool line_ended_ = false;
  char* cell_[kMaxCells] = {};
  static constexpr int kRecent = 8;
  const DfFormat* recent_[kRecent] = {};
  int recent_next_ = 0;
  char unit_labels_[256][65] = {};  // UNIT: id -> label
  double multipliers_[256] = {};    // MULT: id -> factor (0: not logged)
};

}  // namespace

int DfFormat::Find(const char* col) const {
  // The first character rules out almost every field before the full compare (a hot path of `tnav ins --log`:
  // every message's fields are looked up by name).
  for (int k = 0; k < n_fields; ++k) {
    if (field[k][0] == col[0] && std::strcmp(field[k], col) == 0) return k;
  }
  return -1;
}

double DfMessage::Get(const char* col) const {
  const int k = fmt != nullptr ? fmt->Find(col) : -1;
  return k >= 0 ? value[k] : kAbsent;
}

double DfMessage::GetScaled(const char* col) const {
  const int k = fmt != nullptr ? fmt->Find(col) : -1;
  if (k < 0) return kAbsent;
  const double v = value[k];
  if (!fmt->has_units || CharScale(fmt->format[k]) != 0.0) return v;
  const char id = fmt->mult_id[k];
  if (id == '-' || id == '?') return v;
  const double mult = multipliers != nullptr ? multipliers[static_cast<std::uint8_t>(id)] : 0.0;
  return std::isfinite(mult) && mult != 0.0 ? v * mult : v;
}

const char* DfMessage::Unit(const char* col) const {
  const int k = fmt != nullptr ? fmt->Find(col) : -1;
  if (k < 0 || !fmt->has_units || unit_labels == nullptr) return "";
  return unit_labels[static_cast<std::uint8_t>(fmt->unit_id[k])];
}

const char* DfMessage::Text(const char* col) const {
  const int k = fmt != nullptr ? fmt->Find(col) : -1;
  return k >= 0 && text_value[k] != nullptr ? text_value[k] : "";
}

bool ReadDataFlashMessages(std::FILE* f, DfVisitor& visitor, ReadReport& report) {
  // The decoder holds the 64 KiB buffer and the definitions: allocated once per file, not on the stack.
  const auto d = std::make_unique<Decoder>(f, visitor, report);
  return d->Run();
}

}  // namespace tn::flightlog

// ------------------------------------------------------------------------------------------------ records
namespace tn::flightlog {
namespace {

bool Is(const char* a, const char* b) { return a[0] == b[0] && std::strcmp(a, b) == 0; }

// A logged number as an int (instances, fix types, satellite counts): 0 when it is not finite or does not
// fit.
int ToInt(double v) { return std::isfinite(v) && std::fabs(v) < 1e9 ? static_cast<int>(v) : 0; }

// The instance of a message: its I (sensor) or C (EKF core) field, else the digit of an older name (IMU2,
// MAG3, BAR2, GPS2, ASP2, IMT2, GPA2: the second instance is 1).
int InstanceOf(const DfMessage& m) {
  for (const char* col : {"I", "C", "Instance"}) {
    const double v = m.Get(col);
    if (std::isfinite(v)) return ToInt(v);
  }
  const char* n = m.fmt->name;
  const std::size_t len = std::strlen(n);
  if (len == 4 && n[3] >= '2' && n[3] <= '9' &&
      (std::strncmp(n, "IMU", 3) == 0 || std::strncmp(n, "MAG", 3) == 0 || std::strncmp(n, "BAR", 3) == 0 ||
       std::strncmp(n, "GPS", 3) == 0 || std::strncmp(n, "ASP", 3) == 0 || std::strncmp(n, "IMT", 3) == 0 ||
       std::strncmp(n, "GPA", 3) == 0)) {
    return n[3] - '1';
  }
  return 0;
}

// Log time (s since boot) of a message: TimeUS (newer firmware) or TimeMS (older); NaN when it has neither.
double TimeOf(const DfMessage& m) {
  const double us = m.Get("TimeUS");
  if (std::isfinite(us)) return us * 1e-6;
  const double ms = m.Get("TimeMS");
  return std::isfinite(ms) ? ms * 1e-3 : kAbsent;
}

double Deg2Rad(double d) { return d * tn::math::kRadPerDeg; }

// The first of the named fields the message has.
double First(const DfMessage& m, std::initializer_list<const char*> cols, bool scaled = false) {
  for (const char* c : cols) {
    if (m.Has(c)) return scaled ? m.GetScaled(c) : m.Get(c);
  }
  return kAbsent;
}

// A magnetic field component in microtesla: FMTU says Gauss (with its multiplier) in newer logs; older logs
// store milligauss without units.
double MagMicroTesla(const DfMessage& m, const char* col) {
  const char* u = m.Unit(col);
  if (Is(u, "Gauss") || Is(u, "G")) return m.GetScaled(col) * 100.0;
  return m.GetScaled(col) * 0.1;
}

// An angle in radians: the FMTU unit when given (rad or deg), degrees otherwise (ATT, EKF1, AHR2).
double AngleRad(const DfMessage& m, const char* col) {
  const double v = m.GetScaled(col);
  return Is(m.Unit(col), "rad") ? v : Deg2Rad(v);
}

double RateRadps(const DfMessage& m, const char* col) {
  const double v = m.GetScaled(col);
  return Is(m.Unit(col), "deg/s") ? Deg2Rad(v) : v;
}

class SinkAdapter : public DfVisitor {
 public:
  explicit SinkAdapter(FlightLogSink& sink) : sink_(sink) {}

  void OnDfMessage(const DfMessage& m) override {
    const char* n = m.fmt->name;
    const int inst = InstanceOf(m);
    double t = TimeOf(m);
    if (StartsWith(n, "GPS") && (m.Has("T") || m.Has("TimeUS"))) t = GpsTime(m);
    if (std::isfinite(t)) {
      last_t_ = t;
    } else {
      t = last_t_;
    }
    sink_.OnMessage(n, inst, t);
    if (Is(n, "IMU") || Is(n, "IMU2") || Is(n, "IMU3")) {
      Inertial(m, inst, t, false);
    } else if (StartsWith(n, "IMT")) {
      Inertial(m, inst, t, true);
    } else if (Is(n, "GPS") || Is(n, "GPS2")) {
      Gps(m, inst, t);
    } else if (Is(n, "GPA") || Is(n, "GPA2") || Is(n, "UBX3")) {
      Accuracy(m, inst, t);
    } else if (Is(n, "MAG") || Is(n, "MAG2") || Is(n, "MAG3")) {
      MagRecord r;
      r.t_s = t;
      r.instance = inst;
      r.field_body_ut[0] = MagMicroTesla(m, "MagX");
      r.field_body_ut[1] = MagMicroTesla(m, "MagY");
      r.field_body_ut[2] = MagMicroTesla(m, "MagZ");
      sink_.OnMag(r);
    } else if (Is(n, "BARO") || Is(n, "BAR2") || Is(n, "BAR3")) {
      BaroRecord r;
      r.t_s = t;
      r.instance = inst;
      r.pressure_pa = m.GetScaled("Press");
      r.temperature_c = m.GetScaled("Temp");
      r.alt_m = m.GetScaled("Alt");
      sink_.OnBaro(r);
    } else if (Is(n, "ARSP") || Is(n, "ASP2")) {
      AirspeedRecord r;
      r.t_s = t;
      r.instance = inst;
      r.ias_mps = m.GetScaled("Airspeed");
      r.diff_pressure_pa = First(m, {"DiffPress", "DiffPres", "DP"}, true);
      r.temperature_c = m.GetScaled("Temp");
      sink_.OnAirspeed(r);
    } else if (Is(n, "PARM")) {
      sink_.OnParam(t, m.Text("Name"), m.Get("Value"));
    } else if (Is(n, "MSG")) {
      sink_.OnInfo("message", m.Text("Message"));
    } else if (Is(n, "VER")) {
      if (m.Has("FWS")) sink_.OnInfo("firmware", m.Text("FWS"));
      if (m.Has("BU")) sink_.OnInfo("build_type", std::to_string(ToInt(m.Get("BU"))));
    } else {
      Onboard(m, n, inst, t);
    }
  }

  void Finish() {
    for (int k = 0; k < kMaxGps; ++k) FlushGps(k, false);
  }

 private:
  static bool StartsWith(const char* s, const char* p) { return std::strncmp(s, p, std::strlen(p)) == 0; }

  // GPS messages of older firmware: TimeMS is the GPS time of week and T the boot time (ms).
  static double GpsTime(const DfMessage& m) {
    const double us = m.Get("TimeUS");
    if (std::isfinite(us)) return us * 1e-6;
    return m.Get("T") * 1e-3;
  }

  // IMU: rates and specific force sampled at t (GyrX.. rad/s, AccX.. m/s^2). IMT: the delta angles and
  // velocities the EKF integrates (DelAX.. rad, DelVX.. m/s over DelaT s).
  void Inertial(const DfMessage& m, int inst, double t, bool delta) {
    static const char* const kRate[2][3] = {{"GyrX", "GyrY", "GyrZ"}, {"AccX", "AccY", "AccZ"}};
    static const char* const kDelta[2][3] = {{"DelAX", "DelAY", "DelAZ"}, {"DelVX", "DelVY", "DelVZ"}};
    ImuRecord r;
    r.t_s = t;
    r.instance = inst;
    r.has_rate = !delta;
    r.has_delta = delta;
    double* angle = delta ? r.dtheta_body_rad : r.gyro_body_radps;
    double* vel = delta ? r.dvel_body_mps : r.accel_body_mps2;
    for (int k = 0; k < 3; ++k) {
      angle[k] = delta ? m.GetScaled(kDelta[0][k]) : RateRadps(m, kRate[0][k]);
      vel[k] = m.GetScaled((delta ? kDelta : kRate)[1][k]);
    }
    if (delta) {
      r.dt_s = First(m, {"DelaT", "DelAT", "DelT"}, true);
    } else {
      r.temperature_c = First(m, {"Temp", "T"}, true);
    }
    sink_.OnImu(r);
  }

  void Gps(const DfMessage& m, int inst, double t) {
    GpsRecord r;
    r.t_s = t;
    r.instance = inst;
    r.fix_type = ToInt(m.Get("Status"));
    r.num_sats = ToInt(First(m, {"NSats", "NSat"}));
    r.hdop = First(m, {"HDop", "HDp"}, true);
    r.lat_deg = m.Get("Lat");
    r.lon_deg = m.Get("Lng");
    r.alt_msl_m = m.GetScaled("Alt");
    const double spd = m.GetScaled("Spd"), crs = Deg2Rad(m.GetScaled("GCrs"));
    r.vel_ned_mps[0] = spd * std::cos(crs);
    r.vel_ned_mps[1] = spd * std::sin(crs);
    r.vel_ned_mps[2] = m.GetScaled("VZ");  // down-positive in ArduPilot logs
    r.gps_week = First(m, {"GWk", "Week"});
    const double gms = m.Get("GMS");
    r.gps_tow_s = std::isfinite(gms) ? gms * 1e-3 : (m.Has("T") ? m.Get("TimeMS") * 1e-3 : kAbsent);
    if (inst < 0 || inst >= kMaxGps) {
      sink_.OnGps(r);
      return;
    }
    // The accuracies come in their own message (GPA after GPS, UBX3 before it): the fix waits for the next
    // one.
    FlushGps(inst, false);
    held_[inst] = r;
    have_held_[inst] = true;
  }

  void Accuracy(const DfMessage& m, int inst, double t) {
    if (inst < 0 || inst >= kMaxGps) return;
    Acc a;
    a.t_s = t;
    a.h = First(m, {"HAcc", "hAcc"}, true);
    a.v = First(m, {"VAcc", "vAcc"}, true);
    a.s = First(m, {"SAcc", "sAcc"}, true);
    a.valid = true;
    if (have_held_[inst]) {
      const Acc& prev = acc_[inst];
      const bool use_new =
          !prev.valid || std::fabs(a.t_s - held_[inst].t_s) <= std::fabs(prev.t_s - held_[inst].t_s);
      Emit(inst, use_new ? a : prev);
    }
    acc_[inst] = a;
  }

  void FlushGps(int inst, bool) {
    if (have_held_[inst]) Emit(inst, acc_[inst]);
  }

  struct Acc {
    double t_s = 0, h = kAbsent, v = kAbsent, s = kAbsent;
    bool valid = false;
  };

  void Emit(int inst, const Acc& a) {
    GpsRecord r = held_[inst];
    if (a.valid) {
      r.hacc_m = a.h;
      r.vacc_m = a.v;
      r.sacc_mps = a.s;
    }
    have_held_[inst] = false;
    sink_.OnGps(r);
  }

  void Onboard(const DfMessage& m, const char* n, int inst, double t) {
    OnboardRecord r;
    r.t_s = t;
    r.instance = inst;
    const auto att = [&] {
      r.roll_rad = AngleRad(m, "Roll");
      r.pitch_rad = AngleRad(m, "Pitch");
      r.yaw_rad = AngleRad(m, "Yaw");
    };
    if (Is(n, "ATT")) {
      att();
      r.source = "ATT";
    } else if (Is(n, "AHR2")) {
      att();
      r.lat_deg = m.Get("Lat");
      r.lon_deg = m.Get("Lng");
      r.alt_msl_m = m.GetScaled("Alt");
      r.source = "AHR2";
    } else if (Is(n, "EKF1") || Is(n, "NKF1") || Is(n, "XKF1")) {
      att();
      const char* v[3] = {"VN", "VE", "VD"};
      const char* p[3] = {"PN", "PE", "PD"};
      for (int k = 0; k < 3; ++k) {
        r.vel_ned_mps[k] = m.GetScaled(v[k]);
        r.pos_ned_m[k] = m.GetScaled(p[k]);
      }
      r.source = Is(n, "EKF1") ? "EKF1" : (Is(n, "NKF1") ? "NKF1" : "XKF1");
    } else if (Is(n, "EKF2") || Is(n, "NKF2") || Is(n, "XKF2")) {
      r.wind_ned_mps[0] = m.GetScaled("VWN");
      r.wind_ned_mps[1] = m.GetScaled("VWE");
      r.source = Is(n, "EKF2") ? "EKF2" : (Is(n, "NKF2") ? "NKF2" : "XKF2");
    } else if (Is(n, "POS")) {
      r.lat_deg = m.Get("Lat");
      r.lon_deg = m.Get("Lng");
      r.alt_msl_m = m.GetScaled("Alt");
      r.source = "POS";
    } else if (Is(n, "ORGN")) {
      if (m.Has("Type") && m.Get("Type") != 0.0) return;  // 0: the EKF origin, 1: home
      r.lat_deg = m.Get("Lat");
      r.lon_deg = m.Get("Lng");
      r.alt_msl_m = m.GetScaled("Alt");
      r.source = "ORGN";
    } else {
      return;
    }
    sink_.OnOnboard(r);
  }

  static constexpr int kMaxGps = 4;
  FlightLogSink& sink_;
  double last_t_ = 0;
  GpsRecord held_[kMaxGps];
  bool have_held_[kMaxGps] = {};
  Acc acc_[kMaxGps];
};

}  // namespace

bool ReadDataFlash(std::FILE* f, FlightLogSink& sink, ReadReport& report) {
  SinkAdapter adapter(sink);
  const bool ok = ReadDataFlashMessages(f, adapter, report);
  adapter.Finish();
  return ok;
}

}  // namespace tn::flightlog
