// The STM32F405 board's sensor feed: the drivers of BoardSensors (firmware/boards/stm32f405/buses) and the
// PMB-648 GPS on USART2 (PA2/PA3, 4800 baud, docs/wiring.md) behind the navigation's SensorFeed interface.
// Built for the stm32f405 preset only (the QEMU image has no sensors and uses nav::StationaryFeed).
#pragma once

#include <cstddef>
#include <cstdint>

#include "drivers/bus/interfaces.hpp"
#include "drivers/nmea/nmea.hpp"
#include "firmware/app/nav/sensor_feed.hpp"
#include "firmware/boards/stm32f405/buses/board_sensors.hpp"

namespace tn::board {

class BoardFeed final : public app::nav::SensorFeed {
 public:
  /// `gps_uart` may be null (no GPS: the unit then never leaves alignment, see docs/navigation.md).
  BoardFeed(BoardSensors& sensors, drivers::Clock& clock, drivers::Uart* gps_uart);

  /// Initialises every driver (identity / self-test checks); a sensor that fails stays out of the feed.
  /// Returns the number of sensors that answered.
  unsigned Init();

  app::nav::FeedConfig Config() const override;
  bool ReadInertial(std::uint64_t now_us, app::nav::InertialFrame& out) override;
  bool ReadMag(std::uint64_t now_us, app::nav::MagFrame& out) override;
  std::size_t ReadNmea(std::uint64_t now_us, char* line, std::size_t cap, std::uint64_t& t_us) override;
  bool ReadAir(std::uint64_t now_us, app::nav::AirFrame& out) override;
  bool ReadHumidity(std::uint64_t now_us, app::nav::HumidityFrame& out) override;
  bool ReadImuTemp(std::uint64_t now_us, float& temp_c) override;

  std::uint32_t read_errors() const { return read_errors_; }
  std::uint32_t ReadErrors() const override { return read_errors_; }

 private:
  static bool Due(std::uint64_t now_us, std::uint64_t& next_us, std::uint64_t period_us);
  BoardSensors& s_;
  drivers::Clock& clock_;
  drivers::Uart* gps_;
  drivers::nmea::LineAssembler lines_{};
  bool array_ok_ = false, gyros_ok_ = false, mag_ok_ = false, baro_ok_ = false, dp_ok_ = false,
       sht_ok_ = false, ds_ok_ = false;
  std::uint64_t next_inertial_us_ = 0, next_mag_us_ = 0, next_air_us_ = 0, next_temp_us_ = 0;
  std::uint32_t read_errors_ = 0;
};

/// Starts USART2 for the GPS at `baud` (RCC, PA2/PA3 alternate function 7, interrupt-driven receive) and
/// returns it.
drivers::Uart& StartGpsUsart(std::uint32_t baud);

}  // namespace tn::board
