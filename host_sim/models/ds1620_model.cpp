#include "host_sim/models/ds1620_model.hpp"

#include <cmath>

namespace tn::host {

Ds1620Model::Ds1620Model(PinNet& net, int rst, int clk, int dq)
    : net_(net), rst_(rst), clk_(clk), dq_(dq), slot_(net.NewDriverSlot()) {
  net_.Attach(this);
}

void Ds1620Model::Update() {
  const std::uint64_t now = net_.clock().NowNs();
  if (fault != Fault::kEepromStuck && now >= nvb_until_ns_)
    config = static_cast<std::uint8_t>(config & ~0x10u);
  if (!converting_ || fault == Fault::kNoConversion) return;
  while (now >= conv_done_ns_) {
    ++conversions;
    const double t = temperature_c;
    temp_reg_ = static_cast<std::uint16_t>(static_cast<unsigned long>(std::lround(t * 2.0)) & 0x1FFu);
    // COUNT_REMAIN solving the datasheet's interpolation formula for the true temperature.
    const double truncated = std::floor(std::round(t * 2.0) / 2.0);
    remain_ = static_cast<std::uint16_t>(std::lround(count_per_c * (1.0 - (t - truncated + 0.25))));
    config = static_cast<std::uint8_t>(config | 0x80u);  // DONE
    auto reg_c = [](std::uint16_t r) {
      return ((r & 0x100) ? static_cast<int>(r) - 0x200 : static_cast<int>(r)) * 0.5;
    };
    const double tc = reg_c(temp_reg_);
    if (tc >= reg_c(th)) config |= 0x40, tcom = true;
    if (tc <= reg_c(tl)) config |= 0x20, tcom = false;
    conv_done_ns_ += 750'000'000ull;
    if (config & 0x01) {  // one-shot
      converting_ = false;
      break;
    }
  }
}

void Ds1620Model::OnEdge(int line, bool level) {
  const std::uint64_t now = net_.clock().NowNs();
  if (line == rst_) return OnReset(level, now);
  if (line != clk_ || !net_.Level(rst_)) return;
  if (timing_.Edge(now) < 285) V("CLK phase shorter than 285 ns");
  if (level) return OnClockRise(now);
  if (st_ == St::kRead) {  // falling edge: next output bit (bit 0 on the command's last falling edge)
    ++out_bit_;
    if (out_bit_ < out_bits_) {
      Out();
    } else {
      net_.SetDrive(dq_, slot_, Drive::kZ);
    }
  }
}

// RST high starts a transaction; RST low ends it, committing a complete EEPROM write.
void Ds1620Model::OnReset(bool level, std::uint64_t now) {
  Update();
  if (level) {
    st_ = St::kCmd;
    bits_ = 0;
    cmd_ = 0;
    timing_ = ClockTiming{};
    return;
  }
  if (st_ == St::kWrite) {
    if (bits_ != in_bits_expected_) {
      V("write aborted after " + std::to_string(bits_) + " data bits");
    } else if (config & 0x10) {
      V("EEPROM write while NVB set");
    } else {
      ++eeprom_writes;
      if (cmd_ == 0x01) th = in_ & 0x1FF;
      if (cmd_ == 0x02) tl = in_ & 0x1FF;
      if (cmd_ == 0x0C) {
        if (!(in_ & 0x02)) V("config write clears CPU: 3-wire interface would stop working");
        // THF and TLF are cleared by writing 0; CPU and 1SHOT are writable (table 3).
        config = static_cast<std::uint8_t>((config & (0x80 | (in_ & 0x60))) | 0x08 | (in_ & 0x03));
      }
      config |= 0x10;  // NVB
      nvb_until_ns_ = now + 10'000'000;
    }
  }
  st_ = St::kIdle;
  net_.SetDrive(dq_, slot_, Drive::kZ);
}

// Rising CLK: the controller's bit on DQ, a command bit or a data bit, LSB first.
void Ds1620Model::OnClockRise(std::uint64_t now) {
  if ((st_ == St::kCmd || st_ == St::kWrite) && net_.GetDrive(dq_, 0) == Drive::kZ) {
    V("DQ not driven by the controller at a rising CLK edge");
  }
  const bool bit = net_.Level(dq_);
  if (st_ == St::kCmd) {
    cmd_ = static_cast<std::uint8_t>(cmd_ | (bit ? 1u << bits_ : 0u));
    if (++bits_ == 8) {
      bits_ = 0;
      Update();
      StartCommand(now);
      out_bit_ = -1;
    }
  } else if (st_ == St::kWrite) {
    if (bits_ < in_bits_expected_) in_ = static_cast<std::uint16_t>(in_ | (bit ? 1u << bits_ : 0u));
    ++bits_;
  } else if (st_ == St::kDone) {
    V("clocks after a command that takes no data");
  }
}

// The command byte is complete: what the transaction does next (datasheet table 4).
void Ds1620Model::StartCommand(std::uint64_t now) {
  switch (cmd_) {
    case 0xAA:
      out_ = temp_reg_, out_bits_ = 9, st_ = St::kRead;
      break;
    case 0xA0:
      out_ = remain_, out_bits_ = 9, st_ = St::kRead;
      break;
    case 0xA9:
      out_ = count_per_c, out_bits_ = 9, st_ = St::kRead;
      break;
    case 0xA1:
      out_ = th, out_bits_ = 9, st_ = St::kRead;
      break;
    case 0xA2:
      out_ = tl, out_bits_ = 9, st_ = St::kRead;
      break;
    case 0xAC:
      out_ = config, out_bits_ = 8, st_ = St::kRead;
      break;
    case 0x01:
    case 0x02:
      in_ = 0, in_bits_expected_ = 9, st_ = St::kWrite;
      break;
    case 0x0C:
      in_ = 0, in_bits_expected_ = 8, st_ = St::kWrite;
      break;
    case 0xEE:
      converting_ = true;
      conv_done_ns_ = now + 750'000'000ull;
      st_ = St::kDone;
      break;
    case 0x22:
      converting_ = false, st_ = St::kDone;
      break;
    default:
      V("unknown command " + std::to_string(cmd_));
      st_ = St::kDone;
  }
}

}  // namespace tn::host
