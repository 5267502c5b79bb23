#include "drivers/ds1620/ds1620.hpp"

#include <cmath>

namespace tn::drivers {

using namespace ds1620;

float Ds1620RegisterToC(std::uint16_t reg9) {
  int v = reg9 & 0x1FF;
  if (v & 0x100) v -= 0x200;
  return static_cast<float>(v) * 0.5f;
}

Status Ds1620CToRegister(float temp_c, std::uint16_t& reg9) {
  if (!(temp_c >= -55.0f && temp_c <= 125.0f)) return Status::kOutOfRange;
  const long half = std::lround(temp_c * 2.0f);
  reg9 = static_cast<std::uint16_t>(static_cast<unsigned long>(half) & 0x1FFu);
  return Status::kOk;
}

float Ds1620HighResC(std::uint16_t reg9, std::uint16_t count_remain, std::uint16_t count_per_c) {
  if (count_per_c == 0) return Ds1620RegisterToC(reg9);
  const float truncated = std::floor(Ds1620RegisterToC(reg9));
  return truncated - 0.25f + static_cast<float>(count_per_c - count_remain) / static_cast<float>(count_per_c);
}

std::uint16_t Ds1620::Transfer(std::uint8_t cmd, std::uint8_t read_bits) {
  rst_.Set(true);
  bus_.Gap();  // tCC: RST to CLK set-up
  bus_.Write(cmd, 8, BitOrder::kLsbFirst, /*turnaround=*/read_bits > 0);
  std::uint16_t v = 0;
  if (read_bits)
    v = static_cast<std::uint16_t>(bus_.Read(read_bits, BitOrder::kLsbFirst, ReadPhase::kSampleThenPulse));
  bus_.Gap();
  rst_.Set(false);
  bus_.Gap();  // tRST: RST inactive time
  return v;
}

void Ds1620::WriteCmd(std::uint8_t cmd, std::uint16_t data, std::uint8_t data_bits) {
  rst_.Set(true);
  bus_.Gap();
  bus_.Write(cmd, 8, BitOrder::kLsbFirst, false);
  bus_.Write(data, data_bits, BitOrder::kLsbFirst, true);
  bus_.Gap();
  rst_.Set(false);
  bus_.Gap();
}

Status Ds1620::WaitNvb() {
  for (std::uint32_t waited = 0; waited <= p_.eeprom_timeout_us; waited += 1000) {
    bus_.clock().DelayUs(1000);
    const std::uint16_t cfg = Transfer(kReadConfig, 8);
    if ((cfg & 0x0Cu) != 0x08u) return Status::kUnavailable;
    if (!(cfg & kCfgNvb)) return Status::kOk;
  }
  return Status::kTimeout;
}

Status Ds1620::SetThermostat(float th_c, float tl_c) {
  std::uint16_t th = 0, tl = 0;
  if (Ds1620CToRegister(th_c, th) != Status::kOk || Ds1620CToRegister(tl_c, tl) != Status::kOk ||
      !(tl_c < th_c)) {
    return Status::kInvalidArgument;
  }
  const struct {
    std::uint8_t read, write;
    std::uint16_t value;
  } regs[2] = {{kReadTh, kWriteTh, th}, {kReadTl, kWriteTl, tl}};
  for (const auto& r : regs) {
    if ((Transfer(r.read, 9) & 0x1FFu) == r.value) continue;
    WriteCmd(r.write, r.value, 9);
    ++eeprom_writes_;
    const Status s = WaitNvb();
    if (s != Status::kOk) return s;
  }
  p_.th_c = th_c;
  p_.tl_c = tl_c;
  return Status::kOk;
}

Status Ds1620::Init() {
  health_ = SensorHealth{};
  rst_.Set(false);
  rst_.SetDirection(GpioPin::Direction::kOutput);
  bus_.Init();
  const std::uint16_t cfg = Transfer(kReadConfig, 8);
  auto fail = [this](Status s) {
    health_.state = s == Status::kTimeout ? SensorState::kTimeout : SensorState::kNoAnswer;
    return s;
  };
  if ((cfg & 0x0Cu) != 0x08u) return fail(Status::kUnavailable);  // a pulled-up DQ reads 0xFF: bit 2 set
  if ((cfg & (kCfgCpu | kCfg1Shot)) != kCfgCpu) {
    WriteCmd(kWriteConfig, kCfgCpu, 8);
    ++eeprom_writes_;
    const Status s = WaitNvb();
    if (s != Status::kOk) return fail(s);
  }
  const Status s = SetThermostat(p_.th_c, p_.tl_c);
  if (s == Status::kInvalidArgument) return s;
  if (s != Status::kOk) return fail(s);
  Transfer(kStartConvert, 0);
  MarkInitialised(health_, bus_.clock().NowUs());
  return Status::kOk;
}

Status Ds1620::Read(Ds1620Sample& out) {
  out = Ds1620Sample{};
  out.t_us = bus_.clock().NowUs();
  if (!health_.initialised) return Status::kUnavailable;
  const std::uint16_t cfg = Transfer(kReadConfig, 8);
  if ((cfg & 0x0Cu) != 0x08u) {
    out.state = SensorState::kNoAnswer;
    RecordSample(health_, out.state, out.t_us);
    return Status::kUnavailable;
  }
  if (!(cfg & kCfgDone)) return Status::kBusy;
  const std::uint16_t t = Transfer(kReadTemp, 9);
  const std::uint16_t remain = Transfer(kReadCounter, 9);
  const std::uint16_t slope = Transfer(kReadSlope, 9);
  out.temperature_c = Ds1620RegisterToC(t);
  out.temperature_fine_c = Ds1620HighResC(t, remain, slope);
  out.above_th = (cfg & kCfgThf) != 0;
  out.below_tl = (cfg & kCfgTlf) != 0;
  SensorState st = SensorState::kOk;
  if (out.temperature_c < -55.0f || out.temperature_c > 125.0f || slope == 0 || remain > slope) {
    st = SensorState::kOutOfRange;
  }
  out.state = st;
  RecordSample(health_, st, out.t_us);
  return st == SensorState::kOk ? Status::kOk : Status::kOutOfRange;
}

}  // namespace tn::drivers
