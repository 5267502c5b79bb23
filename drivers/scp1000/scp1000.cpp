#include "drivers/scp1000/scp1000.hpp"

namespace tn::drivers {

using namespace scp1000;

float Scp1000PressurePa(std::uint8_t datard8, std::uint16_t datard16) {
  const std::uint32_t raw = (static_cast<std::uint32_t>(datard8 & 0x07u) << 16) | datard16;
  return static_cast<float>(raw) * 0.25f;
}

float Scp1000TemperatureC(std::uint16_t tempout) {
  int raw = tempout & 0x3FFF;
  if (raw & 0x2000) raw -= 0x4000;
  return static_cast<float>(raw) / 20.0f;
}

Status Scp1000::Read8(std::uint8_t reg, std::uint8_t& v) {
  const std::uint8_t tx[2] = {Scp1000AddressByte(reg, false), 0};
  std::uint8_t rx[2] = {0, 0};
  const Status s = spi_.Transfer(tx, rx, 2);
  v = rx[1];
  return s;
}

Status Scp1000::Read16(std::uint8_t reg, std::uint16_t& v) {
  const std::uint8_t tx[3] = {Scp1000AddressByte(reg, false), 0, 0};
  std::uint8_t rx[3] = {0, 0, 0};
  const Status s = spi_.Transfer(tx, rx, 3);
  v = static_cast<std::uint16_t>((rx[1] << 8) | rx[2]);
  return s;
}

Status Scp1000::Write8(std::uint8_t reg, std::uint8_t v) {
  const std::uint8_t tx[2] = {Scp1000AddressByte(reg, true), v};
  return spi_.Transfer(tx, nullptr, 2);
}

Status Scp1000::Init() {
  health_ = SensorHealth{};
  stuck_.Reset();
  auto fail = [this](Status s) {
    health_.state = s == Status::kTimeout ? SensorState::kTimeout : SensorState::kNoAnswer;
    return s;
  };
  if (p_.mode != kOpHighSpeed && p_.mode != kOpHighResolution) return Status::kInvalidArgument;
  std::uint8_t st = kStatusStartup;
  Status s = Status::kOk;
  for (std::uint32_t waited = 0;; waited += 10'000) {
    if ((s = Read8(kStatus, st)) != Status::kOk) return fail(s);
    if (st == 0xFF) return fail(Status::kUnavailable);  // MISO pulled up, nothing driving it
    if (!(st & kStatusStartup)) break;
    if (waited >= p_.startup_timeout_us) return fail(Status::kTimeout);
    clock_.DelayUs(10'000);
  }
  if ((s = Read8(kRevid, revid_)) != Status::kOk) return fail(s);
  if (revid_ == 0x00 || revid_ == 0xFF) return fail(Status::kIdentityMismatch);
  std::uint8_t eeprom = 0;
  if ((s = Read8(kDataRd8, eeprom)) != Status::kOk) return fail(s);
  if (!(eeprom & 0x01u)) return fail(Status::kSelfTestFailed);
  if ((s = Write8(kOperation, kOpStop)) != Status::kOk || (s = Write8(kOperation, p_.mode)) != Status::kOk) {
    return fail(s);
  }
  last_data_us_ = clock_.NowUs();
  MarkInitialised(health_, last_data_us_);
  return Status::kOk;
}

Status Scp1000::Read(Scp1000Sample& out) {
  out = Scp1000Sample{};
  out.t_us = clock_.NowUs();
  if (!health_.initialised) return Status::kUnavailable;
  std::uint8_t st = 0;
  Status s = Read8(kStatus, st);
  if (s == Status::kOk && st == 0xFF) s = Status::kUnavailable;
  if (s != Status::kOk) {
    out.state = SensorState::kNoAnswer;
    RecordSample(health_, out.state, out.t_us);
    return s;
  }
  if (!(st & kStatusDrdy)) {
    if (out.t_us - last_data_us_ > p_.max_age_us) {
      out.state = SensorState::kTimeout;
      RecordSample(health_, out.state, out.t_us);
      last_data_us_ = out.t_us;
      return Status::kTimeout;
    }
    return Status::kBusy;
  }
  out.real_time_error = (st & kStatusRtErr) != 0;
  std::uint16_t temp = 0, p16 = 0;
  std::uint8_t p8 = 0;
  // DATARD16 last: reading it clears DRDY (modm and the datasheet's reading sequence agree).
  if ((s = Read16(kTempOut, temp)) != Status::kOk || (s = Read8(kDataRd8, p8)) != Status::kOk ||
      (s = Read16(kDataRd16, p16)) != Status::kOk) {
    out.state = SensorState::kNoAnswer;
    RecordSample(health_, out.state, out.t_us);
    return s;
  }
  last_data_us_ = out.t_us;
  out.pressure_pa = Scp1000PressurePa(p8, p16);
  out.temperature_c = Scp1000TemperatureC(temp);
  SensorState state = SensorState::kOk;
  if (!(out.pressure_pa >= p_.min_pressure_pa && out.pressure_pa <= p_.max_pressure_pa) ||
      !(out.temperature_c >= p_.min_temp_c && out.temperature_c <= p_.max_temp_c)) {
    state = SensorState::kOutOfRange;
  }
  const std::uint64_t packed =
      (static_cast<std::uint64_t>(p8 & 7u) << 32) | (static_cast<std::uint64_t>(p16) << 16) | temp;
  if (stuck_.Update(packed) && state == SensorState::kOk) state = SensorState::kStuck;
  out.state = state;
  RecordSample(health_, state, out.t_us);
  return state == SensorState::kOk ? Status::kOk : Status::kOutOfRange;
}

}  // namespace tn::drivers
