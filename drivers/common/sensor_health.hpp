// Sensor health as a status value: every driver keeps one SensorHealth and reports it from CheckHealth().
// Nothing here blocks or asserts on sensor data (docs/conventions.md "Errors").
#pragma once

#include <cstddef>
#include <cstdint>

#include "drivers/bus/status.hpp"

namespace tn::drivers {

/// Worst current condition of one sensor, in order of severity (later entries are worse).
enum class SensorState : std::uint8_t {
  kOk = 0,
  kUninitialised,  ///< Init() not run or not successful yet
  kStale,          ///< no good sample within Params::max_age_us
  kOutOfRange,     ///< value outside the part's plausible range (e.g. reference channel off nominal)
  kSaturated,      ///< output at or beyond full scale / overflow code
  kStuck,          ///< identical raw output for too many consecutive samples
  kCorrupt,        ///< CRC or framing check failed
  kTimeout,        ///< device did not finish (conversion / data ready) in time
  kNoAnswer,       ///< bus error, NACK, or identity/self-test failed
};

const char* ToString(SensorState s);

/// Counters and last state of one sensor. Plain data; copied out by CheckHealth().
struct SensorHealth {
  SensorState state = SensorState::kUninitialised;  ///< state of the most recent sample (or of init)
  std::uint32_t good_samples = 0;                   ///< samples that passed every check
  std::uint32_t bad_samples = 0;                    ///< samples rejected for any reason
  std::uint32_t consecutive_bad = 0;                ///< bad samples since the last good one
  std::uint64_t last_good_us = 0;                   ///< Clock::NowUs() of the last good sample [us]
  bool initialised = false;                         ///< Init() succeeded
};

/// Records one sample outcome in `h`.
void RecordSample(SensorHealth& h, SensorState s, std::uint64_t t_us);

/// Init() succeeded at `t_us`: initialised, state kOk, and `t_us` counts as the last good sample (so the
/// sensor is not stale before its first reading).
inline void MarkInitialised(SensorHealth& h, std::uint64_t t_us) {
  h.initialised = true;
  h.state = SensorState::kOk;
  h.last_good_us = t_us;
}

/// State as seen at `now_us`: kStale when initialised but no good sample for more than `max_age_us`.
SensorState AssessHealth(const SensorHealth& h, std::uint64_t now_us, std::uint64_t max_age_us);

/// Maps a bus Status to the sensor state it implies.
SensorState StateFromStatus(Status s);

/// Counts consecutive identical raw readings; Update() returns true once `limit` repeats are reached.
/// A real analog sensor's noise changes at least one LSB between samples, so long exact repeats mean a stuck
/// converter or a dead line.
class StuckDetector {
 public:
  explicit StuckDetector(std::uint16_t limit) : limit_(limit) {}
  /// Always inlined: the 200 Hz H48C path (-O2) and the slower drivers (-Os) both call it, and the
  /// link-time optimised image must not hand one of them the other's out-of-line copy.
  [[gnu::always_inline]] bool Update(std::uint64_t raw) {
    if (have_ && raw == last_) {
      if (repeats_ < 0xFFFF) ++repeats_;
    } else {
      repeats_ = 0;
    }
    have_ = true;
    last_ = raw;
    return limit_ != 0 && repeats_ >= limit_;
  }
  void Reset() {
    have_ = false;
    repeats_ = 0;
  }
  std::uint16_t Repeats() const { return repeats_; }

 private:
  std::uint64_t last_ = 0;
  std::uint16_t limit_;
  std::uint16_t repeats_ = 0;
  bool have_ = false;
};

}  // namespace tn::drivers

namespace tn::drivers {

/// What one sensor's readings say about it (pure: fed timestamped samples, no clock of its own):
/// - kCorrupt: the last sample had a non-finite value;
/// - kSaturated: the last sample reached the full scale on an axis (|v| >= saturation);
/// - kStuck: `stuck_samples` consecutive samples identical on every axis, after the signal had changed at
/// least
///   once (a real sensor's noise changes its output every few samples; a constant synthetic feed, which never
///   changes, is not flagged, and a part dead from power-up is caught by its driver's identity/self-test);
/// - kStale (silent): no sample for more than `silent_us` after a first one (a sensor never seen is
/// kUninitialised). `SinceUs()` is when the current condition began: the first sample of the
/// saturated/stuck/corrupt run, or the last sample received for a silent sensor.
struct SignalLimits {
  float saturation = 0.0f;          ///< full-scale magnitude per axis (0: not checked)
  std::uint16_t stuck_samples = 0;  ///< identical consecutive samples that mean stuck (0: not checked)
  std::uint64_t silent_us = 0;      ///< longest normal gap between samples (0: not checked) [us]
};

class SignalMonitor {
 public:
  SignalMonitor() = default;
  explicit SignalMonitor(const SignalLimits& limits) : limits_(limits) {}

  /// One sample of `n` (1..3) channels at `t_us`.
  void Sample(const float* v, std::size_t n, std::uint64_t t_us);
  /// The condition at `now_us`, worst first: corrupt, saturated, stuck, silent (kStale), else kOk.
  SensorState State(std::uint64_t now_us) const;
  std::uint64_t SinceUs(std::uint64_t now_us) const;
  bool Seen() const { return have_; }
  std::uint32_t Samples() const { return samples_; }

 private:
  SignalLimits limits_{};
  float last_[3] = {};
  bool have_ = false, varied_ = false;
  std::uint16_t repeats_ = 0;
  SensorState sample_state_ = SensorState::kOk;  ///< of the last sample (corrupt/saturated/stuck/ok)
  std::uint64_t last_us_ = 0, bad_since_us_ = 0, first_same_us_ = 0;
  std::uint32_t samples_ = 0;
};

}  // namespace tn::drivers
