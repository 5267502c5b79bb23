#include "firmware/app/nav/array_aiding.hpp"

#include <cmath>

#include "drivers/common/little_endian.hpp"
#include "firmware/app/calibration/calibration_set.hpp"

namespace tn::app::nav {
namespace {

constexpr std::uint8_t kVersion = 1;
constexpr std::uint8_t kEnabled = 1u << 0;

}  // namespace

bool EncodeArrayAiding(bool enabled, std::uint8_t* out, std::size_t cap) {
  if (out == nullptr || cap < calibration::kTailBlockBytes) return false;
  drivers::PutLe32(out, kArrayAidingMagic);
  out[4] = kVersion;
  out[5] = enabled ? kEnabled : 0u;
  out[6] = 0;
  out[7] = 0;
  return true;
}

bool DecodeArrayAiding(const std::uint8_t* data, std::size_t len, bool& enabled) {
  if (data == nullptr || len < calibration::kTailBlockBytes) return false;
  if (drivers::GetLe32(data) != kArrayAidingMagic || data[4] != kVersion || (data[5] & ~kEnabled) != 0) {
    return false;
  }
  enabled = (data[5] & kEnabled) != 0;
  return true;
}

bool LoadArrayAiding(UnitContext& unit) {
  bool enabled = false;
  std::uint8_t block[calibration::kTailBlockBytes];
  if (calibration::LoadTailBlock(unit, kArrayAidingMagic, block) == Status::kOk) {
    static_cast<void>(DecodeArrayAiding(block, sizeof block, enabled));
  }
  return enabled;
}

Status StoreArrayAiding(UnitContext& unit, bool enabled) {
  std::uint8_t block[calibration::kTailBlockBytes];
  if (!EncodeArrayAiding(enabled, block, sizeof block)) return Status::kInvalidArgument;
  return calibration::SaveTailBlock(unit, block);
}

float ArrayRateStd_radps2(const Eigen::Matrix<float, 4, 3>& P, float sigma_accel_mps2) {
  float worst = 0.0f;
  for (int k = 0; k < 3; ++k) {
    float sum = 0.0f;
    for (int i = 0; i < 4; ++i) sum += P(i, k) * P(i, k);
    worst = sum > worst ? sum : worst;
  }
  return sigma_accel_mps2 * std::sqrt(worst);
}

}  // namespace tn::app::nav
