#include "firmware/boards/stm32f405/board.hpp"
#include "firmware/boards/stm32f405/regs/gpio.hpp"
#include "firmware/boards/stm32f405/regs/rcc.hpp"
#include "firmware/boards/stm32f405/regs/usart.hpp"

namespace tn::board {

void StartTelemetryUsart(std::uint32_t apb2_hz);

void StartConsoleUsart(std::uint32_t apb2_hz) {
  static_cast<void>(apb2_hz);
  regs::RCC().AHB1ENR |= regs::RccAhb1GpioEn(static_cast<unsigned>(regs::GpioPort::kA));
  regs::RCC().APB2ENR |= regs::kRccApb2Usart1En;
  // PA9 = USART1_TX, PA10 = USART1_RX: alternate function 7 (DS8626 table 9).
  regs::GpioConfigure(regs::GPIO(regs::GpioPort::kA), 9, regs::kGpioModeAlternate, 7);
  regs::GpioConfigure(regs::GPIO(regs::GpioPort::kA), 10, regs::kGpioModeAlternate, 7);
  static_cast<void>(ConsoleUsart().Start(115200));
  StartTelemetryUsart(apb2_hz);
}

namespace {
UsartPort g_telemetry(regs::kUsart3Base, regs::kIrqUsart3, 16000000u);  // clock set in StartTelemetryUsart
}  // namespace

UsartPort& TelemetryUsart() { return g_telemetry; }

void StartTelemetryUsart(std::uint32_t apb2_hz) {
  regs::RCC().AHB1ENR |= regs::RccAhb1GpioEn(static_cast<unsigned>(regs::GpioPort::kB));
  regs::RCC().APB1ENR |= regs::kRccApb1Usart3En;
  // PB10 = USART3_TX, PB11 = USART3_RX: alternate function 7 (DS8626 table 9). (USART6's PC6/PC7 carry the
  // SCP1000 DRDY and the air-data MCP3204 CS, docs/wiring.md.)
  regs::GpioConfigure(regs::GPIO(regs::GpioPort::kB), 10, regs::kGpioModeAlternate, 7);
  regs::GpioConfigure(regs::GPIO(regs::GpioPort::kB), 11, regs::kGpioModeAlternate, 7);
  // APB1 runs at half the APB2 clock on the 168 MHz tree (PPRE1 /4, PPRE2 /2); on the HSI fallback both are
  // the 16 MHz HSI.
  TelemetryUsart().SetPclk(apb2_hz > 42000000u ? apb2_hz / 2u : apb2_hz);
  static_cast<void>(TelemetryUsart().Start(115200));
}

}  // namespace tn::board

extern "C" void SysTick_Handler() { tn::board::OnSysTick(); }
extern "C" void USART1_IRQHandler() { tn::board::ConsoleUsart().OnInterrupt(); }
extern "C" void USART3_IRQHandler() { tn::board::TelemetryUsart().OnInterrupt(); }
