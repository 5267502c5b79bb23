// NvStorage in RAM with flash semantics (erase sets 0xFF, a write can only clear bits). Used by the QEMU
// image (QEMU 7.2's STM32F405 model cannot program its flash, so settings there last until power-off only)
// and by host tests of the record store.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "drivers/bus/interfaces.hpp"

namespace tn::app {

template <std::size_t N>
class RamStorage final : public drivers::NvStorage {
 public:
  RamStorage() { std::memset(bytes_, 0xFF, N); }
  /// Test hook: makes the next writes fail after `bytes` more bytes have been programmed (power loss).
  void FailAfter(std::size_t bytes) { fail_after_ = bytes; }
  std::uint8_t* raw() { return bytes_; }

 private:
  std::size_t DoSize() const override { return N; }
  drivers::Status DoRead(std::size_t offset, std::uint8_t* out, std::size_t len) override {
    std::memcpy(out, bytes_ + offset, len);
    return drivers::Status::kOk;
  }
  drivers::Status DoWrite(std::size_t offset, const std::uint8_t* data, std::size_t len) override {
    for (std::size_t i = 0; i < len; ++i) {
      if (fail_after_ == 0) return drivers::Status::kBusError;
      if (fail_after_ != kNever) --fail_after_;
      bytes_[offset + i] &= data[i];  // programming only clears bits, like NOR flash
      if (bytes_[offset + i] != data[i]) return drivers::Status::kBusError;  // target was not erased
    }
    return drivers::Status::kOk;
  }
  drivers::Status DoErase() override {
    std::memset(bytes_, 0xFF, N);
    return drivers::Status::kOk;
  }

  static constexpr std::size_t kNever = static_cast<std::size_t>(-1);
  std::uint8_t bytes_[N];
  std::size_t fail_after_ = kNever;
};

}  // namespace tn::app
