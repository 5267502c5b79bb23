// Pin-level model of the Sensirion SHT11 (SHT1x datasheet v5) on SCK and an open-drain DATA line with
// pull-up. Checks: the Transmission Start sequence (section 3.4, figure 9) before every command; address bits
// 000 and a known command (table 2); the controller never drives DATA high (section 3.3: only pull low, the
// pull-up makes the high level); no SCK activity while a measurement runs; the controller releases DATA while
// the sensor sends (contention on the net otherwise). Replies: ACK in the 9th clock of the command, DATA
// pulled low when a measurement is done, MSB, LSB, CRC, each byte continued only when the controller ACKs.
// The CRC is computed here by polynomial long division (M(x) x^8 + I(x) x^n mod x^8+x^5+x^4+1), an
// independent formulation from the driver's shift register.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "host_sim/models/pin_net.hpp"

namespace tn::host {

/// Sensirion CRC-8 by long division; returns the bit-reversed remainder as sent on the wire.
std::uint8_t Sht11ModelCrc(const std::vector<std::uint8_t>& bytes, std::uint8_t status_low_nibble);

class Sht11Model : public PinListener {
 public:
  enum class Fault : std::uint8_t { kNone, kNoAnswer, kBadCrc, kNeverReady, kHeaterOn };
  Sht11Model(PinNet& net, int sck, int data);
  std::uint16_t so_t = 6400;   ///< raw 14-bit temperature to report
  std::uint16_t so_rh = 1500;  ///< raw 12-bit humidity to report
  Fault fault = Fault::kNone;
  std::uint32_t measurements = 0;
  std::uint64_t t_measure_ns = 210'000'000;  ///< typical 14-bit time
  std::uint64_t rh_measure_ns = 55'000'000;  ///< typical 12-bit time
  void OnEdge(int line, bool level) override;
  void OnPoll() override;
  void OnDrive(int line, int slot, host::Drive d) override;

 private:
  enum class St : std::uint8_t { kIdle, kS1, kS2, kS3, kS4, kCmd, kCmdAck, kMeasuring, kSend, kSendAck };
  void Drive(bool low) { net_.SetDrive(data_, slot_, low ? host::Drive::kLow : host::Drive::kZ); }
  void PresentBit();
  void DetectStart(int line, bool level, bool sck);
  void CommandClock(bool level);
  void CommandAcknowledged();
  PinNet& net_;
  int sck_, data_, slot_;
  St st_ = St::kIdle;
  int bits_ = 0;
  std::uint8_t cmd_ = 0;
  std::uint8_t status_ = 0;
  std::uint64_t done_ns_ = 0;
  std::vector<std::uint8_t> out_;
  std::size_t out_i_ = 0;
  bool ack_ = false;
  bool reported_high_drive_ = false;
};

}  // namespace tn::host
