#include "drivers/sht11/sht11.hpp"

namespace tn::drivers {

using namespace sht11;

namespace {
std::uint8_t Reverse8(std::uint8_t v) {
  std::uint8_t r = 0;
  for (int i = 0; i < 8; ++i) r = static_cast<std::uint8_t>((r << 1) | ((v >> i) & 1u));
  return r;
}
}  // namespace

std::uint8_t Sht11Crc(const std::uint8_t* bytes, std::size_t n, std::uint8_t status_low_nibble) {
  // Register starts as the status nibble with its bit order reversed (bit 0 -> bit 7 ...).
  std::uint8_t crc = Reverse8(static_cast<std::uint8_t>(status_low_nibble & 0x0Fu));
  for (std::size_t k = 0; k < n; ++k) {
    for (int i = 7; i >= 0; --i) {
      const bool in = ((bytes[k] >> i) & 1u) != 0;
      const bool top = (crc & 0x80u) != 0;
      crc = static_cast<std::uint8_t>(crc << 1);
      if (in != top) crc ^= 0x31u;  // x^5 + x^4 + 1 feedback taps
    }
  }
  return Reverse8(crc);
}

float Sht11TemperatureC(std::uint16_t so_t, float vdd_v) {
  static constexpr float kV[5] = {2.5f, 3.0f, 3.5f, 4.0f, 5.0f};
  static constexpr float kD1[5] = {-39.4f, -39.6f, -39.7f, -39.8f, -40.1f};
  float d1 = kD1[0];
  if (vdd_v >= kV[4]) {
    d1 = kD1[4];
  } else if (vdd_v > kV[0]) {
    for (int i = 0; i < 4; ++i) {
      if (vdd_v <= kV[i + 1]) {
        d1 = kD1[i] + (kD1[i + 1] - kD1[i]) * (vdd_v - kV[i]) / (kV[i + 1] - kV[i]);
        break;
      }
    }
  }
  return d1 + 0.01f * static_cast<float>(so_t);
}

float Sht11HumidityPercent(std::uint16_t so_rh, float temperature_c) {
  const float so = static_cast<float>(so_rh);
  const float linear = -2.0468f + 0.0367f * so - 1.5955e-6f * so * so;
  float rh = (temperature_c - 25.0f) * (0.01f + 0.00008f * so) + linear;
  if (rh > 99.0f) rh = 100.0f;  // datasheet section 4.1: saturated air
  if (rh < 0.0f) rh = 0.0f;
  return rh;
}

Status Sht11::Command(std::uint8_t cmd) {
  bus_.TransmissionStart();
  return bus_.WriteByte(cmd) ? Status::kOk : Status::kNack;
}

Status Sht11::ReadResult(std::uint8_t cmd, std::uint16_t& value) {
  const std::uint8_t msb = bus_.ReadByte(true);
  const std::uint8_t lsb = bus_.ReadByte(true);
  const std::uint8_t crc = bus_.ReadByte(false);  // no ACK after the CRC ends the transmission
  const std::uint8_t frame[3] = {cmd, msb, lsb};
  if (Sht11Crc(frame, 3, static_cast<std::uint8_t>(status_ & 0x0Fu)) != crc) return Status::kCorrupt;
  value = static_cast<std::uint16_t>((msb << 8) | lsb);
  const std::uint16_t limit = cmd == kMeasureT ? 0x3FFFu : 0x0FFFu;  // 14-bit T, 12-bit RH
  if (value > limit) return Status::kCorrupt;
  return Status::kOk;
}

Status Sht11::Init() {
  health_ = SensorHealth{};
  stuck_.Reset();
  phase_ = Phase::kIdle;
  bus_.Init();
  bus_.ConnectionReset();
  bus_.TransmissionStart();
  if (!bus_.WriteByte(kReadStatus)) {
    health_.state = SensorState::kNoAnswer;
    return Status::kUnavailable;
  }
  const std::uint8_t st = bus_.ReadByte(true);
  const std::uint8_t crc = bus_.ReadByte(false);
  const std::uint8_t frame[2] = {kReadStatus, st};
  if (Sht11Crc(frame, 2, static_cast<std::uint8_t>(st & 0x0Fu)) != crc) {
    health_.state = SensorState::kCorrupt;
    return Status::kCorrupt;
  }
  status_ = st;
  // Bit 0: 1 = low resolution (8/12 bit); bit 2: heater on (table 3). Either means someone else configured
  // it.
  if (st & 0x05u) {
    health_.state = SensorState::kOutOfRange;
    return Status::kOutOfRange;
  }
  MarkInitialised(health_, bus_.clock().NowUs());
  return Status::kOk;
}

Status Sht11::Fail(Status s, SensorState st, Sht11Sample& out) {
  phase_ = Phase::kIdle;
  out.state = st;
  RecordSample(health_, st, bus_.clock().NowUs());
  bus_.ConnectionReset();  // datasheet 3.4: recover the interface after a lost transfer
  return s;
}

Status Sht11::Update(Sht11Sample& out) {
  const std::uint64_t now = bus_.clock().NowUs();
  if (!health_.initialised) return Status::kUnavailable;
  switch (phase_) {
    case Phase::kIdle: {
      const Status s = Command(kMeasureT);
      if (s != Status::kOk) return Fail(s, SensorState::kNoAnswer, out);
      phase_ = Phase::kWaitT;
      started_us_ = now;
      return Status::kBusy;
    }
    case Phase::kWaitT:
    case Phase::kWaitRh: {
      const bool t = phase_ == Phase::kWaitT;
      if (!bus_.WaitDataLow(0, 1)) {
        if (now - started_us_ > (t ? p_.timeout_t_us : p_.timeout_rh_us)) {
          return Fail(Status::kTimeout, SensorState::kTimeout, out);
        }
        return Status::kBusy;
      }
      std::uint16_t v = 0;
      const Status s = ReadResult(t ? kMeasureT : kMeasureRh, v);
      if (s != Status::kOk) return Fail(s, SensorState::kCorrupt, out);
      if (t) {
        so_t_ = v;
        const Status c = Command(kMeasureRh);
        if (c != Status::kOk) return Fail(c, SensorState::kNoAnswer, out);
        phase_ = Phase::kWaitRh;
        started_us_ = now;
        return Status::kBusy;
      }
      phase_ = Phase::kIdle;
      out = Sht11Sample{};
      out.t_us = now;
      out.so_t = so_t_;
      out.so_rh = v;
      out.temperature_c = Sht11TemperatureC(so_t_, p_.vdd_v);
      out.humidity_percent = Sht11HumidityPercent(v, out.temperature_c);
      SensorState st = SensorState::kOk;
      // Operating range -40..123.8 degC (table 1); RH_linear below 0 means a broken reading.
      if (out.temperature_c < -40.0f || out.temperature_c > 123.8f || v < 100) st = SensorState::kOutOfRange;
      if (stuck_.Update((static_cast<std::uint32_t>(so_t_) << 16) | v) && st == SensorState::kOk) {
        st = SensorState::kStuck;
      }
      out.state = st;
      RecordSample(health_, st, now);
      return st == SensorState::kOk ? Status::kOk : Status::kOutOfRange;
    }
  }
  return Status::kBusy;
}

}  // namespace tn::drivers
