// The array filter's state for ARRAY DECODER FILTER (NavSystem::SetArrayFilter), outside NavSystem: the
// images give one to their NavSystem (main SRAM on the board, where NavSystem lives in CCM, which has no room
// for it). docs/accel_array.md "The array filter on the unit".
#pragma once

#include <cstdint>

#include "math/array_filter.hpp"

namespace tn::app::nav {

/// The array filter's state (ARRAY DECODER FILTER: math::ArrayRateFilter, the unit's form of the array
/// filter), outside NavSystem so that the board keeps it in main SRAM (NavSystem lives in CCM, which has no
/// room for it). The images give one to their NavSystem; without one the filter is unavailable.
struct ArrayFilterMemory {
  math::ArrayRateFilter<float> filter;
  std::uint64_t last_us = 0;   ///< time of the filter's last update [us since start-up]
  bool have_time = false;      ///< last_us holds an update
  bool ready = false;          ///< the filter was built for the installed array (NavSystem::Install)
  bool on = false;             ///< the array_decoder task runs the filter (SetArrayFilter)
  std::uint8_t next_part = 0;  ///< the part of W the next sample corrects with (cycles 0, 1, 2)
};

}  // namespace tn::app::nav
