// CPU work of one H48C array set on SPI3 + DMA (drivers/h48c/h48c_spi.* on firmware/boards/stm32f405/
// h48c_spi_dma.*): arming the 16 conversions, the 16 transfer-complete interrupts and the set's decode and
// checks. QEMU's netduinoplus2 has no DMA model (its DMA1 registers read 0 and ignore writes), so the
// interrupt handler is called directly here: the count is the CPU's share; on the board the bytes move while
// the CPU runs other tasks. Interrupt entry and exit (12 cycles each on the Cortex-M4, tail-chaining 6) are
// not counted.
#include "drivers/h48c/h48c_spi.hpp"
#include "firmware/app/task_rates.hpp"
#include "firmware/bench/target_bench.hpp"
#include "firmware/boards/stm32f405/h48c_spi_dma.hpp"

TN_TARGET_BENCH(board_h48c_spi_dma_set_cpu, 5) {
  static tn::board::Spi3Dma bus({2, 3, 8, 9}, 4);
  static tn::drivers::H48cSpiArray array(bus, 4);
  static tn::drivers::H48cSet set;
  static std::uint64_t t_us = 0;
  t_us += tn::app::kImuPeriod_us;
  (void)array.Start(t_us);
  while (array.Busy()) bus.OnRxComplete();
  (void)array.Collect(t_us + 600, set);
  tn::bench::DoNotOptimize(&set);
}
