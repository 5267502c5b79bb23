#include "firmware/app/nav/air_fusion.hpp"

#include <cmath>

#include "firmware/app/calibration/calibration_set.hpp"
#include "math/units.hpp"

namespace tn::app::nav {
namespace {

constexpr std::uint8_t kVersion = 1;
constexpr std::uint8_t kEnabled = 1u << 0, kLearnScale = 1u << 1, kSideslip = 1u << 2;

}  // namespace

bool EncodeAirFusion(const AirFusionSettings& s, std::uint8_t* out, std::size_t cap) {
  if (out == nullptr || cap < calibration::kTailBlockBytes) return false;
  for (int i = 0; i < 4; ++i) out[i] = static_cast<std::uint8_t>(kAirFusionMagic >> (8 * i));
  out[4] = kVersion;
  out[5] = static_cast<std::uint8_t>((s.enabled ? kEnabled : 0u) | (s.learn_scale ? kLearnScale : 0u) |
                                     (s.sideslip ? kSideslip : 0u));
  out[6] = 0;
  out[7] = 0;
  return true;
}

bool DecodeAirFusion(const std::uint8_t* data, std::size_t len, AirFusionSettings& out) {
  if (data == nullptr || len < calibration::kTailBlockBytes) return false;
  std::uint32_t magic = 0;
  for (int i = 0; i < 4; ++i) magic |= static_cast<std::uint32_t>(data[i]) << (8 * i);
  const std::uint8_t flags = data[5];
  if (magic != kAirFusionMagic || data[4] != kVersion ||
      (flags & ~(kEnabled | kLearnScale | kSideslip)) != 0) {
    return false;
  }
  out.enabled = (flags & kEnabled) != 0;
  out.learn_scale = (flags & kLearnScale) != 0;
  out.sideslip = (flags & kSideslip) != 0;
  return true;
}

AirFusionSettings LoadAirFusion(UnitContext& unit) {
  AirFusionSettings s;
  std::uint8_t block[calibration::kTailBlockBytes];
  if (calibration::LoadTailBlock(unit, kAirFusionMagic, block) == Status::kOk) {
    static_cast<void>(DecodeAirFusion(block, sizeof block, s));
  }
  return s;
}

Status StoreAirFusion(UnitContext& unit, const AirFusionSettings& s) {
  std::uint8_t block[calibration::kTailBlockBytes];
  if (!EncodeAirFusion(s, block, sizeof block)) return Status::kInvalidArgument;
  return calibration::SaveTailBlock(unit, block);
}

void WriteWind(TextOut& out, const NavState& s) {
  out.Str(" wind_n_mps ")
      .Fixed(s.wind_ned_mps[0], 2)
      .Str(" wind_e_mps ")
      .Fixed(s.wind_ned_mps[1], 2)
      .Str(" wind_speed_mps ")
      .Fixed(WindSpeed_mps(s), 2)
      .Str(" wind_from_deg ")
      .Fixed(WindFromDeg(s), 1)
      .Str(" wind_std_mps ")
      .Fixed(s.wind_std_ned_mps[0], 2)
      .Char(' ')
      .Fixed(s.wind_std_ned_mps[1], 2)
      .Str(" airspeed_scale ")
      .Fixed(s.airspeed_scale, 4)
      .Str(" scale_std ")
      .Fixed(s.airspeed_scale_std, 4)
      .Str(" held ")
      .Uint(s.wind_held ? 1u : 0u);
}

}  // namespace tn::app::nav
