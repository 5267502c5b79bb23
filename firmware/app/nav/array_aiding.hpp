// The ARRAY AIDING setting (the array-rate aiding of the gyro bias, NavSystem::SetArrayAiding) as a stored
// block of the settings tail (firmware/app/calibration/calibration_set.hpp, beside AIR FUSION's), so that it
// comes back after a reset; and the noise scale of the array's rate products. Off the 200 Hz path (-Os on the
// board).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>

#include "firmware/app/status.hpp"

namespace tn::app {
struct UnitContext;
}

namespace tn::app::nav {

/// Stored block: "TNAR" magic, version 1, flags (bit 0 enabled), two zero bytes; calibration::kTailBlockBytes
/// long. No block stored: off (no benefit measured on the generated drives: docs/navigation.md, "Array-rate
/// aiding").
inline constexpr std::uint32_t kArrayAidingMagic = 0x52414E54u;  // "TNAR"
[[nodiscard]] bool EncodeArrayAiding(bool enabled, std::uint8_t* out, std::size_t cap);
/// False (out unchanged) on a short block, a wrong magic or version, or unknown flag bits.
[[nodiscard]] bool DecodeArrayAiding(const std::uint8_t* data, std::size_t len, bool& enabled);

/// The stored setting (off when none is stored or the storage is unavailable).
bool LoadArrayAiding(UnitContext& unit);
/// Stores `enabled` (the other settings of the tail kept). Errors: those of calibration::SaveTailBlock.
Status StoreArrayAiding(UnitContext& unit, bool enabled);

/// The 1-sigma of one entry of W = A P for the decoder's pseudo-inverse P (N x 3) and a per-axis reading
/// noise sigma_accel_mps2: sigma_accel sqrt(max_k (P^T P)_kk) [rad/s^2] (math/ins ArrayRateSample; 0.49 for
/// 5 mg on the 100 mm cube, P^T P = 100 I).
float ArrayRateStd_radps2(const Eigen::Matrix<float, 4, 3>& P, float sigma_accel_mps2);

}  // namespace tn::app::nav
