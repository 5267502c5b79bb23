#include "drivers/mpxv7002dp/mpxv7002dp.hpp"

namespace tn::drivers {

float Mpxv7002DifferentialPa(std::uint16_t out_code, std::uint16_t supply_code) {
  if (supply_code == 0) return 0.0f;
  const float ratio = static_cast<float>(out_code) / static_cast<float>(supply_code);
  return (ratio - 0.5f) / 0.2f * 1000.0f;
}

float Mpxv7002SupplyV(std::uint16_t supply_code, const Mpxv7002Params& p) {
  return Mcp3204Volts(supply_code, p.adc_vref_v) / p.divider;
}

Status Mpxv7002::Init() {
  health_ = SensorHealth{};
  stuck_.Reset();
  if (p_.out_channel >= kMcp3204Channels || p_.supply_channel >= kMcp3204Channels ||
      p_.out_channel == p_.supply_channel || !(p_.divider > 0.0f)) {
    return Status::kInvalidArgument;
  }
  std::uint16_t vs = 0;
  Status s = adc_.Read(p_.supply_channel, true, vs);
  if (s == Status::kCorrupt) s = Status::kUnavailable;
  if (s != Status::kOk) {
    health_.state = SensorState::kNoAnswer;
    return s;
  }
  const float v = Mpxv7002SupplyV(vs, p_);
  if (!(v >= p_.min_supply_v && v <= p_.max_supply_v)) {
    health_.state = SensorState::kOutOfRange;
    return Status::kOutOfRange;
  }
  MarkInitialised(health_, clock_.NowUs());
  return Status::kOk;
}

Status Mpxv7002::Read(Mpxv7002Sample& out) {
  out = Mpxv7002Sample{};
  out.t_us = clock_.NowUs();
  Status s = adc_.Read(p_.supply_channel, true, out.supply_code);
  if (s == Status::kOk) s = adc_.Read(p_.out_channel, true, out.out_code);
  if (s != Status::kOk) {
    out.state = SensorState::kNoAnswer;
    RecordSample(health_, out.state, out.t_us);
    return s;
  }
  out.supply_v = Mpxv7002SupplyV(out.supply_code, p_);
  out.dp_pa = Mpxv7002DifferentialPa(out.out_code, out.supply_code) - p_.zero_offset_pa;
  SensorState st = SensorState::kOk;
  if (!(out.supply_v >= p_.min_supply_v && out.supply_v <= p_.max_supply_v)) {
    st = SensorState::kOutOfRange;
  } else if (out.out_code == 0 || out.out_code >= kMcp3204MaxCode || out.dp_pa > p_.full_scale_pa ||
             out.dp_pa < -p_.full_scale_pa) {
    st = SensorState::kSaturated;
  }
  if (stuck_.Update((static_cast<std::uint32_t>(out.supply_code) << 16) | out.out_code) &&
      st == SensorState::kOk) {
    st = SensorState::kStuck;
  }
  if (!health_.initialised && st == SensorState::kOk) st = SensorState::kUninitialised;
  out.state = st;
  RecordSample(health_, st, out.t_us);
  return st == SensorState::kOk ? Status::kOk : Status::kOutOfRange;
}

}  // namespace tn::drivers
