// Pin-level model of the DS1620 (see drivers/ds1620/ds1620.hpp for the datasheet sections). Checks: DQ driven
// by the controller at every rising CLK edge of a command or written data; only table-4 commands; write
// transfers complete (8 or 9 data bits) before RST falls; no EEPROM write while NVB is set; config writes
// keep CPU = 1; CLK high/low >= 285 ns (fCLK <= 1.75 MHz). Output bits on falling edges, LSB first, DQ Hi-Z
// with RST low. Continuous conversions every 750 ms; THF/TLF sticky flags; T_COM output with TH/TL
// hysteresis.
#pragma once

#include <cstdint>
#include <string>

#include "host_sim/models/pin_net.hpp"

namespace tn::host {

class Ds1620Model : public PinListener {
 public:
  enum class Fault : std::uint8_t { kNone, kNoAnswer, kEepromStuck, kNoConversion };
  Ds1620Model(PinNet& net, int rst, int clk, int dq);
  double temperature_c = 25.0;
  Fault fault = Fault::kNone;
  std::uint8_t config = 0x08;                    ///< factory: CPU = 0, 1SHOT = 0, fixed bits 1 0
  std::uint16_t th = 0x0FF & 0x1FF, tl = 0x1F6;  // arbitrary power-on EEPROM contents (127.5 / -5 degC)
  std::uint32_t eeprom_writes = 0;
  std::uint32_t conversions = 0;
  bool tcom = false;  ///< T_COM pin
  std::uint16_t count_per_c = 100;
  void OnEdge(int line, bool level) override;
  void OnPoll() override { Update(); }

 private:
  enum class St : std::uint8_t { kIdle, kCmd, kRead, kWrite, kDone };
  void Update();
  void OnReset(bool level, std::uint64_t now);
  void OnClockRise(std::uint64_t now);
  void StartCommand(std::uint64_t now);
  void V(const std::string& w) { net_.Violation("DS1620", w); }
  void Out() {
    if (fault == Fault::kNoAnswer) return;
    net_.SetDrive(dq_, slot_, ((out_ >> out_bit_) & 1u) ? Drive::kHigh : Drive::kLow);
  }
  PinNet& net_;
  int rst_, clk_, dq_, slot_;
  St st_ = St::kIdle;
  int bits_ = 0;
  std::uint8_t cmd_ = 0;
  std::uint16_t in_ = 0;
  int in_bits_expected_ = 0;
  std::uint16_t out_ = 0;
  int out_bit_ = 0, out_bits_ = 0;
  bool converting_ = false;
  std::uint64_t conv_done_ns_ = 0;
  std::uint64_t nvb_until_ns_ = 0;
  std::uint16_t temp_reg_ = 0, remain_ = 0;
  ClockTiming timing_;
};

}  // namespace tn::host
