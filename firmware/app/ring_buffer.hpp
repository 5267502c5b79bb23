// Single-producer single-consumer byte ring buffer, safe between one interrupt handler and the main loop.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>

namespace tn::app {

/// Fixed-capacity SPSC ring of `N` bytes (N a power of two, at most 2^15; N-1 usable would waste a byte, so
/// the indices run freely modulo 2^32 and `N` bytes are usable). One side only pushes, the other only pops:
/// e.g. the USART RX interrupt pushes and the console task pops. The head/tail indices are atomics with
/// acquire/release ordering, which on a Cortex-M4 compiles to plain loads/stores plus a DMB, so no interrupt
/// masking is needed.
template <std::size_t N>
class RingBuffer {
  static_assert(N >= 2 && N <= 32768 && (N & (N - 1)) == 0, "capacity must be a power of two <= 32768");

 public:
  static constexpr std::size_t kCapacity = N;

  /// Producer: appends `byte`; returns false (and changes nothing) when full.
  bool Push(std::uint8_t byte) {
    const std::uint32_t head = head_.load(std::memory_order_relaxed);
    const std::uint32_t tail = tail_.load(std::memory_order_acquire);
    if (head - tail >= N) return false;
    data_[head & kMask] = byte;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  /// Producer: appends up to `len` bytes; returns how many fitted (all or a prefix).
  std::size_t Push(const std::uint8_t* bytes, std::size_t len) {
    const std::uint32_t head = head_.load(std::memory_order_relaxed);
    const std::uint32_t tail = tail_.load(std::memory_order_acquire);
    const std::size_t space = N - static_cast<std::size_t>(head - tail);
    const std::size_t n = len < space ? len : space;
    for (std::size_t i = 0; i < n; ++i) data_[(head + i) & kMask] = bytes[i];
    head_.store(head + static_cast<std::uint32_t>(n), std::memory_order_release);
    return n;
  }

  /// Consumer: removes the oldest byte into `out`; returns false when empty.
  bool Pop(std::uint8_t& out) {
    const std::uint32_t tail = tail_.load(std::memory_order_relaxed);
    const std::uint32_t head = head_.load(std::memory_order_acquire);
    if (head == tail) return false;
    out = data_[tail & kMask];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  /// Consumer: removes up to `max_len` bytes into `out`; returns how many.
  std::size_t Pop(std::uint8_t* out, std::size_t max_len) {
    const std::uint32_t tail = tail_.load(std::memory_order_relaxed);
    const std::uint32_t head = head_.load(std::memory_order_acquire);
    const std::size_t avail = static_cast<std::size_t>(head - tail);
    const std::size_t n = max_len < avail ? max_len : avail;
    for (std::size_t i = 0; i < n; ++i) out[i] = data_[(tail + i) & kMask];
    tail_.store(tail + static_cast<std::uint32_t>(n), std::memory_order_release);
    return n;
  }

  /// Bytes queued (a snapshot; either side may call it).
  std::size_t Size() const {
    return static_cast<std::size_t>(head_.load(std::memory_order_acquire) -
                                    tail_.load(std::memory_order_acquire));
  }
  bool Empty() const { return Size() == 0; }
  std::size_t Free() const { return N - Size(); }

 private:
  static constexpr std::uint32_t kMask = static_cast<std::uint32_t>(N - 1);
  std::uint8_t data_[N] = {};
  std::atomic<std::uint32_t> head_{0};  // written by the producer only
  std::atomic<std::uint32_t> tail_{0};  // written by the consumer only
};

}  // namespace tn::app
