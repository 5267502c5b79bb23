// The AIR FUSION setting (the unit's airspeed update, NavSystem::SetAirFusion) as a stored block of the
// settings tail (firmware/app/calibration/calibration_set.hpp: after the calibration, beside the telemetry
// output's block), so that it comes back after a reset. Off the 200 Hz path (-Os on the board).
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/app/format.hpp"
#include "firmware/app/nav/nav_system.hpp"
#include "firmware/app/status.hpp"

namespace tn::app {
struct UnitContext;
}

namespace tn::app::nav {

/// Stored block: "TNAS" magic, version 1, flags (bit 0 enabled, 1 learn_scale, 2 sideslip), two zero bytes;
/// calibration::kTailBlockBytes long.
inline constexpr std::uint32_t kAirFusionMagic = 0x53414E54u;  // "TNAS"
[[nodiscard]] bool EncodeAirFusion(const AirFusionSettings& s, std::uint8_t* out, std::size_t cap);
/// False (out unchanged) on a short block, a wrong magic or version, or unknown flag bits.
[[nodiscard]] bool DecodeAirFusion(const std::uint8_t* data, std::size_t len, AirFusionSettings& out);

/// The stored setting (the defaults when none is stored or the storage is unavailable).
AirFusionSettings LoadAirFusion(UnitContext& unit);
/// Stores `s` (the other settings of the tail kept). Errors: those of calibration::SaveTailBlock.
Status StoreAirFusion(UnitContext& unit, const AirFusionSettings& s);

/// The direction the wind blows from (true, meteorological: opposite to the air mass velocity
/// wind_ned_mps), [0, 360) deg, and its speed [m/s].
float WindFromDeg(const NavState& s);
float WindSpeed_mps(const NavState& s);

/// The console's wind fields (AIR, EKF): " wind_n_mps .. wind_e_mps .. wind_speed_mps .. wind_from_deg ..
/// wind_std_mps N E airspeed_scale .. scale_std .. held 0|1", no newline.
void WriteWind(TextOut& out, const NavState& s);

}  // namespace tn::app::nav
