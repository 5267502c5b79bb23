#include "firmware/app/telemetry/nmea_writer.hpp"

#include <cmath>
#include <cstdint>

#include "firmware/app/format.hpp"
#include "math/numeric.hpp"
#include "math/units.hpp"

namespace tn::app::telemetry::nmea {
namespace {

constexpr float kKnotsPerMps = 3600.0f / 1852.0f;  // 1 kn = 1852 m/h exactly
constexpr float kKmhPerMps = 3.6f;

// One sentence being built into the caller's buffer; any overflow makes Finish() return 0.
class Sentence {
 public:
  Sentence(char* out, std::size_t cap, const char* address) : out_(out), cap_(cap) {
    if (out_ != nullptr && cap_ > 0) out_[0] = '\0';
    Put('$');
    Str(address);
  }
  Sentence& Str(const char* s) {
    while (s != nullptr && *s != '\0') Put(*s++);
    return *this;
  }
  /// A new field: ',' then `s`.
  Sentence& F(const char* s) { return Put(',').Str(s); }
  Sentence& Empty() { return Put(','); }
  Sentence& Fixed(float v, unsigned decimals) {
    char b[32];
    if (!std::isfinite(v) || FormatFixed(v, decimals, b, sizeof b) == 0) return Empty();
    return F(b);
  }
  /// Unsigned integer with at least `digits` digits (zero padded).
  Sentence& Padded(std::uint32_t v, unsigned digits, bool new_field = true) {
    char b[16];
    std::size_t n = FormatUint(v, b, sizeof b);
    if (new_field) Put(',');
    for (std::size_t i = n; i < digits; ++i) Put('0');
    return Str(b);
  }
  std::size_t Finish() {
    if (!ok_ || len_ < 1) return Fail();
    const std::uint8_t cs = Checksum(out_ + 1, len_ - 1);
    static const char kHex[] = "0123456789ABCDEF";
    Put('*').Put(kHex[cs >> 4]).Put(kHex[cs & 15]).Put('\r').Put('\n');
    if (!ok_ || len_ + 1 > cap_) return Fail();
    out_[len_] = '\0';
    return len_;
  }

 private:
  Sentence& Put(char c) {
    if (out_ == nullptr || len_ + 1 >= cap_) {
      ok_ = false;
      return *this;
    }
    out_[len_++] = c;
    return *this;
  }
  std::size_t Fail() {
    if (out_ != nullptr && cap_ > 0) out_[0] = '\0';
    return 0;
  }
  char* out_;
  std::size_t cap_;
  std::size_t len_ = 0;
  bool ok_ = true;
};

// hhmmss.sss, or an empty field.
void Time(Sentence& w, const Solution& s) {
  if (!s.utc_valid) {
    w.Empty();
    return;
  }
  const UtcTime u = ToUtc(s.unix_ms);
  w.Padded(static_cast<std::uint32_t>(u.hour), 2)
      .Padded(static_cast<std::uint32_t>(u.minute), 2, false)
      .Padded(static_cast<std::uint32_t>(u.second), 2, false)
      .Str(".")
      .Padded(static_cast<std::uint32_t>(u.millisecond), 3, false);
}

// ddmm.mmmmmm,N / dddmm.mmmmmm,E (1e-6 minute = 1.9 mm), or two empty fields. Double on the target too: the
// micro-minute count of a longitude reaches 1.08e10 (34 bits); once per sentence at <= 10 Hz.
void LatLon(Sentence& w, double deg, bool is_lat) {
  if (!std::isfinite(deg)) {
    w.Empty().Empty();
    return;
  }
  const auto umin = static_cast<std::uint64_t>(std::llround(std::fabs(deg) * 60.0e6));
  const auto d = static_cast<std::uint32_t>(umin / 60000000u);
  const std::uint64_t rem = umin % 60000000u;
  w.Padded(d, is_lat ? 2 : 3)
      .Padded(static_cast<std::uint32_t>(rem / 1000000u), 2, false)
      .Str(".")
      .Padded(static_cast<std::uint32_t>(rem % 1000000u), 6, false);
  w.F(is_lat ? (deg < 0 ? "S" : "N") : (deg < 0 ? "W" : "E"));
}

// Variation: magnitude and E/W, or two empty fields.
void Variation(Sentence& w, const Solution& s) {
  if (!s.variation_valid) {
    w.Empty().Empty();
    return;
  }
  w.Fixed(std::fabs(s.variation_deg), 2).F(s.variation_deg < 0.0f ? "W" : "E");
}

const char* Mode(const Solution& s) {
  if (!s.position_valid) return "N";
  return s.dead_reckoning ? "E" : "A";
}

// The quotient in float, as before (one ulp from math::kDegPerRadF): the sentences stay digit for digit.
float Deg(float rad) { return rad * (180.0f / math::kPiF); }

}  // namespace

std::uint8_t Checksum(const char* body, std::size_t len) {
  std::uint8_t cs = 0;
  for (std::size_t i = 0; i < len && body != nullptr; ++i) cs ^= static_cast<std::uint8_t>(body[i]);
  return cs;
}

std::size_t Gga(const Solution& s, char* out, std::size_t cap) {
  Sentence w(out, cap, "INGGA");
  Time(w, s);
  if (!s.position_valid) {
    w.Empty().Empty().Empty().Empty().F("0").Empty().Empty().Empty().Empty().Empty().Empty().Empty().Empty();
    return w.Finish();
  }
  LatLon(w, s.lat_deg, true);
  LatLon(w, s.lon_deg, false);
  if (s.dead_reckoning) {
    w.F("6").F("00").Empty();
  } else {
    w.F("1").Padded(s.gps_sats > 99 ? 99u : s.gps_sats, 2);
    if (s.gps_hdop > 0.0f) {
      w.Fixed(s.gps_hdop, 1);
    } else {
      w.Empty();
    }
  }
  w.Fixed(s.alt_hae_m - s.geoid_sep_m, 3).F("M").Fixed(s.geoid_sep_m, 3).F("M").Empty().Empty();
  return w.Finish();
}

std::size_t Rmc(const Solution& s, char* out, std::size_t cap) {
  Sentence w(out, cap, "INRMC");
  Time(w, s);
  w.F(s.position_valid ? "A" : "V");
  if (s.position_valid) {
    LatLon(w, s.lat_deg, true);
    LatLon(w, s.lon_deg, false);
    w.Fixed(s.ground_speed_mps * kKnotsPerMps, 3).Fixed(s.track_deg, 2);
  } else {
    w.Empty().Empty().Empty().Empty().Empty().Empty();
  }
  if (s.utc_valid) {
    const UtcTime u = ToUtc(s.unix_ms);
    w.Padded(static_cast<std::uint32_t>(u.day), 2)
        .Padded(static_cast<std::uint32_t>(u.month), 2, false)
        .Padded(static_cast<std::uint32_t>(u.year % 100), 2, false);
  } else {
    w.Empty();
  }
  Variation(w, s);
  w.F(Mode(s));
  return w.Finish();
}

std::size_t Vtg(const Solution& s, char* out, std::size_t cap) {
  Sentence w(out, cap, "INVTG");
  if (s.position_valid) {
    w.Fixed(s.track_deg, 2).F("T");
    if (s.variation_valid) {
      float m = math::Wrap360Deg(s.track_deg - s.variation_deg);
      w.Fixed(m, 2);
    } else {
      w.Empty();
    }
    w.F("M")
        .Fixed(s.ground_speed_mps * kKnotsPerMps, 3)
        .F("N")
        .Fixed(s.ground_speed_mps * kKmhPerMps, 3)
        .F("K");
  } else {
    w.Empty().F("T").Empty().F("M").Empty().F("N").Empty().F("K");
  }
  w.F(Mode(s));
  return w.Finish();
}

std::size_t Zda(const Solution& s, char* out, std::size_t cap) {
  Sentence w(out, cap, "INZDA");
  Time(w, s);
  if (s.utc_valid) {
    const UtcTime u = ToUtc(s.unix_ms);
    w.Padded(static_cast<std::uint32_t>(u.day), 2)
        .Padded(static_cast<std::uint32_t>(u.month), 2)
        .Padded(static_cast<std::uint32_t>(u.year), 4)
        .F("00")
        .F("00");
  } else {
    w.Empty().Empty().Empty().Empty().Empty();
  }
  return w.Finish();
}

std::size_t Hdt(const Solution& s, char* out, std::size_t cap) {
  Sentence w(out, cap, "INHDT");
  if (s.attitude_valid) {
    w.Fixed(s.true_heading_deg, 2);
  } else {
    w.Empty();
  }
  w.F("T");
  return w.Finish();
}

std::size_t Mwv(const Solution& s, char* out, std::size_t cap) {
  if (!s.air_fusion) {
    if (out != nullptr && cap > 0) out[0] = '\0';
    return 0;
  }
  Sentence w(out, cap, "INMWV");
  if (s.wind_valid) {
    // 359.95 and above would print as 360.0: the angle field is 0..359.9.
    w.Fixed(s.wind_angle_deg >= 359.95f ? 0.0f : s.wind_angle_deg, 1)
        .F("T")
        .Fixed(s.wind_speed_mps, 1)
        .F("M")
        .F("A");
  } else {
    w.Empty().F("T").Empty().F("M").F("V");
  }
  return w.Finish();
}

std::size_t Hdg(const Solution& s, char* out, std::size_t cap) {
  Sentence w(out, cap, "INHDG");
  if (s.attitude_valid && s.variation_valid) {
    w.Fixed(s.magnetic_heading_deg, 2);
  } else {
    w.Empty();
  }
  w.Empty().Empty();  // deviation: the heading is already deviation-free (calibrated magnetometer + INS)
  Variation(w, s);
  return w.Finish();
}

std::size_t Xdr(const Solution& s, char* out, std::size_t cap) {
  Sentence w(out, cap, "INXDR");
  w.F("A");
  if (s.attitude_valid) {
    w.Fixed(Deg(s.roll_rad), 2);
  } else {
    w.Empty();
  }
  w.F("D").F("ROLL").F("A");
  if (s.attitude_valid) {
    w.Fixed(Deg(s.pitch_rad), 2);
  } else {
    w.Empty();
  }
  w.F("D").F("PTCH").F("P");
  if (s.air_valid) {
    w.Fixed(s.static_pa * 1e-5f, 5);
  } else {
    w.Empty();
  }
  w.F("B").F("BARO").F("C");
  if (s.air_valid) {
    w.Fixed(s.oat_c, 2);
  } else {
    w.Empty();
  }
  w.F("C").F("AIRT").F("H");
  if (s.humidity_valid) {
    w.Fixed(s.rh_pct, 1);
  } else {
    w.Empty();
  }
  w.F("P").F("HUMI");
  return w.Finish();
}

std::size_t Pov(const Solution& s, char* out, std::size_t cap) {
  Sentence w(out, cap, "POV");
  bool any = false;
  if (s.air_valid) {
    w.F("P").Fixed(s.static_pa * 0.01f, 2);
    w.F("Q").Fixed(s.diff_pa > 0.0f ? s.diff_pa : 0.0f, 1);
    w.F("E").Fixed(s.vs_mps, 2);
    w.F("T").Fixed(s.oat_c, 2);
    any = true;
  }
  if (s.humidity_valid) {
    w.F("H").Fixed(s.rh_pct, 1);
    any = true;
  }
  if (s.airspeed_valid) {
    w.F("S").Fixed(s.tas_mps * kKmhPerMps, 1);
    any = true;
  }
  if (!any) {
    if (out != nullptr && cap > 0) out[0] = '\0';
    return 0;  // nothing known: no sentence (an empty $POV carries nothing)
  }
  return w.Finish();
}

}  // namespace tn::app::telemetry::nmea
