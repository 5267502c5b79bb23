#include "host_sim/panel_protocol.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "firmware/app/nav/air_fusion.hpp"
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
Field I(const char* key, double hi, int* dst) {
  return Field{key, 0, hi, nullptr, nullptr, nullptr, nullptr, dst};
}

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
    p.alt_m = s.alt_hae_m;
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
  p.wind_valid = s.air_fusion && s.aligned;
  if (p.wind_valid) {  // the figures AIR's wind line prints (firmware/app/nav/air_fusion.hpp)
    p.wind_n_mps = s.wind_ned_mps[0];
    p.wind_e_mps = s.wind_ned_mps[1];
    p.wind_speed_mps = app::nav::WindSpeed_mps(s);
    p.wind_from_deg = app::nav::WindFromDeg(s);
    p.wind_held = s.wind_held;
  }
  // The estimator's horizontal 1-sigma (NaN, shown "--", without a position).
  if (s.aligned && s.position_valid) {
    p.pos_sigma_m =
        std::hypot(static_cast<double>(s.pos_std_ned_m[0]), static_cast<double>(s.pos_std_ned_m[1]));
    p.vel_sigma_mps =
        std::hypot(static_cast<double>(s.vel_std_ned_mps[0]), static_cast<double>(s.vel_std_ned_mps[1]));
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
  Bool(o, "wind_valid", s.wind_valid);
  const struct {
    const char* key;
    double value;
    int decimals;
  } wind[] = {{"wind_n_mps", s.wind_n_mps, 3},
              {"wind_e_mps", s.wind_e_mps, 3},
              {"wind_speed_mps", s.wind_speed_mps, 3},
              {"wind_from_deg", s.wind_from_deg, 2}};
  for (const auto& w : wind) Num(o, w.key, w.value, w.decimals);
  Bool(o, "wind_held", s.wind_held);
  Uint(o, "bad_lines", s.bad_lines);
  o += "}";
  return o;
}

namespace {

/// True if the line's first word is the tag of a record the panel reads ("CAL" only as "CAL record").
bool IsRecordTag(const char* line) {
  const char* p = line + std::strspn(line, " \t");
  const std::size_t len = std::strcspn(p, " \t\r\n");
  const auto is = [&](const char* tag) { return std::strlen(tag) == len && std::strncmp(p, tag, len) == 0; };
  if (is("CAL")) {
    const char* q = p + len + std::strspn(p + len, " \t");
    return std::strncmp(q, "record", 6) == 0 && (q[6] == '\0' || q[6] == ' ' || q[6] == '\t');
  }
  return is("POS") || is("GPS") || is("ATT") || is("MAG") || is("AIR") || is("uptime_us");
}

/// AIR's wind line (firmware/app/nav/air_fusion.hpp WriteWind): "AIR wind_n_mps N wind_e_mps E
/// wind_speed_mps S wind_from_deg D wind_std_mps SN SE airspeed_scale K scale_std SK held 0|1", every key in
/// its place (wind_std_mps has two values), then possibly further pairs of a newer firmware.
bool ParseWind(const Tokens& t, PanelState& n) {
  constexpr int kWindTokens = 18;
  if (t.n < kWindTokens || (t.n - kWindTokens) % 2 != 0) return false;
  const char* keys[] = {"wind_n_mps", "wind_e_mps", "wind_speed_mps", "wind_from_deg", "wind_std_mps"};
  for (int k = 0; k < 5; ++k) {
    if (std::strcmp(t.tok[1 + 2 * k], keys[k]) != 0) return false;
  }
  if (std::strcmp(t.tok[12], "airspeed_scale") != 0 || std::strcmp(t.tok[14], "scale_std") != 0 ||
      std::strcmp(t.tok[16], "held") != 0) {
    return false;
  }
  double wn = 0, we = 0, speed = 0, from = 0, sn = 0, se = 0, k = 0, sk = 0, held = 0;
  const bool ok = ParseDouble(t.tok[2], -200, 200, wn) && ParseDouble(t.tok[4], -200, 200, we) &&
                  ParseDouble(t.tok[6], 0, 300, speed) && ParseDouble(t.tok[8], 0, 360, from) &&
                  ParseDouble(t.tok[10], 0, kBig, sn) && ParseDouble(t.tok[11], 0, kBig, se) &&
                  ParseDouble(t.tok[13], 0, 10, k) && ParseDouble(t.tok[15], 0, kBig, sk) &&
                  ParseDouble(t.tok[17], 0, 1, held) && held == std::floor(held);
  // The three figures are printed to 0.01 m/s each: the speed is their length within their rounding.
  if (!ok || std::fabs(speed - std::hypot(wn, we)) > 0.015) return false;
  n.wind_valid = true;
  n.wind_n_mps = wn;
  n.wind_e_mps = we;
  n.wind_speed_mps = speed;
  n.wind_from_deg = from >= 360.0 ? 0.0 : from;
  n.wind_held = held != 0.0;
  return true;
}

/// The record in `t` into `n`; false when it is malformed.
bool ParseRecord(const Tokens& t, PanelState& n) {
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
      Field f[] = {D("lat_deg", -90, 90, &n.lat_deg), D("lon_deg", -180, 180, &n.lon_deg),
                   D("alt_m", -1e5, 1e6, &n.alt_m),   D("vn_mps", -1e4, 1e4, &n.vn_mps),
                   D("ve_mps", -1e4, 1e4, &n.ve_mps), D("vd_mps", -1e4, 1e4, &n.vd_mps)};
      ok = ApplyPairs(t, 3, f, 6, 6);
      n.position_valid = ok && n.aligned;
    }
  } else if (std::strcmp(tag, "GPS") == 0) {
    Field f[] = {U("fix", 3, &n.gps_fix),
                 U("sats", 255, &n.gps_sats),
                 D("hdop", 0, 100, &n.gps_hdop),
                 U32("fixes", &n.gps_fixes),
                 U32("rejected", &n.gps_rejected),
                 U32("corrections", &n.gps_corrections),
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
  } else if (std::strcmp(tag, "AIR") == 0 && std::strcmp(t.tok[1], "wind_n_mps") == 0) {
    ok = ParseWind(t, n);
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
  return ok;
}

}  // namespace

ConsoleLine ReadConsoleLine(const char* line, PanelState& s) {
  if (line == nullptr || !IsRecordTag(line)) return ConsoleLine::kOther;
  Tokens t;
  PanelState n = s;
  if (!Tokenise(line, t) || t.n < 3 || !ParseRecord(t, n)) return ConsoleLine::kMalformed;
  s = n;
  return ConsoleLine::kApplied;
}

bool ParseConsoleLine(const char* line, PanelState& s) {
  return ReadConsoleLine(line, s) == ConsoleLine::kApplied;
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
  if ((data[0] & 0x70) != 0) return FrameParse::kBad;  // RSV1-3 without an extension (section 5.2)
  const int opcode = data[0] & 0x0F;
  const bool fin = (data[0] & 0x80) != 0;
  if ((opcode >= 0x3 && opcode <= 0x7) || opcode >= 0xB) return FrameParse::kBad;  // reserved opcodes
  if ((data[1] & 0x80) == 0) return FrameParse::kBad;  // clients must mask (section 5.1)
  std::uint64_t n = data[1] & 0x7F;
  const bool control = opcode >= 0x8;
  if (control && (!fin || n > 125)) return FrameParse::kBad;  // section 5.5: unfragmented, <= 125 bytes
  std::size_t pos = 2;
  if (n == 126) {
    if (len < 4) return FrameParse::kNeedMore;
    n = (std::uint64_t{data[2]} << 8) | data[3];
    pos = 4;
  } else if (n == 127) {
    if (len < 10) return FrameParse::kNeedMore;
    if ((data[2] & 0x80) != 0) return FrameParse::kBad;  // the most significant bit must be 0 (section 5.2)
    n = 0;
    for (int i = 0; i < 8; ++i) n = (n << 8) | data[2 + i];
    pos = 10;
  }
  if (n > max_payload) return FrameParse::kTooBig;
  if (len - pos < 4 || len - pos - 4 < n) return FrameParse::kNeedMore;
  const std::uint8_t* mask = data + pos;
  pos += 4;
  frame.opcode = opcode;
  frame.fin = fin;
  frame.payload.resize(static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < n; ++i) frame.payload[i] = static_cast<char>(data[pos + i] ^ mask[i % 4]);
  used = pos + static_cast<std::size_t>(n);
  return FrameParse::kFrame;
}

void WebSocketSession::Close(int code, std::string& out) {
  const char body[2] = {static_cast<char>((code >> 8) & 0xFF), static_cast<char>(code & 0xFF)};
  out += WebSocketFrame(8, std::string(body, 2));
  closed_ = true;
}

std::size_t WebSocketSession::Consume(const std::uint8_t* data, std::size_t len, std::string& out) {
  std::size_t pos = 0;
  while (pos < len && !closed_) {
    ClientFrame f;
    std::size_t used = 0;
    const FrameParse r = ParseClientFrame(data + pos, len - pos, max_payload_, f, used);
    if (r == FrameParse::kNeedMore) break;
    if (r != FrameParse::kFrame) {
      Close(r == FrameParse::kTooBig ? kCloseTooBig : kCloseProtocolError, out);
      return len;
    }
    pos += used;
    if (f.opcode == 8) {
      // Section 5.5.1: no body, or a 2-byte code (7.4: 1000-1003, 1007-1011 and 3000-4999 may be sent).
      if (f.payload.empty()) {
        out += WebSocketFrame(8, "");
        closed_ = true;
        break;
      }
      const int code = f.payload.size() < 2 ? 0
                                            : (static_cast<std::uint8_t>(f.payload[0]) << 8) |
                                                  static_cast<std::uint8_t>(f.payload[1]);
      const bool valid =
          (code >= 1000 && code <= 1003) || (code >= 1007 && code <= 1011) || (code >= 3000 && code <= 4999);
      if (!valid) {
        Close(kCloseProtocolError, out);
      } else {
        out += WebSocketFrame(8, f.payload.substr(0, 2));
        closed_ = true;
      }
    } else if (f.opcode == 9) {
      out += WebSocketFrame(10, f.payload);
    } else if (f.opcode == 0 || f.opcode == 1 || f.opcode == 2) {
      // Section 5.4: a continuation belongs to an open message; a new message may not start inside one.
      if ((f.opcode == 0) != in_message_) {
        Close(kCloseProtocolError, out);
      } else {
        in_message_ = !f.fin;
      }
    }  // pong (10): ignored
  }
  return closed_ ? len : pos;
}

// ---- HTTP -----------------------------------------------------------------------------------------------

namespace {

std::string Lower(std::string s) {
  for (char& ch : s) ch = static_cast<char>(ch >= 'A' && ch <= 'Z' ? ch - 'A' + 'a' : ch);
  return s;
}

bool IsTokenChar(char c) {  // RFC 9110 section 5.6.2 tchar
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
         std::strchr("!#$%&'*+-.^_`|~", c) != nullptr;
}

/// True if the comma-separated list `value` holds `token` (case-insensitive): "keep-alive, Upgrade".
bool ListHas(const std::string& value, const char* token) {
  const std::string v = Lower(value);
  std::size_t b = 0;
  while (b <= v.size()) {
    std::size_t e = v.find(',', b);
    if (e == std::string::npos) e = v.size();
    std::size_t x = b, y = e;
    while (x < y && (v[x] == ' ' || v[x] == '\t')) ++x;
    while (y > x && (v[y - 1] == ' ' || v[y - 1] == '\t')) --y;
    if (v.compare(x, y - x, token) == 0) return true;
    b = e + 1;
  }
  return false;
}

/// The value of parameter `name` in a query string "a=1&token=x", or false if it is missing or repeated.
bool QueryParam(const std::string& query, const char* name, std::string& value) {
  const std::string key = std::string(name) + "=";
  bool found = false;
  std::size_t b = 0;
  while (b <= query.size()) {
    std::size_t e = query.find('&', b);
    if (e == std::string::npos) e = query.size();
    if (query.compare(b, key.size(), key) == 0 && b + key.size() <= e) {
      if (found) return false;
      value = query.substr(b + key.size(), e - b - key.size());
      found = true;
    }
    b = e + 1;
  }
  return found;
}

std::string Response(const char* status, const char* type, const std::string& body, const char* extra = "") {
  // no-referrer: the page's URL holds the token; nosniff and DENY: the answers are what they say, not framed.
  std::string r = std::string("HTTP/1.1 ") + status + "\r\nContent-Type: " + type;
  r += "\r\nCache-Control: no-store\r\nReferrer-Policy: no-referrer\r\nX-Content-Type-Options: nosniff\r\n";
  r += "X-Frame-Options: DENY\r\n";
  r += extra;
  r += "Connection: close\r\nContent-Length: " + std::to_string(body.size()) + "\r\n\r\n";
  return r + body;
}

HttpAnswer Plain(int status, const char* status_line, const char* body, const char* extra = "") {
  return HttpAnswer{Response(status_line, "text/plain", body, extra), false, status};
}

}  // namespace

std::string PlainResponse(const char* status, const std::string& body) {
  return Response(status, "text/plain", body);
}

bool SameSecret(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;  // the token's length is no secret
  unsigned diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    diff |= static_cast<unsigned>(static_cast<unsigned char>(a[i]) ^ static_cast<unsigned char>(b[i]));
  }
  return diff == 0;
}

HttpParse ParseHttpRequest(const char* data, std::size_t len, std::size_t max_bytes, HttpRequest& req,
                           std::size_t& used) {
  const std::size_t scan = len < max_bytes ? len : max_bytes;
  std::size_t end = std::string::npos;
  for (std::size_t i = 0; i + 3 < scan; ++i) {
    if (data[i] == '\r' && data[i + 1] == '\n' && data[i + 2] == '\r' && data[i + 3] == '\n') {
      end = i;
      break;
    }
  }
  if (end == std::string::npos) return len >= max_bytes ? HttpParse::kTooLarge : HttpParse::kNeedMore;
  req = HttpRequest{};
  const std::string head(data, end);
  for (std::size_t i = 0; i < head.size(); ++i) {
    const char c = head[i];
    const bool crlf = (c == '\r' && i + 1 < head.size() && head[i + 1] == '\n') ||
                      (c == '\n' && i > 0 && head[i - 1] == '\r');
    if (((static_cast<unsigned char>(c) < 0x20 && c != '\t') || c == 0x7F) && !crlf) return HttpParse::kBad;
  }
  std::size_t eol = head.find("\r\n");
  if (eol == std::string::npos) eol = head.size();
  // Request line: METHOD SP origin-form SP HTTP/1.x (RFC 9112 section 3).
  const std::string line = head.substr(0, eol);
  const std::size_t sp1 = line.find(' ');
  const std::size_t sp2 = sp1 == std::string::npos ? std::string::npos : line.find(' ', sp1 + 1);
  if (sp1 == 0 || sp2 == std::string::npos || line.find(' ', sp2 + 1) != std::string::npos)
    return HttpParse::kBad;
  req.method = line.substr(0, sp1);
  const std::string target = line.substr(sp1 + 1, sp2 - sp1 - 1);
  req.version = line.substr(sp2 + 1);
  for (const char c : req.method) {
    if (!IsTokenChar(c)) return HttpParse::kBad;
  }
  if (target.empty() || target[0] != '/' || req.version.size() != 8 ||
      req.version.compare(0, 7, "HTTP/1.") != 0 || (req.version[7] != '0' && req.version[7] != '1')) {
    return HttpParse::kBad;
  }
  const std::size_t q = target.find('?');
  req.path = target.substr(0, q);
  if (q != std::string::npos) req.query = target.substr(q + 1);
  bool has_key = false;
  std::size_t b = eol + 2;
  while (b < head.size()) {
    std::size_t e = head.find("\r\n", b);
    if (e == std::string::npos) e = head.size();
    const std::size_t colon = head.find(':', b);
    if (colon == std::string::npos || colon >= e || colon == b) return HttpParse::kBad;  // also obs-fold
    for (std::size_t i = b; i < colon; ++i) {
      if (!IsTokenChar(head[i])) return HttpParse::kBad;
    }
    const std::string name = Lower(head.substr(b, colon - b));
    std::size_t vb = colon + 1, ve = e;
    while (vb < ve && (head[vb] == ' ' || head[vb] == '\t')) ++vb;
    while (ve > vb && (head[ve - 1] == ' ' || head[ve - 1] == '\t')) --ve;
    const std::string value = head.substr(vb, ve - vb);
    if (name == "host") {
      if (req.has_host) return HttpParse::kBad;
      req.has_host = true;
      req.host = value;
    } else if (name == "origin") {
      if (req.has_origin) return HttpParse::kBad;
      req.has_origin = true;
      req.origin = value;
    } else if (name == "sec-websocket-key") {
      if (has_key) return HttpParse::kBad;
      has_key = true;
      req.ws_key = value;
    } else if (name == "upgrade") {
      req.upgrade = value;
    } else if (name == "connection") {
      req.connection = req.connection.empty() ? value : req.connection + "," + value;
    } else if (name == "sec-websocket-version") {
      req.ws_version = value;
    }
    b = e + 2;
  }
  used = end + 4;
  return HttpParse::kRequest;
}

HttpAnswer Answer(const HttpRequest& req, const ServerView& view) {
  const std::string port = std::to_string(view.port);
  const std::string host = Lower(req.host);
  const std::string origin = Lower(req.origin);
  if (!req.has_host) return Plain(400, "400 Bad Request", "Host header required\n");
  if (host != "127.0.0.1:" + port && host != "localhost:" + port &&
      !(view.port == 80 && (host == "127.0.0.1" || host == "localhost"))) {
    return Plain(421, "421 Misdirected Request", "this server answers to 127.0.0.1 and localhost only\n");
  }
  if (req.has_origin && origin != "http://127.0.0.1:" + port && origin != "http://localhost:" + port &&
      !(view.port == 80 && (origin == "http://127.0.0.1" || origin == "http://localhost"))) {
    return Plain(403, "403 Forbidden", "cross-origin request refused\n");
  }
  if (req.method != "GET") return Plain(405, "405 Method Not Allowed", "only GET\n", "Allow: GET\r\n");
  if (req.path == "/" || req.path == "/index.html") {
    return HttpAnswer{Response("200 OK", "text/html; charset=utf-8", view.page), false, 200};
  }
  if (req.path != "/state" && req.path != "/ws") return Plain(404, "404 Not Found", "not found\n");
  std::string token;
  if (view.token.empty() || !QueryParam(req.query, "token", token) || !SameSecret(token, view.token)) {
    return Plain(403, "403 Forbidden", "token missing or wrong: open the URL tnav panel printed\n");
  }
  if (req.path == "/state") return HttpAnswer{Response("200 OK", "application/json", view.state), false, 200};
  // RFC 6455 section 4.2.1: a GET of HTTP/1.1 with Upgrade: websocket, Connection: Upgrade, a 16-byte key.
  if (req.version != "HTTP/1.1" || !ListHas(req.upgrade, "websocket") ||
      !ListHas(req.connection, "upgrade") || req.ws_key.size() != 24 ||
      req.ws_key.compare(22, 2, "==") != 0) {
    return Plain(400, "400 Bad Request", "WebSocket upgrade expected\n");
  }
  if (req.ws_version != "13") {
    return Plain(426, "426 Upgrade Required", "WebSocket version 13 only\n", "Sec-WebSocket-Version: 13\r\n");
  }
  const std::string accept = WebSocketAccept(req.ws_key);
  return HttpAnswer{
      "HTTP/1.1 101 Switching Protocols\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
      "Sec-WebSocket-Accept: " +
          accept + "\r\n\r\n",
      true, 101};
}

}  // namespace tn::host::panel
