#include "drivers/common/sensor_health.hpp"

#include <cmath>

namespace tn::drivers {

const char* ToString(SensorState s) {
  switch (s) {
    case SensorState::kOk:
      return "ok";
    case SensorState::kUninitialised:
      return "uninitialised";
    case SensorState::kStale:
      return "stale";
    case SensorState::kOutOfRange:
      return "out of range";
    case SensorState::kSaturated:
      return "saturated";
    case SensorState::kStuck:
      return "stuck";
    case SensorState::kCorrupt:
      return "corrupt";
    case SensorState::kTimeout:
      return "timeout";
    case SensorState::kNoAnswer:
      return "no answer";
  }
  return "unknown";
}

void RecordSample(SensorHealth& h, SensorState s, std::uint64_t t_us) {
  h.state = s;
  if (s == SensorState::kOk) {
    ++h.good_samples;
    h.consecutive_bad = 0;
    h.last_good_us = t_us;
  } else {
    ++h.bad_samples;
    if (h.consecutive_bad < 0xFFFFFFFFu) ++h.consecutive_bad;
  }
}

SensorState AssessHealth(const SensorHealth& h, std::uint64_t now_us, std::uint64_t max_age_us) {
  if (!h.initialised) return h.state == SensorState::kOk ? SensorState::kUninitialised : h.state;
  if (h.state != SensorState::kOk) return h.state;
  if (now_us > h.last_good_us && now_us - h.last_good_us > max_age_us) return SensorState::kStale;
  return SensorState::kOk;
}

SensorState StateFromStatus(Status s) {
  switch (s) {
    case Status::kOk:
      return SensorState::kOk;
    case Status::kTimeout:
      return SensorState::kTimeout;
    case Status::kCorrupt:
      return SensorState::kCorrupt;
    case Status::kOutOfRange:
      return SensorState::kOutOfRange;
    default:
      return SensorState::kNoAnswer;
  }
}

}  // namespace tn::drivers

namespace tn::drivers {

void SignalMonitor::Sample(const float* v, std::size_t n, std::uint64_t t_us) {
  if (v == nullptr || n == 0) return;
  if (n > 3) n = 3;
  SensorState s = SensorState::kOk;
  bool same = have_;
  for (std::size_t k = 0; k < n; ++k) {
    const float x = v[k];
    if (!std::isfinite(x)) {
      s = SensorState::kCorrupt;
    } else if (limits_.saturation > 0.0f && (x >= limits_.saturation || x <= -limits_.saturation) &&
               s == SensorState::kOk) {
      s = SensorState::kSaturated;
    }
    if (!(x == last_[k])) same = false;
  }
  if (have_ && !same) varied_ = true;
  repeats_ = same ? static_cast<std::uint16_t>(repeats_ < 0xFFFF ? repeats_ + 1 : repeats_) : 0;
  if (s == SensorState::kOk && varied_ && limits_.stuck_samples != 0 &&
      repeats_ + 1u >= limits_.stuck_samples) {
    s = SensorState::kStuck;
  }
  if (s != sample_state_) {
    // A stuck run began at its first identical sample.
    bad_since_us_ = s == SensorState::kStuck ? first_same_us_ : t_us;
  }
  if (!same) first_same_us_ = t_us;
  sample_state_ = s;
  for (std::size_t k = 0; k < n; ++k) last_[k] = v[k];
  have_ = true;
  last_us_ = t_us;
  ++samples_;
}

SensorState SignalMonitor::State(std::uint64_t now_us) const {
  if (!have_) return SensorState::kUninitialised;
  if (sample_state_ != SensorState::kOk) return sample_state_;
  if (limits_.silent_us != 0 && now_us > last_us_ && now_us - last_us_ > limits_.silent_us)
    return SensorState::kStale;
  return SensorState::kOk;
}

std::uint64_t SignalMonitor::SinceUs(std::uint64_t now_us) const {
  const SensorState s = State(now_us);
  if (s == SensorState::kStale) return last_us_;
  return s == SensorState::kOk || s == SensorState::kUninitialised ? 0 : bad_since_us_;
}

}  // namespace tn::drivers
