// Bit-banged Sensirion SHT1x 2-wire interface (SCK, DATA), built only on GpioPin and Clock.
// Source: Sensirion SHT1x datasheet v5 (Dec 2011), section 3 "Communication with Sensor":
//  - DATA is open drain: the controller only pulls it low and releases it; a pull-up makes the high level
//    (section 3.3: "to avoid signal contention the micro-controller must only drive DATA low").
//  - DATA is valid on the rising edge of SCK and changes after the falling edge (section 3.3, figure 7).
//  - Transmission Start: DATA low while SCK high, SCK low, SCK high, DATA high while SCK high (section 3.4).
//  - Each byte is acknowledged by the receiver pulling DATA low during the 9th clock.
//  - Connection reset: DATA high, 9 or more SCK cycles, then a Transmission Start (section 3.4).
#pragma once

#include <cstdint>

#include "drivers/bus/interfaces.hpp"

namespace tn::drivers {

class SensirionTwoWire {
 public:
  /// `half_period_us` >= 1 (datasheet table 5: SCK up to 1 MHz at VDD > 4.5 V, 0.1 MHz below).
  SensirionTwoWire(GpioPin& sck, GpioPin& data, Clock& clock, std::uint32_t half_period_us = 5)
      : sck_(sck), data_(data), clock_(clock), half_us_(half_period_us == 0 ? 1 : half_period_us) {}

  void Init();
  /// Datasheet 3.4: DATA released, 9 SCK pulses. The Transmission Start that must follow is sent by the next
  /// command (a second start would be clocked in as command bits).
  void ConnectionReset();
  void TransmissionStart();
  /// Sends one byte MSB first; returns true when the sensor acknowledged (pulled DATA low in the 9th clock).
  bool WriteByte(std::uint8_t b);
  /// Reads one byte MSB first; `ack` pulls DATA low during the 9th clock (request more), else leaves it high.
  std::uint8_t ReadByte(bool ack);
  /// Polls DATA every `poll_us` until the sensor pulls it low (measurement done, section 3.5) or
  /// `timeout_us` passes. Returns true when DATA went low.
  bool WaitDataLow(std::uint32_t timeout_us, std::uint32_t poll_us);
  Clock& clock() { return clock_; }

 private:
  void Half() { clock_.DelayUs(half_us_); }
  /// One SCK period: half low, rise, half high, fall.
  void ClockPulse() {
    Half();
    sck_.Set(true);
    Half();
    sck_.Set(false);
  }
  /// ClockPulse() that samples DATA while SCK is high (before the fall): the bit the sensor drives.
  bool ClockIn() {
    Half();
    sck_.Set(true);
    Half();
    const bool bit = data_.Get();
    sck_.Set(false);
    return bit;
  }
  void DataLow() {
    data_.Set(false);
    data_.SetDirection(GpioPin::Direction::kOutput);
  }
  void DataRelease() { data_.SetDirection(GpioPin::Direction::kInput); }
  GpioPin& sck_;
  GpioPin& data_;
  Clock& clock_;
  std::uint32_t half_us_;
};

}  // namespace tn::drivers
