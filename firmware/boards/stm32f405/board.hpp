// What a platform (real board or QEMU) provides to main() and to the bench image. Two implementations, chosen
// at link time by firmware/CMakeLists.txt: board_stm32f405.cpp and board_qemu.cpp.
#pragma once

#include <cstdint>

#include "drivers/bus/interfaces.hpp"
#include "firmware/boards/stm32f405/timing.hpp"
#include "firmware/boards/stm32f405/usart.hpp"

namespace tn::board {

/// Clocks, SysTick, cycle counter, console USART1 at 115200 8N1 (PA9 TX, PA10 RX, AF7). Interrupts on.
void Init();
/// QEMU only (board_qemu.cpp): Init for a run under `-icount shift=N`: the cycle counter (TIM2, prescaled by
/// 2^N) then counts one per instruction at 10^9 / 2^N Hz. Init() is InitIcount(0).
void InitIcount(unsigned icount_shift);
const char* PlatformName();
std::uint32_t CpuHz();
/// Release-time clock of the scheduler.
drivers::Clock& SystemClock();
/// SysTick interrupts since Init (the main loop's wake-up source).
std::uint64_t WakeTicks();
/// Waits for the next event when `tick` (a WakeTicks() value read before polling) is still current.
void Idle(std::uint64_t tick);
/// Platform part of the SysTick handler.
void OnSysTick();
drivers::CycleCounter& Cycles();
UsartPort& ConsoleUsart();
/// The two record slots (flash sectors on the board, RAM under QEMU).
drivers::NvStorage& StorageSlot(unsigned index);

/// Shared by both platforms (board_common.cpp): pins and clock of USART1, SysTick and USART1 vectors; also
/// starts the telemetry USART (same APB2 clock).
void StartConsoleUsart(std::uint32_t apb2_hz);
/// Telemetry port (OUTPUT NMEA|MAVLINK, docs/telemetry.md): USART3 at 115200 8N1, PB10 TX, PB11 RX (AF7).
UsartPort& TelemetryUsart();

}  // namespace tn::board
