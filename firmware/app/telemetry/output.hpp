// Telemetry output of the unit (OUTPUT NMEA|MAVLINK [rate_hz], OUTPUT OFF): the solution encoded as NMEA 0183
// sentences or MAVLink 2 frames on a telemetry port (board: USART6 PC6/PC7, docs/wiring.md; tetranav-sim:
// --telemetry FILE|PTY|udp:127.0.0.1:PORT).
//
// Never blocks: the 50 Hz telemetry task encodes whole sentences/frames into a bounded queue (kQueueBytes); a
// sentence that does not fit is dropped whole and its bytes counted; the queue drains into the port's own
// transmit buffer as fast as the port accepts bytes (a port that accepts nothing only makes the drop count
// grow). The profile and rate are stored with the settings (after the calibration in the record store:
// calibration::SaveTail).
#pragma once

#include <cstddef>
#include <cstdint>

#include "drivers/bus/interfaces.hpp"
#include "firmware/app/format.hpp"
#include "firmware/app/ring_buffer.hpp"
#include "firmware/app/status.hpp"

namespace tn::app {
struct UnitContext;
}

namespace tn::app::telemetry {

enum class Profile : std::uint8_t { kOff = 0, kNmea = 1, kMavlink = 2 };
const char* ToString(Profile p);  ///< "OFF", "NMEA", "MAVLINK"

inline constexpr std::uint32_t kDefaultNmeaHz = 5;
inline constexpr std::uint32_t kMaxNmeaHz = 10;  ///< the whole set is ~600 B: 10 Hz is 6 KB/s of 11.5
inline constexpr std::uint32_t kDefaultMavlinkHz = 10;
inline constexpr std::uint32_t kMaxMavlinkHz = 50;
inline constexpr std::size_t kQueueBytes = 2048;
inline constexpr std::uint32_t kBaud = 115200;

struct OutputSettings {
  Profile profile = Profile::kOff;
  std::uint32_t rate_hz = 0;  ///< 1..kMaxNmeaHz / 1..kMaxMavlinkHz; 0 with kOff
};

/// kInvalidArgument for a rate outside the profile's range.
Status Validate(const OutputSettings& s);

/// Stored-settings block (the record tail): "TNOS" magic, version 1, profile, rate (u16), little endian.
inline constexpr std::size_t kSettingsBytes = 8;
[[nodiscard]] bool EncodeSettings(const OutputSettings& s, std::uint8_t* out, std::size_t cap);
/// False (out unchanged) on a wrong magic/version or invalid values.
[[nodiscard]] bool DecodeSettings(const std::uint8_t* data, std::size_t len, OutputSettings& out);

struct OutputCounters {
  std::uint32_t messages = 0;          ///< sentences/frames queued
  std::uint32_t dropped_messages = 0;  ///< sentences/frames that did not fit the queue
  std::uint32_t dropped_bytes = 0;
  std::uint64_t sent_bytes = 0;  ///< bytes the port accepted
};

class Output {
 public:
  /// Applies `s` now (not stored). kInvalidArgument (nothing changed) for bad settings.
  Status Configure(const OutputSettings& s, std::uint64_t now_us);
  /// Configure + store. On a storage error the new settings stay active and the error is returned.
  Status ConfigureAndStore(UnitContext& unit, const OutputSettings& s);
  const OutputSettings& settings() const { return settings_; }
  const OutputCounters& counters() const { return counters_; }
  std::size_t Queued() const { return queue_.Size() + (pending_len_ - pending_off_); }

  /// The task body: encodes what is due at `now_us`, then drains the queue into `port` (null: no port; the
  /// queue is emptied and nothing is sent, STATUS shows "port none").
  void Step(UnitContext& unit, drivers::Uart* port, std::uint64_t now_us);

  /// Queues `len` bytes whole or drops them (counted). Exposed for tests.
  bool Queue(const std::uint8_t* data, std::size_t len);
  /// Moves queued bytes into `port` until it accepts no more.
  void Drain(drivers::Uart& port);

 private:
  void StepNmea(UnitContext& unit, std::uint64_t now_us);
  void StepMavlink(UnitContext& unit, std::uint64_t now_us);

  OutputSettings settings_;
  OutputCounters counters_;
  RingBuffer<kQueueBytes> queue_;
  std::uint8_t pending_[64] = {};  ///< bytes popped but not yet accepted by the port
  std::size_t pending_len_ = 0, pending_off_ = 0;
  std::uint64_t next_nmea_us_ = 0;
  static constexpr std::size_t kMavGroups = 5;
  std::uint64_t next_mav_us_[kMavGroups] = {};
  std::uint8_t mav_seq_ = 0;
};

/// A unit's telemetry output and port (Services::telemetry, firmware/app/services.hpp).
struct OutputRuntime {
  bool loaded = false;            ///< the stored settings were read (on first use)
  drivers::Uart* port = nullptr;  ///< null: none
  Output output;
};

/// The output of `unit` (unit.telemetry; the stored settings are loaded on first use).
Output& OutputFor(UnitContext& unit);
/// The platform's telemetry port (null: none; tetranav-sim without --telemetry).
void SetPort(UnitContext& unit, drivers::Uart* port);
drivers::Uart* PortOf(UnitContext& unit);
/// The telemetry task's body (firmware/app/tasks/telemetry.cpp, 50 Hz): OutputFor(unit).Step on the port.
void Step(UnitContext& unit, std::uint64_t now_us);
/// One STATUS line: profile, rate, queued, sent and dropped bytes.
void PrintStatusLine(UnitContext& unit, TextOut& out);

}  // namespace tn::app::telemetry
