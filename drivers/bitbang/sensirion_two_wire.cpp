#include "drivers/bitbang/sensirion_two_wire.hpp"

namespace tn::drivers {

void SensirionTwoWire::Init() {
  sck_.Set(false);
  sck_.SetDirection(GpioPin::Direction::kOutput);
  DataRelease();
}

void SensirionTwoWire::ConnectionReset() {
  DataRelease();
  sck_.Set(false);
  for (int i = 0; i < 9; ++i) ClockPulse();
}

void SensirionTwoWire::TransmissionStart() {
  // Figure 9 of the datasheet: DATA must be high before SCK rises, then falls while SCK is high.
  DataRelease();
  Half();
  sck_.Set(true);
  Half();
  DataLow();
  Half();
  sck_.Set(false);
  Half();
  sck_.Set(true);
  Half();
  DataRelease();
  Half();
  sck_.Set(false);
  Half();
}

bool SensirionTwoWire::WriteByte(std::uint8_t b) {
  for (int i = 7; i >= 0; --i) {
    if ((b >> i) & 1u) {
      DataRelease();
    } else {
      DataLow();
    }
    ClockPulse();
  }
  DataRelease();
  const bool ack = !ClockIn();
  Half();
  return ack;
}

std::uint8_t SensirionTwoWire::ReadByte(bool ack) {
  DataRelease();
  std::uint8_t v = 0;
  for (int i = 0; i < 8; ++i) v = static_cast<std::uint8_t>((v << 1) | (ClockIn() ? 1u : 0u));
  if (ack) DataLow();
  ClockPulse();
  DataRelease();
  Half();
  return v;
}

bool SensirionTwoWire::WaitDataLow(std::uint32_t timeout_us, std::uint32_t poll_us) {
  DataRelease();
  if (poll_us == 0) poll_us = 1;
  for (std::uint32_t waited = 0; waited <= timeout_us; waited += poll_us) {
    if (!data_.Get()) return true;
    clock_.DelayUs(poll_us);
  }
  return !data_.Get();
}

}  // namespace tn::drivers
