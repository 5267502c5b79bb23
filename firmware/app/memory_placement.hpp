// Placement of large zero-initialised static objects. On the board (stm32f405 preset, TETRANAV_HAS_CCM) the
// STM32F405's 64 KB core-coupled RAM at 0x1000 0000 takes them (section .ccmbss, cleared by the start-up
// code; toolchain/ld/stm32f405.ld), which keeps the 128 KB main SRAM for the stack and DMA buffers. CCM is
// not reachable by DMA: never put a DMA buffer there. QEMU's netduinoplus2 has no CCM and the host has no
// such thing, so there the macro is empty and the objects stay in .bss.
#pragma once

#if defined(TETRANAV_HAS_CCM)
#define TN_CCM_BSS __attribute__((section(".ccmbss")))
#else
#define TN_CCM_BSS
#endif
