// Register-level model of the VTI SCP1000-D01 behind an SpiDevice (one Transfer = one CSB frame). Checks
// every frame against the datasheet (see drivers/scp1000/scp1000.hpp for the sections): address byte bit 0
// zero, known register, frame length matching the register width (2 bytes for 8-bit, 3 for 16-bit registers),
// no writes to read-only registers, only listed OPERATION codes, no mode change without a stop (0x00) first,
// no OPERATION write while the start-up runs. Measurements appear at the mode's rate; DRDY set, cleared by
// reading DATARD16; RTERR set when a measurement overwrites unread data.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "host_sim/models/pin_net.hpp"

namespace tn::host {

class Scp1000Model : public drivers::SpiDevice {
 public:
  enum class Fault : std::uint8_t { kNone, kNoAnswer, kStartupHang, kEepromError, kNoData, kStuck };
  explicit Scp1000Model(ModelClock& clock) : clock_(clock), reset_ns_(clock.NowNs()) {}
  double pressure_pa = 101'325.0;
  double temperature_c = 21.5;
  Fault fault = Fault::kNone;
  std::uint8_t revid = 0x03;
  std::vector<std::string> violations;
  std::uint32_t measurements = 0;
  std::uint8_t operation = 0;

 private:
  drivers::Status DoTransfer(const std::uint8_t* tx, std::uint8_t* rx, std::size_t len) override;
  void Advance();
  void WriteRegister(std::uint8_t reg, std::uint8_t v);
  std::uint16_t ReadRegister(std::uint8_t reg);
  bool StartupRunning() const;
  void V(const std::string& w) { violations.push_back(w); }
  ModelClock& clock_;
  std::uint64_t reset_ns_;
  std::uint64_t next_ns_ = 0;
  bool drdy_ = false, rterr_ = false, measured_ = false;
  std::uint32_t p_raw_ = 0;
  std::uint16_t t_raw_ = 0;
};

}  // namespace tn::host
