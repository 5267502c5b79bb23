// The synthetic demo recording checked against outside references: GeographicLib's geodesic distance for the
// path, the WGS84 Earth rate for the still gyros, GeographicLib's normal gravity for the still
// accelerometers, and an independently computed NMEA checksum and coordinate parse.
#include <gtest/gtest.h>

#include <GeographicLib/Geodesic.hpp>
#include <GeographicLib/NormalGravity.hpp>
#include <cmath>
#include <cstdlib>
#include <string>

#include "host_sim/synth_recording.hpp"

namespace {

using tn::drivers::recording::FrameType;
using tn::host::SynthParams;
using tn::host::SynthTruth;

struct Generated {
  tn::host::Recording rec;
  std::vector<SynthTruth> truth;
};

Generated Make(const SynthParams& p) {
  Generated g;
  std::string err;
  EXPECT_TRUE(tn::host::GenerateSynthRecording(p, g.rec, g.truth, err)) << err;
  return g;
}

TEST(SynthRecording, PathLengthMatchesSpeedProfileByGeodesic) {
  SynthParams p;
  p.duration_s = 60;
  p.seed = 0;
  const Generated g = Make(p);
  const auto& geod = GeographicLib::Geodesic::WGS84();
  double along_m = 0;
  for (std::size_t i = 1; i < g.truth.size(); ++i) {
    double s12;
    geod.Inverse(g.truth[i - 1].lat_deg, g.truth[i - 1].lon_deg, g.truth[i].lat_deg, g.truth[i].lon_deg, s12);
    along_m += s12;
  }
  // Closed form: still, then the raised-cosine acceleration covers V*T/2, then cruise at V.
  const double expected = p.cruise_speed_mps * (p.accel_s / 2 + (p.duration_s - p.still_s - p.accel_s));
  // The climb makes the 3-D path longer, but the geodesic is horizontal: speed is horizontal by construction.
  EXPECT_NEAR(along_m, expected, 0.01) << "horizontal path length";
  // Height: the climb ramps in over 5 s (half of it lost), then climb_rate.
  const double climb = p.climb_rate_mps * (p.duration_s - p.still_s - p.accel_s - 2.5);
  EXPECT_NEAR(g.truth.back().h_m - p.h0_m, climb, 1e-3);
}

TEST(SynthRecording, StillSensorsSeeEarthRateAndNormalGravity) {
  SynthParams p;
  p.duration_s = 10;
  p.seed = 0;
  const Generated g = Make(p);
  const double lat = p.lat0_deg * M_PI / 180;
  double gy, gz;
  GeographicLib::NormalGravity::WGS84().Gravity(p.lat0_deg, p.h0_m, gy, gz);
  const double g_mag = std::hypot(gy, gz);
  int gyros = 0, arrays = 0;
  for (const auto& f : g.rec.frames) {
    if (f.type == FrameType::kGyro) {
      const double w =
          std::sqrt(f.values[0] * f.values[0] + f.values[1] * f.values[1] + f.values[2] * f.values[2]);
      EXPECT_NEAR(w, 7.292115e-5, 1e-9);
      // Level body: z is down, so the body z rate is -Omega sin(lat).
      EXPECT_NEAR(f.values[2], -7.292115e-5 * std::sin(lat), 1e-9);
      ++gyros;
    } else if (f.type == FrameType::kAccelArray) {
      for (int i = 0; i < 4; ++i) {
        EXPECT_NEAR(f.values[3 * i + 2], -g_mag, 2e-6);  // float storage
        EXPECT_NEAR(std::hypot(f.values[3 * i], f.values[3 * i + 1]), 0.0, 2e-6);
      }
      ++arrays;
    }
  }
  EXPECT_EQ(gyros, 2001);
  EXPECT_EQ(arrays, 2001);
}

TEST(SynthRecording, NmeaSentencesCarryValidChecksumsAndTheTruePosition) {
  SynthParams p;
  p.duration_s = 50;
  p.seed = 0;
  const Generated g = Make(p);
  int ggas = 0;
  for (const auto& f : g.rec.frames) {
    if (f.type != FrameType::kGpsNmea) continue;
    const std::string s(f.text, f.text_len);
    ASSERT_EQ(s[0], '$');
    const auto star = s.find('*');
    ASSERT_NE(star, std::string::npos);
    unsigned x = 0;
    for (std::size_t i = 1; i < star; ++i) x ^= static_cast<unsigned char>(s[i]);
    EXPECT_EQ(x, std::strtoul(s.substr(star + 1).c_str(), nullptr, 16)) << s;
    if (s.rfind("$GPGGA", 0) == 0) {
      // $GPGGA,hhmmss.ss,ddmm.mmmmm,N,dddmm.mmmmm,E,...
      const int sec = std::atoi(s.substr(11, 2).c_str());
      const double lat = std::atof(s.substr(17, 2).c_str()) + std::atof(s.substr(19, 8).c_str()) / 60;
      const double lon = std::atof(s.substr(30, 3).c_str()) + std::atof(s.substr(33, 8).c_str()) / 60;
      const std::size_t k = static_cast<std::size_t>(ggas) * 200;
      ASSERT_LT(k, g.truth.size());
      EXPECT_EQ(sec, ggas % 60);
      EXPECT_NEAR(lat, g.truth[k].lat_deg, 1e-6) << s;
      EXPECT_NEAR(lon, g.truth[k].lon_deg, 1e-6) << s;
      ++ggas;
    }
  }
  EXPECT_EQ(ggas, 51);
}

TEST(SynthRecording, RejectsImpossibleParameters) {
  tn::host::Recording rec;
  std::vector<SynthTruth> truth;
  std::string err;
  SynthParams p;
  p.duration_s = std::nan("");
  EXPECT_FALSE(tn::host::GenerateSynthRecording(p, rec, truth, err));
  EXPECT_FALSE(err.empty());
  p = SynthParams{};
  p.lat0_deg = 89.9;
  EXPECT_FALSE(tn::host::GenerateSynthRecording(p, rec, truth, err));
}

}  // namespace
