#include "host_sim/panel_protocol.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "math/units.hpp"

namespace tn::host::panel {
namespace {

double Deg(float rad) { return math::DegFromRad(static_cast<double>(rad)); }
double Deg(double rad) { return math::DegFromRad(rad); }
double Deg360(float rad) {
  double d = std::fmod(Deg(rad), 360.0);
  if (d < 0.0) d += 360.0;
  return d;
}

void Num(std::string& out, const char* key, double v, int decimals) {
  char b[64];
  if (std::isfinite(v)) {
    std::snprintf(b, sizeof b, ",\"%s\":%.*f", key, decimals, v);
  } else {
    std::snprintf(b, sizeof b, ",\"%s\":null", key);
  }
  out += b;
}
void Uint(std::string& out, const char* key, std::uint64_t v) {
  char b[64];
  std::snprintf(b, sizeof b, ",\"%s\":%llu", key, static_cast<unsigned long long>(v));
  out += b;
}
void Bool(std::string& out, const char* key, bool v) {
  out += ",\"";
  out += key;
  out += v ? "\":true" : "\":false";
}

// ---- console lines -------------------------------------------------------------------------------------

constexpr int kMaxTokens = 40;
struct Tokens {
  char buf[512];
  const char* tok[kMaxTokens];
  int n = 0;
};
/// Splits on blanks; false when the line is too long or has too many words.
bool Tokenise(const char* line, Tokens& t) {
  const std::size_t len = std::strlen(line);
  if (len >= sizeof t.buf) return false;
  std::memcpy(t.buf, line, len + 1);
  char* p = t.buf;
  while (*p != '\0') {
    while (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n') *p++ = '\0';
    if (*p == '\0') break;
    if (t.n == kMaxTokens) return false;
    t.tok[t.n++] = p;
    while (*p != '\0' && *p != ' ' && *p != '\t' && *p != '\r' && *p != '\n') ++p;
  }
  return true;
}

bool ParseDouble(const char* s, double lo, double hi, double& out) {
  if (s == nullptr || *s == '\0') return false;
  char* end = nullptr;
  const double v = std::strtod(s, &end);
  if (*end != '\0' || !std::isfinite(v) || v < lo || v > hi) return false;
  out = v;
  return true;
}

/// A key of one console line: where its value goes and its valid range.
struct Field {
  const char* key;
  double lo, hi;
  double* dst;
  unsigned* udst = nullptr;  ///< integer fields (value must be whole)
  std::uint32_t* u32 = nullptr;
  bool* flag = nullptr;
  int* idst = nullptr;
};

/// Reads "key value" pairs after the tag into a copy of the fields; commits only if every known key parsed.
/// Unknown keys are skipped (newer firmware may add some); at least `min_known` known keys must appear.
bool ApplyPairs(const Tokens& t, int first, Field* fields, int count, int min_known) {
  double values[24];
  bool seen[24] = {};
  if (count > 24) return false;
  int known = 0;
  for (int i = first; i + 1 < t.n; i += 2) {
    for (int f = 0; f < count; ++f) {
      if (std::strcmp(t.tok[i], fields[f].key) != 0) continue;
      double v = 0.0;
      if (!ParseDouble(t.tok[i + 1], fields[f].lo, fields[f].hi, v)) return false;
      const bool integral = fields[f].dst == nullptr;
      if (integral && v != std::floor(v)) return false;
      values[f] = v;
      seen[f] = true;
      ++known;
    }
  }
  if (known < min_known) return false;
  for (int f = 0; f < count; ++f) {
    if (!seen[f]) continue;
    const double v = values[f];
    if (fields[f].dst != nullptr) *fields[f].dst = v;
    if (fields[f].udst != nullptr) *fields[f].udst = static_cast<unsigned>(v);
    if (fields[f].u32 != nullptr) *fields[f].u32 = static_cast<std::uint32_t>(v);
    if (fields[f].flag != nullptr) *fields[f].flag = v != 0.0;
    if (fields[f].idst != nullptr) *fields[f].idst = static_cast<int>(v);
  }
  return true;
}

Field D(const char* key, double lo, double hi, double* dst) { return Field{key, lo, hi, dst}; }
Field B(const char* key, bool* dst) { return Field{key, 0, 1, nullptr, nullptr, nullptr, dst}; }
Field U(const char* key, double hi, unsigned* dst) { return Field{key, 0, hi, nullptr, dst}; }
Field U32(const char* key, std::uint32_t* dst) { return Field{key, 0, 4294967295.0, nullptr, nullptr, dst}; }
Field I(const char* key, double hi, int* dst) { return Field{key, 0, hi, nullptr, nullptr, nullptr, nullptr, dst}; }

constexpr double kBig = 1e9;

}  // namespace

PanelState FromNavState(const app::nav::NavState& s) {
  PanelState p;
  p.t_s = static_cast<double>(s.t_us) * 1e-6;
  p.aligned = s.aligned;
  p.position_valid = s.position_valid;
  if (s.aligned) {
    p.roll_deg = Deg(s.roll_rad);
    p.pitch_deg = Deg(s.pitch_rad);
    p.yaw_deg = Deg360(s.yaw_rad);
  }
  if (s.aligned && s.position_valid) {
    p.lat_deg = Deg(s.lat_rad);
    p.lon_deg = Deg(s.lon_rad);
    p.alt_m = s.alt_m;
    p.vn_mps = s.vel_ned_mps[0];
    p.ve_mps = s.vel_ned_mps[1];
    p.vd_mps = s.vel_ned_mps[2];
  }
  p.heading_valid = s.heading_valid;
  if (s.heading_valid) p.true_heading_deg = Deg360(s.true_heading_rad);
  p.mag_flags = s.mag_flags;
  p.mag_reliable = s.mag_reliable;
  p.air_valid = s.air_valid;
  p.airspeed_valid = s.airspeed_valid;
  if (s.air_valid) {
    p.baro_alt_m = s.baro_alt_m;
    p.pressure_alt_m = s.pressure_alt_m;
    p.vs_mps = s.vs_mps;
    p.oat_c = s.oat_c;
  }
  if (s.airspeed_valid) {
    p.tas_mps = s.tas_mps;
    p.cas_mps = s.cas_mps;
  }
  p.gps_fix = s.gps_mode;
  p.gps_sats = s.gps_sats;
  p.gps_fixes = s.gps_fixes;
  p.gps_rejected = s.gps_rejected;
  p.gps_corrections = s.gps_corrections;
  if (s.gps_fixes > 0) {
    p.gps_hdop = s.gps_hdop;
    p.gps_lat_deg = s.gps_lat_deg;
    p.gps_lon_deg = s.gps_lon_deg;
  }
  if (s.gps_corrections > 0) p.innovation_m = s.last_pos_innovation_m;
  // The estimator's horizontal 1-sigma (NaN, shown "--", without a position).
  if (s.aligned && s.position_valid) {
    p.pos_sigma_m = std::hypot(static_cast<double>(s.pos_std_ned_m[0]), static_cast<double>(s.pos_std_ned_m[1]));
    p.vel_sigma_mps = std::hypot(static_cast<double>(s.vel_std_ned_mps[0]), static_cast<double>(s.vel_std_ned_mps[1]));
  }
  return p;
}

std::string ToJson(const PanelState& s, const char* source) {
  std::string o = "{\"source\":\"";
  o += source;
  o += "\"";
  Num(o, "t_s", s.t_s, 3);
  Bool(o, "aligned", s.aligned);
  Bool(o, "position_valid", s.position_valid);
  Num(o, "lat_deg", s.lat_deg, 8);
  Num(o, "lon_deg", s.lon_deg, 8);
  Num(o, "alt_m", s.alt_m, 3);
  Num(o, "vn_mps", s.vn_mps, 3);
  Num(o, "ve_mps", s.ve_mps, 3);
  Num(o, "vd_mps", s.vd_mps, 3);
  Num(o, "roll_deg", s.roll_deg, 3);
  Num(o, "pitch_deg", s.pitch_deg, 3);
  Num(o, "yaw_deg", s.yaw_deg, 3);
  Bool(o, "heading_valid", s.heading_valid);
  Num(o, "true_heading_deg", s.true_heading_deg, 3);
  Uint(o, "mag_flags", s.mag_flags);
  Bool(o, "mag_reliable", s.mag_reliable);
  Bool(o, "air_valid", s.air_valid);
  Bool(o, "airspeed_valid", s.airspeed_valid);
  Num(o, "tas_mps", s.tas_mps, 3);
  Num(o, "cas_mps", s.cas_mps, 3);
  Num(o, "baro_alt_m", s.baro_alt_m, 2);
  Num(o, "pressure_alt_m", s.pressure_alt_m, 2);
  Num(o, "vs_mps", s.vs_mps, 3);
  Num(o, "oat_c", s.oat_c, 2);
  Uint(o, "gps_fix", s.gps_fix);
  Uint(o, "gps_sats", s.gps_sats);
  Num(o, "gps_hdop", s.gps_hdop, 2);
  Uint(o, "gps_fixes", s.gps_fixes);
  Uint(o, "gps_rejected", s.gps_rejected);
  Uint(o, "gps_corrections", s.gps_corrections);
  Num(o, "innovation_m", s.innovation_m, 3);
  Num(o, "gps_lat_deg", s.gps_lat_deg, 8);
  Num(o, "gps_lon_deg", s.gps_lon_deg, 8);
  Num(o, "pos_sigma_m", s.pos_sigma_m, 3);
  Num(o, "vel_sigma_mps", s.vel_sigma_mps, 3);
  if (s.cal_valid_mask >= 0) {
    Uint(o, "cal_valid_mask", static_cast<unsigned>(s.cal_valid_mask));
  } else {
    o += ",\"cal_valid_mask\":null";
  }
  Num(o, "cpu_load_pct", s.cpu_load_pct, 1);
  o += "}";
  return o;
}

bool ParseConsoleLine(const char* line, PanelState& s) {
  if (line == nullptr) return false;
  Tokens t;
  if (!Tokenise(line, t) || t.n < 3) return false;
  PanelState n = s;
  const char* tag = t.tok[0];
  bool ok = false;
  if (std::strcmp(tag, "POS") == 0) {
    if (std::strcmp(t.tok[1], "aligned") != 0) return false;
    double a = 0;
    if (!ParseDouble(t.tok[2], 0, 1, a) || a != std::floor(a)) return false;
    n.aligned = a != 0.0;
    if (t.n >= 4 && (std::strcmp(t.tok[3], "position") == 0 ||  // "position unknown (attitude only ...)"
                     std::strcmp(t.tok[3], "align_samples") == 0)) {
      n.position_valid = false;
      n.lat_deg = n.lon_deg = n.alt_m = n.vn_mps = n.ve_mps = n.vd_mps = kNaN;
      ok = true;
    } else {
      Field f[] = {D("lat_deg", -90, 90, &n.lat_deg),    D("lon_deg", -180, 180, &n.lon_deg),
                   D("alt_m", -1e5, 1e6, &n.alt_m),     D("vn_mps", -1e4, 1e4, &n.vn_mps),
                   D("ve_mps", -1e4, 1e4, &n.ve_mps),   D("vd_mps", -1e4, 1e4, &n.vd_mps)};
      ok = ApplyPairs(t, 3, f, 6, 6);
      n.position_valid = ok && n.aligned;
    }
  } else if (std::strcmp(tag, "GPS") == 0) {
    Field f[] = {U("fix", 3, &n.gps_fix),          U("sats", 255, &n.gps_sats),
                 D("hdop", 0, 100, &n.gps_hdop),   U32("fixes", &n.gps_fixes),
                 U32("rejected", &n.gps_rejected), U32("corrections", &n.gps_corrections),
                 D("innovation_m", 0, kBig, &n.innovation_m)};
    ok = ApplyPairs(t, 1, f, 7, 2);
  } else if (std::strcmp(tag, "ATT") == 0) {
    Field f[] = {B("aligned", &n.aligned), D("roll_deg", -180, 180, &n.roll_deg),
                 D("pitch_deg", -90, 90, &n.pitch_deg), D("yaw_deg", 0, 360, &n.yaw_deg)};
    ok = ApplyPairs(t, 1, f, 4, 4);
  } else if (std::strcmp(tag, "MAG") == 0) {
    Field f[] = {B("heading_valid", &n.heading_valid), D("true_heading_deg", 0, 360, &n.true_heading_deg),
                 U32("flags", &n.mag_flags), B("reliable", &n.mag_reliable)};
    ok = ApplyPairs(t, 1, f, 4, 2);
    if (ok && !n.heading_valid) n.true_heading_deg = kNaN;
  } else if (std::strcmp(tag, "AIR") == 0) {
    Field f[] = {B("valid", &n.air_valid),
                 D("pressure_alt_m", -2e4, 1e5, &n.pressure_alt_m),
                 D("baro_alt_m", -2e4, 1e5, &n.baro_alt_m),
                 D("vs_mps", -1e3, 1e3, &n.vs_mps),
                 B("airspeed_valid", &n.airspeed_valid),
                 D("cas_mps", 0, 1e3, &n.cas_mps),
                 D("tas_mps", 0, 1e3, &n.tas_mps),
                 D("oat_c", -150, 150, &n.oat_c)};
    ok = ApplyPairs(t, 1, f, 8, 2);
  } else if (std::strcmp(tag, "CAL") == 0 && std::strcmp(t.tok[1], "record") == 0) {
    Field f[] = {I("valid_mask", 63, &n.cal_valid_mask)};
    ok = ApplyPairs(t, 1, f, 1, 1);
  } else if (std::strcmp(tag, "uptime_us") == 0) {
    double us = 0;
    if (!ParseDouble(t.tok[1], 0, 1e16, us)) return false;
    n.t_s = us * 1e-6;
    Field f[] = {D("cpu_load_pct", 0, 100, &n.cpu_load_pct)};
    ok = ApplyPairs(t, 2, f, 1, 0);
  }
  if (!ok) return false;
  s = n;
  return true;
}

// ---- RFC 6455 -------------------------------------------------------------------------------------------

void Sha1(const void* data, std::size_t len, std::uint8_t digest[20]) {
  std::uint32_t h[5] = {0x67452301u, 0xEFCDAB89u, 0x98BADCFEu, 0x10325476u, 0xC3D2E1F0u};
  const auto* bytes = static_cast<const std::uint8_t*>(data);
  const auto rol = [](std::uint32_t x, int n) { return (x << n) | (x >> (32 - n)); };
  const std::uint64_t total_bits = static_cast<std::uint64_t>(len) * 8u;
  const std::size_t padded = ((len + 8) / 64 + 1) * 64;
  std::uint8_t block[64];
  for (std::size_t off = 0; off < padded; off += 64) {
    for (std::size_t i = 0; i < 64; ++i) {
      const std::size_t k = off + i;
      if (k < len) {
        block[i] = bytes[k];
      } else if (k == len) {
        block[i] = 0x80;
      } else if (k >= padded - 8) {
        block[i] = static_cast<std::uint8_t>(total_bits >> (8 * (padded - 1 - k)));
      } else {
        block[i] = 0;
      }
    }
    std::uint32_t w[80];
    for (int i = 0; i < 16; ++i) {
      w[i] = (std::uint32_t{block[4 * i]} << 24) | (std::uint32_t{block[4 * i + 1]} << 16) |
             (std::uint32_t{block[4 * i + 2]} << 8) | std::uint32_t{block[4 * i + 3]};
    }
    for (int i = 16; i < 80; ++i) w[i] = rol(w[i - 3] ^ w[i - 8] ^ w[i - 14] ^ w[i - 16], 1);
    std::uint32_t a = h[0], b = h[1], c = h[2], d = h[3], e = h[4];
    for (int i = 0; i < 80; ++i) {
      std::uint32_t f, k;
      if (i < 20) {
        f = (b & c) | (~b & d);
        k = 0x5A827999u;
      } else if (i < 40) {
        f = b ^ c ^ d;
        k = 0x6ED9EBA1u;
      } else if (i < 60) {
        f = (b & c) | (b & d) | (c & d);
        k = 0x8F1BBCDCu;
      } else {
        f = b ^ c ^ d;
        k = 0xCA62C1D6u;
      }
      const std::uint32_t tmp = rol(a, 5) + f + e + k + w[i];
      e = d;
      d = c;
      c = rol(b, 30);
      b = a;
      a = tmp;
    }
    h[0] += a;
    h[1] += b;
    h[2] += c;
    h[3] += d;
    h[4] += e;
  }
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 4; ++j) digest[4 * i + j] = static_cast<std::uint8_t>(h[i] >> (24 - 8 * j));
  }
}

std::string Base64(const std::uint8_t* data, std::size_t len) {
  static const char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((len + 2) / 3 * 4);
  for (std::size_t i = 0; i < len; i += 3) {
    const std::uint32_t b0 = data[i];
    const std::uint32_t b1 = i + 1 < len ? data[i + 1] : 0;
    const std::uint32_t b2 = i + 2 < len ? data[i + 2] : 0;
    const std::uint32_t v = (b0 << 16) | (b1 << 8) | b2;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < len ? kAlphabet[(v >> 6) & 63] : '=';
    out += i + 2 < len ? kAlphabet[v & 63] : '=';
  }
  return out;
}

std::string WebSocketAccept(const std::string& key) {
  const std::string s = key + "258EAFA5-E914-47DA-95CA-C5AB0DC85B11";
  std::uint8_t d[20];
  Sha1(s.data(), s.size(), d);
  return Base64(d, sizeof d);
}

std::string WebSocketFrame(int opcode, const std::string& payload) {
  std::string f;
  f += static_cast<char>(0x80 | (opcode & 0x0F));
  const std::size_t n = payload.size();
  if (n < 126) {
    f += static_cast<char>(n);
  } else if (n <= 0xFFFF) {
    f += static_cast<char>(126);
    f += static_cast<char>((n >> 8) & 0xFF);
    f += static_cast<char>(n & 0xFF);
  } else {
    f += static_cast<char>(127);
    for (int i = 7; i >= 0; --i) f += static_cast<char>((static_cast<std::uint64_t>(n) >> (8 * i)) & 0xFF);
  }
  f += payload;
  return f;
}

FrameParse ParseClientFrame(const std::uint8_t* data, std::size_t len, std::size_t max_payload,
                            ClientFrame& frame, std::size_t& used) {
  if (len < 2) return FrameParse::kNeedMore;
  if ((data[0] & 0x70) != 0) return FrameParse::kBad;  // RSV1-3 without an extension
  if ((data[1] & 0x80) == 0) return FrameParse::kBad;  // clients must mask (RFC 6455 5.1)
  std::uint64_t n = data[1] & 0x7F;
  std::size_t pos = 2;
  if (n == 126) {
    if (len < 4) return FrameParse::kNeedMore;
    n = (std::uint64_t{data[2]} << 8) | data[3];
    pos = 4;
  } else if (n == 127) {
    if (len < 10) return FrameParse::kNeedMore;
    n = 0;
    for (int i = 0; i < 8; ++i) n = (n << 8) | data[2 + i];
    pos = 10;
  }
  if (n > max_payload) return FrameParse::kBad;
  if (len < pos + 4 + n) return FrameParse::kNeedMore;
  const std::uint8_t* mask = data + pos;
  pos += 4;
  frame.opcode = data[0] & 0x0F;
  frame.fin = (data[0] & 0x80) != 0;
  frame.payload.resize(static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < n; ++i) frame.payload[i] = static_cast<char>(data[pos + i] ^ mask[i % 4]);
  used = pos + static_cast<std::size_t>(n);
  return FrameParse::kFrame;
}

}  // namespace tn::host::panel
