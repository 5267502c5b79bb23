#include "firmware/app/nav/array_aiding.hpp"

#include <cmath>

#include "drivers/common/little_endian.hpp"
#include "firmware/app/calibration/calibration_set.hpp"
#include "firmware/app/nav/array_filter_memory.hpp"
#include "firmware/app/nav/nav_system.hpp"

namespace tn::app::nav {
namespace {

constexpr std::uint8_t kVersion = 1;
constexpr std::uint8_t kEnabled = 1u << 0;
constexpr std::uint8_t kDecoderAlgebraic = 0;
constexpr std::uint8_t kDecoderFilter = 1;

}  // namespace

bool EncodeArraySettings(const ArraySettings& s, std::uint8_t* out, std::size_t cap) {
  if (out == nullptr || cap < calibration::kTailBlockBytes) return false;
  drivers::PutLe32(out, kArrayAidingMagic);
  out[4] = kVersion;
  out[5] = s.aiding ? kEnabled : 0u;
  out[6] = s.filter ? kDecoderFilter : kDecoderAlgebraic;
  out[7] = 0;
  return true;
}

bool DecodeArraySettings(const std::uint8_t* data, std::size_t len, ArraySettings& out) {
  if (data == nullptr || len < calibration::kTailBlockBytes) return false;
  if (drivers::GetLe32(data) != kArrayAidingMagic || data[4] != kVersion || (data[5] & ~kEnabled) != 0 ||
      data[6] > kDecoderFilter) {
    return false;
  }
  out.aiding = (data[5] & kEnabled) != 0;
  out.filter = data[6] == kDecoderFilter;
  return true;
}

bool EncodeArrayAiding(bool enabled, std::uint8_t* out, std::size_t cap) {
  ArraySettings s;
  s.aiding = enabled;
  return EncodeArraySettings(s, out, cap);
}

bool DecodeArrayAiding(const std::uint8_t* data, std::size_t len, bool& enabled) {
  ArraySettings s;
  if (!DecodeArraySettings(data, len, s)) return false;
  enabled = s.aiding;
  return true;
}

ArraySettings LoadArraySettings(UnitContext& unit) {
  ArraySettings s;
  std::uint8_t block[calibration::kTailBlockBytes];
  if (calibration::LoadTailBlock(unit, kArrayAidingMagic, block) == Status::kOk) {
    static_cast<void>(DecodeArraySettings(block, sizeof block, s));
  }
  return s;
}

bool LoadArrayAiding(UnitContext& unit) { return LoadArraySettings(unit).aiding; }

namespace {

Status StoreSettings(UnitContext& unit, const ArraySettings& s) {
  std::uint8_t block[calibration::kTailBlockBytes];
  if (!EncodeArraySettings(s, block, sizeof block)) return Status::kInvalidArgument;
  return calibration::SaveTailBlock(unit, block);
}

}  // namespace

Status StoreArrayAiding(UnitContext& unit, bool enabled) {
  ArraySettings s = LoadArraySettings(unit);
  s.aiding = enabled;
  return StoreSettings(unit, s);
}

Status StoreArrayFilter(UnitContext& unit, bool filter) {
  ArraySettings s = LoadArraySettings(unit);
  s.filter = filter;
  return StoreSettings(unit, s);
}

// ARRAY DECODER's switch (off the 200 Hz path, -Os on the board; the set-up, InstallArrayFilter, is in
// array_filter_decode.cpp: ArrayRateFilter::Create shares Eigen instances with the -O2 decoder).
Status NavSystem::SetArrayFilter(bool on) {
  if (array_filter_ == nullptr || !array_filter_->ready) return on ? Status::kUnavailable : Status::kOk;
  ArrayFilterMemory& m = *array_filter_;
  if (on && !m.on) {
    m.filter.Reset();  // switched on: starts at rest
    m.have_time = false;
    m.next_part = 0;
  }
  m.on = on;
  return Status::kOk;
}

bool NavSystem::array_filter() const { return array_filter_ != nullptr && array_filter_->on; }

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
