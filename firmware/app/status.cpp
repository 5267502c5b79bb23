#include "firmware/app/status.hpp"

#include <cstddef>

namespace tn::app {
namespace {

// In the order of the codes.
constexpr const char* kWords[] = {
    "ok", "invalid argument", "out of range", "failed precondition", "unavailable", "busy", "corrupt data",
};
constexpr std::size_t kCodes = sizeof kWords / sizeof kWords[0];
static_assert(kCodes == static_cast<std::size_t>(Status::kDataLoss) + 1, "one word per Status code");

}  // namespace

const char* ToString(Status s) {
  const auto i = static_cast<std::size_t>(s);
  return i < kCodes ? kWords[i] : "unknown";
}

}  // namespace tn::app
