// Stack high-water mark for STATUS: the board images paint the free stack at start-up
// (firmware/boards/stm32f405/stack_paint.*) and put a probe into Services::stack_probe; STATUS prints its
// line when one is set (the host has none: its stack is the OS's).
#pragma once

#include <cstdint>

namespace tn::app {

struct StackProbe {
  std::uint32_t (*used_bytes)() = nullptr;  ///< deepest stack use since start-up [bytes]
  std::uint32_t size_bytes = 0;             ///< stack reserved (top of RAM down to the end of .bss) [bytes]
};

}  // namespace tn::app
