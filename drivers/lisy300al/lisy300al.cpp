#include "drivers/lisy300al/lisy300al.hpp"

#include "math/units.hpp"

namespace tn::drivers {

namespace {
constexpr float kRadPerDeg = math::kRadPerDegF;
}

float Lisy300RateRadps(std::uint16_t code, const Lisy300Params& p) {
  const float volts = (static_cast<float>(code) - p.zero_rate_code) * (p.supply_v / 1024.0f);
  return volts / p.sensitivity_v_per_dps * kRadPerDeg;
}

SensorState Lisy300Classify(std::uint16_t code, const Lisy300Params& p) {
  if (code == 0 || code >= kAdc101s021MaxCode) return SensorState::kSaturated;
  const float dps = Lisy300RateRadps(code, p) / kRadPerDeg;
  if (dps >= p.full_scale_dps || dps <= -p.full_scale_dps) return SensorState::kSaturated;
  return SensorState::kOk;
}

Status Lisy300::Init() {
  health_ = SensorHealth{};
  stuck_.Reset();
  Status s = Status::kOk;
  std::uint16_t code = 0;
  for (int i = 0; i < 4 && s == Status::kOk; ++i) s = adc_.Read(code);
  if (s != Status::kOk) {
    health_.state = SensorState::kNoAnswer;
    return Status::kUnavailable;
  }
  MarkInitialised(health_, clock_.NowUs());
  return Status::kOk;
}

Status Lisy300::Read(Lisy300Sample& out) {
  out = Lisy300Sample{};
  out.t_us = clock_.NowUs();
  const Status s = adc_.Read(out.code);
  SensorState st = StateFromStatus(s);
  if (s == Status::kCorrupt) st = SensorState::kNoAnswer;
  if (s == Status::kOk) {
    st = Lisy300Classify(out.code, p_);
    if (stuck_.Update(out.code) && st == SensorState::kOk) st = SensorState::kStuck;
    out.omega_sensor_radps = Lisy300RateRadps(out.code, p_);
  }
  if (!health_.initialised && st == SensorState::kOk) st = SensorState::kUninitialised;
  out.state = st;
  RecordSample(health_, st, out.t_us);
  if (s != Status::kOk) return s;
  return st == SensorState::kOk ? Status::kOk : Status::kOutOfRange;
}

}  // namespace tn::drivers
