#include "host_sim/models/sht11_model.hpp"

namespace tn::host {

std::uint8_t Sht11ModelCrc(const std::vector<std::uint8_t>& bytes, std::uint8_t status_low_nibble) {
  std::uint64_t m = 0;
  for (std::uint8_t b : bytes) m = (m << 8) | b;
  const unsigned n = static_cast<unsigned>(bytes.size() * 8);
  std::uint8_t init = 0;  // status nibble, bit order reversed, as the register's start value
  for (int i = 0; i < 4; ++i)
    init = static_cast<std::uint8_t>(init | (((status_low_nibble >> i) & 1u) << (7 - i)));
  std::uint64_t v = (m << 8) ^ (static_cast<std::uint64_t>(init) << n);
  for (int bit = static_cast<int>(n) + 7; bit >= 8; --bit) {
    if ((v >> bit) & 1u) v ^= 0x131ull << (bit - 8);
  }
  const auto r = static_cast<std::uint8_t>(v & 0xFF);
  std::uint8_t rev = 0;
  for (int i = 0; i < 8; ++i) rev = static_cast<std::uint8_t>((rev << 1) | ((r >> i) & 1u));
  return rev;
}

Sht11Model::Sht11Model(PinNet& net, int sck, int data)
    : net_(net), sck_(sck), data_(data), slot_(net.NewDriverSlot()) {
  net_.Attach(this);
}

void Sht11Model::PresentBit() {
  const bool bit = ((out_[out_i_] >> (7 - bits_)) & 1u) != 0;
  Drive(!bit);
}

void Sht11Model::OnPoll() {
  if (st_ != St::kMeasuring || fault == Fault::kNeverReady || net_.clock().NowNs() < done_ns_) return;
  ++measurements;
  const std::uint16_t v = cmd_ == 0x03 ? so_t : so_rh;
  out_ = {static_cast<std::uint8_t>(v >> 8), static_cast<std::uint8_t>(v & 0xFF)};
  std::uint8_t crc = Sht11ModelCrc({cmd_, out_[0], out_[1]}, static_cast<std::uint8_t>(status_ & 0x0F));
  if (fault == Fault::kBadCrc) crc ^= 0x01;
  out_.push_back(crc);
  out_i_ = 0;
  bits_ = 0;
  st_ = St::kSend;
  Drive(true);  // data ready: DATA low (the MSB's first bit, 0 for a 12/14-bit value)
}

void Sht11Model::OnDrive(int line, int slot, host::Drive d) {
  if (line == data_ && slot == 0 && d == host::Drive::kHigh && !reported_high_drive_) {
    net_.Violation("SHT11", "controller drove DATA high (open drain: pull low or release only)");
    reported_high_drive_ = true;
  }
}

void Sht11Model::OnEdge(int line, bool level) {
  if (line != sck_ && line != data_) return;
  const bool sck = net_.Level(sck_);
  if (line == sck_ && st_ == St::kMeasuring) {
    net_.Violation("SHT11", "SCK toggled while a measurement runs");
    return;
  }
  if (st_ == St::kIdle || st_ == St::kS1 || st_ == St::kS2 || st_ == St::kS3 || st_ == St::kS4) {
    return DetectStart(line, level, sck);
  }
  if (line != sck_) return;
  switch (st_) {
    case St::kCmd:
      return CommandClock(level);
    case St::kCmdAck:
      if (!level) CommandAcknowledged();
      return;
    case St::kSend:
      if (level) {
        ++bits_;
      } else if (bits_ < 8) {
        PresentBit();
      } else {
        Drive(false);  // release for the controller's ACK
        st_ = St::kSendAck;
      }
      return;
    case St::kSendAck:
      if (level) {
        ack_ = !net_.Level(data_);
      } else if (ack_ && out_i_ + 1 < out_.size()) {
        ++out_i_;
        bits_ = 0;
        st_ = St::kSend;
        PresentBit();
      } else {
        st_ = St::kIdle;
      }
      return;
    default:
      return;
  }
}

// Transmission Start detection (figure 9) from idle or after a finished exchange.
void Sht11Model::DetectStart(int line, bool level, bool sck) {
  if (line == data_ && !level && sck) {
    st_ = St::kS1;
  } else if (st_ == St::kS1 && line == sck_ && !level) {
    st_ = St::kS2;
  } else if (st_ == St::kS2 && line == sck_ && level) {
    st_ = St::kS3;
  } else if (st_ == St::kS3 && line == data_ && level && sck) {
    st_ = St::kS4;
  } else if (st_ == St::kS4 && line == sck_ && !level) {
    st_ = St::kCmd;
    bits_ = 0;
    cmd_ = 0;
  } else if (st_ != St::kIdle) {
    st_ = St::kIdle;
  }
}

// The command byte, MSB first on rising SCK; after the eighth bit the ACK for a known command.
void Sht11Model::CommandClock(bool level) {
  if (level) {
    cmd_ = static_cast<std::uint8_t>((cmd_ << 1) | (net_.Level(data_) ? 1u : 0u));
    ++bits_;
  } else if (bits_ == 8) {
    const bool known = cmd_ == 0x03 || cmd_ == 0x05 || cmd_ == 0x07 || cmd_ == 0x1E;
    if (cmd_ & 0xE0) net_.Violation("SHT11", "address bits must be 000");
    if (!known) net_.Violation("SHT11", "unknown command " + std::to_string(cmd_));
    if (!known || fault == Fault::kNoAnswer) {
      st_ = St::kIdle;
      return;
    }
    Drive(true);  // ACK
    st_ = St::kCmdAck;
  }
}

// The ACK's falling SCK: start a measurement, send the status register, or soft reset.
void Sht11Model::CommandAcknowledged() {
  Drive(false);
  if (cmd_ == 0x03 || cmd_ == 0x05) {
    st_ = St::kMeasuring;
    done_ns_ = net_.clock().NowNs() + (cmd_ == 0x03 ? t_measure_ns : rh_measure_ns);
  } else if (cmd_ == 0x07) {
    const std::uint8_t s = fault == Fault::kHeaterOn ? 0x04 : status_;
    out_ = {s, Sht11ModelCrc({0x07, s}, static_cast<std::uint8_t>(s & 0x0F))};
    if (fault == Fault::kBadCrc) out_[1] ^= 0x01;
    out_i_ = 0;
    bits_ = 0;
    st_ = St::kSend;
    PresentBit();
  } else {
    status_ = 0;  // soft reset
    st_ = St::kIdle;
  }
}

}  // namespace tn::host
