// Host implementations of the platform interfaces for tetranav-sim and host tests: a simulated clock that
// advances only when told (deterministic, faster than real time), a host cycle counter (steady_clock, ns),
// and a console UART whose input is fed by the caller and whose output goes to a FILE*.
#pragma once

#include <cstdint>
#include <cstdio>
#include <deque>

#include "drivers/bus/interfaces.hpp"

namespace tn::host {

class SimClock final : public drivers::Clock {
 public:
  void Advance(std::uint64_t us) { now_us_ += us; }
  void Set(std::uint64_t us) { now_us_ = us; }

 private:
  std::uint64_t DoNowUs() const override { return now_us_; }
  void DoDelayUs(std::uint32_t us) override { now_us_ += us; }
  std::uint64_t now_us_ = 0;
};

/// Host execution time in nanoseconds (std::chrono::steady_clock), truncated to 32 bits like a CYCCNT.
class HostCycleCounter final : public drivers::CycleCounter {
 private:
  std::uint32_t DoNow() const override;
  std::uint32_t DoHz() const override { return 1000000000u; }
};

/// Console byte stream: Write goes to `out` (flushed at each line end), Read returns what Feed() queued.
class StdioUart final : public drivers::Uart {
 public:
  explicit StdioUart(std::FILE* out) : out_(out) {}
  void Feed(const char* data, std::size_t len);
  /// Feeds the next line of `in` (up to and including its '\n', every byte as read: a NUL is a byte like any
  /// other, so it cannot hide the line end), at most `max_len` bytes. Returns the bytes fed, 0 at end of
  /// input.
  std::size_t FeedLine(std::FILE* in, std::size_t max_len);
  std::size_t Pending() const { return rx_.size(); }

 private:
  std::size_t DoWrite(const std::uint8_t* data, std::size_t len) override;
  std::size_t DoRead(std::uint8_t* out, std::size_t max_len) override;
  drivers::Status DoSetBaud(std::uint32_t) override { return drivers::Status::kOk; }
  std::FILE* out_;
  std::deque<std::uint8_t> rx_;
};

}  // namespace tn::host
