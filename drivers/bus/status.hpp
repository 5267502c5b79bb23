// Status codes returned by every bus interface and driver.
#pragma once

#include <cstdint>

namespace tn::drivers {

enum class [[nodiscard]] Status : std::uint8_t{
    kOk = 0,
    kInvalidArgument,   ///< a caller error: null buffer, bad length, bad address
    kTimeout,           ///< the device or bus did not answer in time
    kNack,              ///< I2C address or data not acknowledged
    kBusError,          ///< arbitration lost, framing/overrun error, or other bus fault
    kBusy,              ///< resource in use; try again later
    kCorrupt,           ///< data failed a CRC/checksum or a plausibility check
    kOutOfRange,        ///< offset or value outside what the device supports
    kUnavailable,       ///< no device, or the operation is not supported here
    kIdentityMismatch,  ///< the device answered but is not the expected part
    kSelfTestFailed,    ///< the part's own self-test result is outside the datasheet window
};

inline const char* ToString(Status s) {
  switch (s) {
    case Status::kOk:
      return "ok";
    case Status::kInvalidArgument:
      return "invalid argument";
    case Status::kTimeout:
      return "timeout";
    case Status::kNack:
      return "nack";
    case Status::kBusError:
      return "bus error";
    case Status::kBusy:
      return "busy";
    case Status::kCorrupt:
      return "corrupt";
    case Status::kOutOfRange:
      return "out of range";
    case Status::kUnavailable:
      return "unavailable";
    case Status::kIdentityMismatch:
      return "identity mismatch";
    case Status::kSelfTestFailed:
      return "self-test failed";
  }
  return "unknown";
}

}  // namespace tn::drivers
