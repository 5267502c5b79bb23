#include "drivers/hmc5883l/hmc5883l.hpp"

namespace tn::drivers {

using namespace hmc5883l;

std::uint8_t Hmc5883lCra(const Hmc5883lParams& p) {
  return static_cast<std::uint8_t>(((p.averaging & 3u) << 5) | ((p.rate & 7u) << 2));
}
std::uint8_t Hmc5883lCrb(const Hmc5883lParams& p) { return static_cast<std::uint8_t>((p.gain & 7u) << 5); }

std::array<std::int16_t, 3> Hmc5883lCountsXyz(const std::uint8_t d[6]) {
  auto be = [](std::uint8_t hi, std::uint8_t lo) {
    return static_cast<std::int16_t>(static_cast<std::uint16_t>((hi << 8) | lo));
  };
  return {be(d[0], d[1]), be(d[4], d[5]), be(d[2], d[3])};
}

float Hmc5883lFieldNt(std::int16_t counts, std::uint8_t gain) {
  return static_cast<float>(counts) / kGainLsbPerGauss[gain & 7u] * 1.0e5f;
}

bool Hmc5883lSelfTestInWindow(const std::array<std::int16_t, 3>& c, std::uint8_t gain) {
  const float scale = kGainLsbPerGauss[gain & 7u] / kGainLsbPerGauss[5];
  for (std::int16_t v : c) {
    const float f = static_cast<float>(v);
    if (f < 243.0f * scale || f > 575.0f * scale) return false;
  }
  return true;
}

Status Hmc5883l::WriteReg(std::uint8_t reg, std::uint8_t v) {
  const std::uint8_t tx[2] = {reg, v};
  return bus_.WriteRead(kHmc5883lAddress, tx, 2, nullptr, 0);
}

Status Hmc5883l::ReadRegs(std::uint8_t reg, std::uint8_t* out, std::size_t n) {
  return bus_.WriteRead(kHmc5883lAddress, &reg, 1, out, n);
}

Status Hmc5883l::WaitData(std::uint32_t timeout_us, std::uint8_t data[6]) {
  for (std::uint32_t waited = 0; waited <= timeout_us; waited += 1000) {
    std::uint8_t st = 0;
    Status s = ReadRegs(kRegStatus, &st, 1);
    if (s != Status::kOk) return s;
    if (st & kStatusRdy) return ReadRegs(kRegDataXMsb, data, 6);
    clock_.DelayUs(1000);
  }
  return Status::kTimeout;
}

Status Hmc5883l::Init() {
  health_ = SensorHealth{};
  stuck_.Reset();
  if (p_.gain > 7 || p_.rate > 6 || p_.averaging > 3) return Status::kInvalidArgument;
  auto fail = [this](Status s, SensorState st) {
    health_.state = st;
    return s;
  };
  std::uint8_t id[3] = {0, 0, 0};
  Status s = ReadRegs(kRegIdA, id, 3);
  if (s != Status::kOk) return fail(Status::kUnavailable, SensorState::kNoAnswer);
  if (id[0] != 'H' || id[1] != '4' || id[2] != '3')
    return fail(Status::kIdentityMismatch, SensorState::kNoAnswer);

  // Self test at gain 5, then 6 and 7 if an axis overflowed ("Self Test Operation"). Half the difference of a
  // positive-bias and a negative-bias measurement (MS = 01, 10) is the bias response alone, so the Earth's
  // field (up to 0.65 G) does not push a good part out of the 243..575 window.
  self_test_gain_ = 0;
  for (std::uint8_t gain = 5; gain <= 7 && self_test_gain_ == 0; ++gain) {
    std::array<std::int16_t, 3> biased[2];
    for (int sign = 0; sign < 2; ++sign) {
      const std::uint8_t cra = sign == 0 ? 0x71 : 0x72;
      if ((s = WriteReg(kRegCra, cra)) != Status::kOk ||
          (s = WriteReg(kRegCrb, static_cast<std::uint8_t>(gain << 5))) != Status::kOk ||
          (s = WriteReg(kRegMode, 0x00)) != Status::kOk) {
        return fail(Status::kUnavailable, SensorState::kNoAnswer);
      }
      std::uint8_t data[6];
      // 15 Hz: a measurement every 67 ms; the first after a gain or bias change is discarded.
      for (int k = 0; k < 2; ++k) {
        s = WaitData(200'000, data);
        if (s != Status::kOk)
          return fail(s == Status::kTimeout ? s : Status::kUnavailable, StateFromStatus(s));
      }
      biased[sign] = Hmc5883lCountsXyz(data);
    }
    std::array<std::int16_t, 3> response{};
    bool overflow = false;
    for (std::size_t a = 0; a < 3; ++a) {
      overflow |= biased[0][a] == kHmc5883lOverflow || biased[1][a] == kHmc5883lOverflow;
      response[a] = static_cast<std::int16_t>((biased[0][a] - biased[1][a]) / 2);
    }
    if (overflow) continue;
    if (Hmc5883lSelfTestInWindow(response, gain)) self_test_gain_ = gain;
    break;
  }
  // Leave self-test mode and configure the operating point.
  if ((s = WriteReg(kRegCra, Hmc5883lCra(p_))) != Status::kOk ||
      (s = WriteReg(kRegCrb, Hmc5883lCrb(p_))) != Status::kOk ||
      (s = WriteReg(kRegMode, 0x00)) != Status::kOk) {
    return fail(Status::kUnavailable, SensorState::kNoAnswer);
  }
  if (self_test_gain_ == 0) return fail(Status::kSelfTestFailed, SensorState::kNoAnswer);
  discard_next_ = true;  // new gain takes effect from the second measurement
  last_data_us_ = clock_.NowUs();
  MarkInitialised(health_, last_data_us_);
  return Status::kOk;
}

Status Hmc5883l::Read(Hmc5883lSample& out) {
  out = Hmc5883lSample{};
  out.t_us = clock_.NowUs();
  if (!health_.initialised) return Status::kUnavailable;
  std::uint8_t st = 0;
  Status s = ReadRegs(kRegStatus, &st, 1);
  if (s == Status::kOk && !(st & kStatusRdy)) {
    if (out.t_us - last_data_us_ > p_.max_age_us) {
      out.state = SensorState::kTimeout;
      RecordSample(health_, out.state, out.t_us);
      last_data_us_ = out.t_us;  // report once per max_age
      return Status::kTimeout;
    }
    return Status::kBusy;
  }
  std::uint8_t data[6];
  if (s == Status::kOk) s = ReadRegs(kRegDataXMsb, data, 6);
  if (s != Status::kOk) {
    out.state = SensorState::kNoAnswer;
    RecordSample(health_, out.state, out.t_us);
    return s;
  }
  last_data_us_ = out.t_us;
  if (discard_next_) {
    discard_next_ = false;
    return Status::kBusy;
  }
  out.counts = Hmc5883lCountsXyz(data);
  SensorState state = SensorState::kOk;
  for (int i = 0; i < 3; ++i) {
    const std::int16_t c = out.counts[static_cast<std::size_t>(i)];
    if (c == kHmc5883lOverflow) {
      out.overflow_mask = static_cast<std::uint8_t>(out.overflow_mask | (1u << i));
      state = SensorState::kSaturated;
    } else if (c < -2048 || c > 2047) {
      state = SensorState::kCorrupt;
    } else {
      out.mag_sensor_nt[static_cast<std::size_t>(i)] = Hmc5883lFieldNt(c, p_.gain);
    }
  }
  const std::uint64_t packed = (static_cast<std::uint64_t>(static_cast<std::uint16_t>(out.counts[0])) << 32) |
                               (static_cast<std::uint64_t>(static_cast<std::uint16_t>(out.counts[1])) << 16) |
                               static_cast<std::uint16_t>(out.counts[2]);
  if (stuck_.Update(packed) && state == SensorState::kOk) state = SensorState::kStuck;
  out.state = state;
  RecordSample(health_, state, out.t_us);
  return state == SensorState::kOk ? Status::kOk : Status::kOutOfRange;
}

}  // namespace tn::drivers
