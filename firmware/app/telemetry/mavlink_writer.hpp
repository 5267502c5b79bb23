// MAVLink 2 frames (common dialect) from the unit's solution: pure code, no heap. The message ids, CRC_EXTRA,
// lengths and wire field order come from the official message definitions at build time
// (mavlink/gen_mavlink.py -> generated/mavlink_messages.hpp); docs/telemetry.md lists what each field
// carries.
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/app/telemetry/solution.hpp"
#include "generated/mavlink_messages.hpp"

namespace tn::app::telemetry::mavlink {

inline constexpr std::uint8_t kStx = 0xFD;     ///< MAVLink 2 start byte
inline constexpr std::size_t kHeaderLen = 10;  ///< STX .. msgid (no signing)
inline constexpr std::size_t kMaxFrame = kHeaderLen + kMaxPayload + 2;
inline constexpr std::uint8_t kSystemId = 1;
inline constexpr std::uint8_t kComponentId = 1;  ///< MAV_COMP_ID_AUTOPILOT1: the unit is the vehicle's source

/// CRC-16/MCRF4XX (X.25 polynomial 0x1021 reflected, init 0xFFFF, no final xor), as MAVLink's crc_accumulate:
/// "123456789" -> 0x6F91.
std::uint16_t Crc16(const std::uint8_t* data, std::size_t len, std::uint16_t crc = 0xFFFF);

/// Frames a packed payload (`len` bytes, trailing zero bytes dropped as MAVLink 2 requires, at least one
/// kept) into `out`; returns the frame length, 0 when `cap` is too small.
std::size_t FramePayload(std::uint32_t msg_id, std::uint8_t crc_extra, const std::uint8_t* payload,
                         std::size_t len, std::uint8_t seq, std::uint8_t* out, std::size_t cap);

template <typename Msg>
std::size_t Frame(const Msg& m, std::uint8_t seq, std::uint8_t* out, std::size_t cap) {
  std::uint8_t payload[Msg::kMaxLen];
  const std::size_t len = Pack(m, payload);
  return FramePayload(Msg::kId, Msg::kCrcExtra, payload, len, seq, out, cap);
}

/// Unit status the solution does not carry (SYS_STATUS).
struct UnitStatus {
  std::uint16_t load_permille = 0;  ///< scheduler CPU load over the last second [0.1 %]
  std::uint32_t dropped_bytes = 0;  ///< telemetry bytes dropped (link too slow)
  std::uint32_t sent_bytes = 0;
};

Heartbeat MakeHeartbeat(const Solution& s);
SysStatus MakeSysStatus(const Solution& s, const UnitStatus& u);
Attitude MakeAttitude(const Solution& s);
AttitudeQuaternion MakeAttitudeQuaternion(const Solution& s);
GlobalPositionInt MakeGlobalPositionInt(const Solution& s);  ///< send only when s.position_valid
GpsRawInt MakeGpsRawInt(const Solution& s);
VfrHud MakeVfrHud(const Solution& s);
ScaledPressure MakeScaledPressure(const Solution& s);
HighresImu MakeHighresImu(const Solution& s);
/// WIND_COV (231): the estimated wind (air mass velocity north, east; down 0: the estimator has no vertical
/// wind), horizontal accuracy = its 1-sigma, variability unknown (NaN), altitude MSL. Send only when
/// s.wind_valid (AIR FUSION on, aligned).
WindCov MakeWindCov(const Solution& s);

}  // namespace tn::app::telemetry::mavlink
