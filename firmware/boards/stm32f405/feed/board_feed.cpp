#include "firmware/boards/stm32f405/feed/board_feed.hpp"

#include "firmware/app/task_rates.hpp"
#include "firmware/boards/stm32f405/regs/gpio.hpp"
#include "firmware/boards/stm32f405/regs/rcc.hpp"
#include "firmware/boards/stm32f405/regs/usart.hpp"
#include "firmware/boards/stm32f405/usart.hpp"

namespace tn::board {
namespace detail {
constexpr std::uint32_t kPclk1Hz = 42'000'000u;  // APB1 with the 168 MHz clock tree
UsartPort g_gps_usart(regs::kUsart2Base, regs::kIrqUsart2, kPclk1Hz);
}  // namespace detail
using detail::g_gps_usart;

drivers::Uart& StartGpsUsart(std::uint32_t baud) {
  regs::RCC().AHB1ENR |= regs::RccAhb1GpioEn(static_cast<unsigned>(regs::GpioPort::kA));
  regs::RCC().APB1ENR |= regs::kRccApb1Usart2En;
  // PA2 = USART2_TX, PA3 = USART2_RX: alternate function 7 (DS8626 table 9).
  regs::GpioConfigure(regs::GPIO(regs::GpioPort::kA), 2, regs::kGpioModeAlternate, 7);
  regs::GpioConfigure(regs::GPIO(regs::GpioPort::kA), 3, regs::kGpioModeAlternate, 7);
  static_cast<void>(g_gps_usart.Start(baud));
  return g_gps_usart;
}

BoardFeed::BoardFeed(BoardSensors& sensors, drivers::Clock& clock, drivers::Uart* gps_uart)
    : s_(sensors), clock_(clock), gps_(gps_uart) {}

unsigned BoardFeed::Init() {
  using drivers::Status;
#if defined(TETRANAV_H48C_SPI_DMA)
  s_.h48c_spi3.Init();
  array_ok_ =
      s_.accel_dma.Init(clock_.NowUs()) == Status::kOk;  // the first sets' Vref checks: the identity check
#else
  array_ok_ = s_.accel_array.Init() == Status::kOk;
#endif
  gyros_ok_ =
      s_.gyro_x.Init() == Status::kOk && s_.gyro_y.Init() == Status::kOk && s_.gyro_z.Init() == Status::kOk;
  mag_ok_ = s_.mag.Init() == Status::kOk;
  baro_ok_ = s_.baro.Init() == Status::kOk;
  dp_ok_ = s_.airspeed_dp.Init() == Status::kOk;
  sht_ok_ = s_.humidity.Init() == Status::kOk;
  ds_ok_ = s_.imu_thermostat.Init() == Status::kOk;
  const bool ok[] = {array_ok_, gyros_ok_, mag_ok_, baro_ok_, dp_ok_, sht_ok_, ds_ok_};
  unsigned n = 0;
  for (bool b : ok) n += b ? 1u : 0u;
  return n;
}

app::nav::FeedConfig BoardFeed::Config() const {
  app::nav::FeedConfig c;
  c.array_cube_side_m = 0.1f;  // the real 100 mm cube (docs/wiring.md); a calibration record may override it
  // c.array_axes keeps its default: the four H48C modules are wired with their axes along the body's.
  c.start_unix_s = 0;  // no RTC: the date comes from the GPS
  return c;
}

bool BoardFeed::Due(std::uint64_t now_us, std::uint64_t& next_us, std::uint64_t period_us) {
  if (now_us < next_us) return false;
  next_us = (now_us / period_us + 1) * period_us;
  return true;
}

bool BoardFeed::ReadInertial(std::uint64_t now_us, app::nav::InertialFrame& out) {
  if (!array_ok_ || !gyros_ok_ || !Due(now_us, next_inertial_us_, app::kImuPeriod_us)) return false;
  drivers::H48cSet set;
  drivers::Lisy300Sample gx, gy, gz;
#if defined(TETRANAV_H48C_SPI_DMA)
  // The set started at the previous run (one sample, 5 ms, of latency: the set carries its own time), then
  // the next one, which the DMA shifts while the other tasks run.
  const drivers::Status array_status = s_.accel_dma.Collect(now_us, set);
  static_cast<void>(s_.accel_dma.Start(now_us));
#else
  const drivers::Status array_status = s_.accel_array.ReadSet(set);
#endif
  if (array_status != drivers::Status::kOk || set.good_mask != 0x0F ||
      s_.gyro_x.Read(gx) != drivers::Status::kOk || s_.gyro_y.Read(gy) != drivers::Status::kOk ||
      s_.gyro_z.Read(gz) != drivers::Status::kOk) {
    ++read_errors_;
    return false;
  }
  out = app::nav::InertialFrame{};
  out.t_us = set.t_us;
  out.has_array = true;
  for (int i = 0; i < 4; ++i) {
    for (int k = 0; k < 3; ++k) {
      out.array_mps2[i][k] =
          set.unit[static_cast<std::size_t>(i)].accel_sensor_mps2[static_cast<std::size_t>(k)];
    }
  }
  out.has_gyro = true;
  out.gyro_radps[0] = gx.omega_sensor_radps;
  out.gyro_radps[1] = gy.omega_sensor_radps;
  out.gyro_radps[2] = gz.omega_sensor_radps;
  out.has_triad = false;  // this board carries the array, no separate 6DOF triad
  return true;
}

bool BoardFeed::ReadMag(std::uint64_t now_us, app::nav::MagFrame& out) {
  if (!mag_ok_ || !Due(now_us, next_mag_us_, 20000)) return false;
  drivers::Hmc5883lSample m;
  if (s_.mag.Read(m) != drivers::Status::kOk || m.overflow_mask != 0) {
    ++read_errors_;
    return false;
  }
  out.t_us = m.t_us;
  for (int k = 0; k < 3; ++k) out.mag_sensor_nt[k] = m.mag_sensor_nt[static_cast<std::size_t>(k)];
  return true;
}

std::size_t BoardFeed::ReadNmea(std::uint64_t, char* line, std::size_t cap, std::uint64_t& t_us) {
  if (gps_ == nullptr) return 0;
  std::uint8_t byte = 0;
  for (int i = 0; i < 256 && gps_->Read(&byte, 1) == 1; ++i) {  // bounded: ~0.5 s of 4800 baud
    if (!lines_.Push(byte)) continue;
    const std::size_t n = lines_.Length() < cap ? lines_.Length() : cap;
    for (std::size_t k = 0; k < n; ++k) line[k] = lines_.Line()[k];
    t_us = clock_.NowUs();
    return n;
  }
  return 0;
}

bool BoardFeed::ReadAir(std::uint64_t now_us, app::nav::AirFrame& out) {
  if (!baro_ok_ || !Due(now_us, next_air_us_, 50000)) return false;
  drivers::Scp1000Sample p;
  if (s_.baro.Read(p) != drivers::Status::kOk) {
    ++read_errors_;
    return false;
  }
  drivers::Mpxv7002Sample dp;
  const bool have_dp = dp_ok_ && s_.airspeed_dp.Read(dp) == drivers::Status::kOk;
  out.t_us = p.t_us;
  out.static_pa = p.pressure_pa;
  out.diff_pa = have_dp ? dp.dp_pa : 0.0f;
  out.static_temp_c = p.temperature_c;
  return true;
}

bool BoardFeed::ReadHumidity(std::uint64_t, app::nav::HumidityFrame& out) {
  if (!sht_ok_) return false;
  drivers::Sht11Sample h;
  if (s_.humidity.Update(h) != drivers::Status::kOk) return false;  // kBusy while a measurement runs
  out.t_us = h.t_us;
  out.air_temp_c = h.temperature_c;
  out.rh_pct = h.humidity_percent;
  return true;
}

bool BoardFeed::ReadImuTemp(std::uint64_t now_us, float& temp_c) {
  if (!ds_ok_ || !Due(now_us, next_temp_us_, 1000000)) return false;
  drivers::Ds1620Sample t;
  if (s_.imu_thermostat.Read(t) != drivers::Status::kOk) {
    ++read_errors_;
    return false;
  }
  temp_c = t.temperature_fine_c;
  return true;
}

}  // namespace tn::board

// Defined here (the feed owns the GPS port); overrides the weak default in startup.cpp.
extern "C" void USART2_IRQHandler() { tn::board::detail::g_gps_usart.OnInterrupt(); }
