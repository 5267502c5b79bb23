// The ARRAY AIDING setting (the array-rate aiding of the gyro bias, NavSystem::SetArrayAiding) and the
// ARRAY DECODER setting (the algebraic decode or the array filter, NavSystem::SetArrayFilter) as one stored
// block of the settings tail (firmware/app/calibration/calibration_set.hpp, beside AIR FUSION's), so that
// they come back after a reset; and the noise scale of the array's rate products. Off the 200 Hz path (-Os on
// the board).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>

#include "firmware/app/status.hpp"

namespace tn::app {
struct UnitContext;
}

namespace tn::app::nav {

/// Stored block: "TNAR" magic, version 1, flags (bit 0 aiding enabled), the decoder (0 algebraic, 1 the
/// array filter; blocks stored before the setting existed hold 0), one zero byte;
/// calibration::kTailBlockBytes long. No block stored: aiding off (no benefit measured on the generated
/// drives: docs/navigation.md, "Array-rate aiding"), the algebraic decoder.
inline constexpr std::uint32_t kArrayAidingMagic = 0x52414E54u;  // "TNAR"

/// The two stored array settings.
struct ArraySettings {
  bool aiding = false;  ///< ARRAY AIDING ON
  bool filter = false;  ///< ARRAY DECODER FILTER (false: ALGEBRAIC)
};
[[nodiscard]] bool EncodeArraySettings(const ArraySettings& s, std::uint8_t* out, std::size_t cap);
/// False (out unchanged) on a short block, a wrong magic or version, unknown flag bits or decoder.
[[nodiscard]] bool DecodeArraySettings(const std::uint8_t* data, std::size_t len, ArraySettings& out);
/// The aiding flag alone (the decoder algebraic when encoding).
[[nodiscard]] bool EncodeArrayAiding(bool enabled, std::uint8_t* out, std::size_t cap);
[[nodiscard]] bool DecodeArrayAiding(const std::uint8_t* data, std::size_t len, bool& enabled);

/// The stored settings (the defaults when none are stored or the storage is unavailable).
ArraySettings LoadArraySettings(UnitContext& unit);
bool LoadArrayAiding(UnitContext& unit);
/// Stores `enabled`, keeping the stored decoder (and the other settings of the tail). Errors: those of
/// calibration::SaveTailBlock.
Status StoreArrayAiding(UnitContext& unit, bool enabled);
/// Stores the decoder (true: the filter), keeping the stored aiding. Errors: those of
/// calibration::SaveTailBlock.
Status StoreArrayFilter(UnitContext& unit, bool filter);

/// The 1-sigma of one entry of W = A P for the decoder's pseudo-inverse P (N x 3) and a per-axis reading
/// noise sigma_accel_mps2: sigma_accel sqrt(max_k (P^T P)_kk) [rad/s^2] (math/ins ArrayRateSample; 0.49 for
/// 5 mg on the 100 mm cube, P^T P = 100 I).
float ArrayRateStd_radps2(const Eigen::Matrix<float, 4, 3>& P, float sigma_accel_mps2);

}  // namespace tn::app::nav
