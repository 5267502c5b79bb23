#include "host_sim/models/scp1000_model.hpp"

#include <cmath>

namespace tn::host {

bool Scp1000Model::StartupRunning() const {
  return fault == Fault::kStartupHang || clock_.NowNs() - reset_ns_ < 60'000'000;
}

void Scp1000Model::Advance() {
  if (fault == Fault::kNoData) return;
  if (operation != 0x09 && operation != 0x0A) return;
  const std::uint64_t period = operation == 0x09 ? 111'111'111ull : 555'555'556ull;
  const std::uint64_t now = clock_.NowNs();
  if (next_ns_ == 0) next_ns_ = now + period;
  for (int k = 0; now >= next_ns_ && k < 4; ++k) {
    next_ns_ += period;
    if (drdy_) rterr_ = true;
    ++measurements;
    if (!(fault == Fault::kStuck && measured_)) {
      // Sensor noise of a few counts keeps consecutive readings apart.
      const double n = static_cast<double>((measurements * 7919u) % 5u) - 2.0;
      p_raw_ = static_cast<std::uint32_t>(std::lround(pressure_pa * 4.0 + n)) & 0x7FFFFu;
      t_raw_ = static_cast<std::uint16_t>(std::lround(temperature_c * 20.0)) & 0x3FFFu;
    }
    measured_ = true;
    drdy_ = true;
  }
  if (now >= next_ns_) next_ns_ = now + period;
}

drivers::Status Scp1000Model::DoTransfer(const std::uint8_t* tx, std::uint8_t* rx, std::size_t len) {
  if (rx) {
    for (std::size_t i = 0; i < len; ++i) rx[i] = fault == Fault::kNoAnswer ? 0xFF : 0x00;
  }
  if (fault == Fault::kNoAnswer) return drivers::Status::kOk;
  if (!tx) {
    V("frame without an address byte");
    return drivers::Status::kOk;
  }
  Advance();
  const std::uint8_t a = tx[0];
  if (a & 0x01) V("address byte bit 0 must be 0");
  const bool write = (a & 0x02) != 0;
  const std::uint8_t reg = static_cast<std::uint8_t>(a >> 2);
  const bool wide = reg == 0x20 || reg == 0x21;
  const bool known = reg <= 0x04 || reg == 0x06 || reg == 0x07 || reg == 0x1F || wide;
  if (!known) {
    V("unknown register " + std::to_string(reg));
    return drivers::Status::kOk;
  }
  if (len != (wide ? 3u : 2u))
    V("frame length " + std::to_string(len) + " for register " + std::to_string(reg));
  if (write) {
    if (reg == 0x00 || reg == 0x04 || reg == 0x07 || reg == 0x1F || wide) {
      V("write to read-only register " + std::to_string(reg));
      return drivers::Status::kOk;
    }
    WriteRegister(reg, len > 1 ? tx[1] : 0);
    return drivers::Status::kOk;
  }
  if (!rx) return drivers::Status::kOk;
  const std::uint16_t value = ReadRegister(reg);
  if (wide && len >= 3) {
    rx[1] = static_cast<std::uint8_t>(value >> 8);
    rx[2] = static_cast<std::uint8_t>(value);
  } else if (len >= 2) {
    rx[1] = static_cast<std::uint8_t>(value);
  }
  return drivers::Status::kOk;
}

// A write to OPERATION (0x03) or RSTR (0x06); the other writable registers are not modelled.
void Scp1000Model::WriteRegister(std::uint8_t reg, std::uint8_t v) {
  if (reg == 0x03) {
    static constexpr std::uint8_t kOps[] = {0x00, 0x01, 0x02, 0x05, 0x06, 0x07, 0x09, 0x0A, 0x0B, 0x0C, 0x0F};
    bool ok = false;
    for (std::uint8_t o : kOps) ok |= o == v;
    if (!ok) V("OPERATION value not in table 13");
    if (StartupRunning()) V("OPERATION written during start-up");
    if (v != 0 && operation != 0 && v != operation) V("mode change without OPERATION 0x00 first");
    operation = v;
    next_ns_ = clock_.NowNs() + (v == 0x09 ? 111'111'111ull : 555'555'556ull);
  } else if (reg == 0x06 && (v & 0x01)) {
    reset_ns_ = clock_.NowNs();
    operation = 0;
    drdy_ = false;
    measured_ = false;
  }
}

// A register's value as read; reading STATUS clears RTERR, reading DATARD16 clears DRDY.
std::uint16_t Scp1000Model::ReadRegister(std::uint8_t reg) {
  std::uint16_t value = 0;
  switch (reg) {
    case 0x00:
      value = revid;
      break;
    case 0x04:
      value = 0;
      break;
    case 0x07:
      value = static_cast<std::uint16_t>((StartupRunning() ? 0x01 : 0) | (drdy_ ? 0x20 : 0) |
                                         (rterr_ ? 0x10 : 0));
      rterr_ = false;
      break;
    case 0x1F:
      value = measured_ ? static_cast<std::uint16_t>(p_raw_ >> 16)
                        : static_cast<std::uint16_t>(fault == Fault::kEepromError ? 0 : 1);
      break;
    case 0x20:
      value = static_cast<std::uint16_t>(p_raw_ & 0xFFFF);
      drdy_ = false;
      break;
    case 0x21:
      value = t_raw_;
      break;
    default:
      break;
  }
  return value;
}

}  // namespace tn::host
