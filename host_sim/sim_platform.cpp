#include "host_sim/sim_platform.hpp"

#include <chrono>

namespace tn::host {

std::uint32_t HostCycleCounter::DoNow() const {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                      std::chrono::steady_clock::now().time_since_epoch())
                      .count();
  return static_cast<std::uint32_t>(static_cast<std::uint64_t>(ns));
}

void StdioUart::Feed(const char* data, std::size_t len) {
  for (std::size_t i = 0; i < len; ++i) rx_.push_back(static_cast<std::uint8_t>(data[i]));
}

std::size_t StdioUart::FeedLine(std::FILE* in, std::size_t max_len) {
  std::size_t n = 0;
  while (n < max_len) {
    const int c = std::getc(in);
    if (c == EOF) break;
    rx_.push_back(static_cast<std::uint8_t>(c));
    ++n;
    if (c == '\n') break;
  }
  return n;
}

std::size_t StdioUart::DoWrite(const std::uint8_t* data, std::size_t len) {
  const std::size_t n = std::fwrite(data, 1, len, out_);
  for (std::size_t i = 0; i < len; ++i) {
    if (data[i] == '\n') {
      std::fflush(out_);
      break;
    }
  }
  return n;
}

std::size_t StdioUart::DoRead(std::uint8_t* out, std::size_t max_len) {
  std::size_t n = 0;
  while (n < max_len && !rx_.empty()) {
    out[n++] = rx_.front();
    rx_.pop_front();
  }
  return n;
}

}  // namespace tn::host
