// The application's status: what the application's own operations (console commands, the navigation, the
// record and settings stores, recording, calibration, telemetry) return. The codes follow Pigweed's
// pw::Status (the absl canonical codes), keeping only those the application returns. Drivers and bus
// interfaces keep drivers::Status (drivers/bus/status.hpp); a driver's result crosses into the application
// through FromDriver, once, where the application calls the driver (docs/conventions.md "Errors").
#pragma once

#include <cstdint>

#include "drivers/bus/status.hpp"

namespace tn::app {

enum class [[nodiscard]] Status : std::uint8_t{
    kOk = 0,
    /// A value the caller passed is refused whatever the unit's state: a setting outside its range (QNH, the
    /// output rate), an install whose axes or mounting do not make a rotation, a null or empty buffer, a pose
    /// direction beyond the labels kept; a sample the decoder or the filter refuses (not finite, no decode).
    kInvalidArgument,
    /// A size or value outside what the operation covers: a record larger than its slot or the caller's
    /// buffer, an IMU sample whose time step is not positive or spans a gap, air data outside the model.
    kOutOfRange,
    /// The unit is not in the state the request needs: SELF_CALIBRATE POSE or DONE without a session
    /// collecting.
    kFailedPrecondition,
    /// What the request needs is not there: no storage, no valid record, no sample due, no free front-end
    /// observer, no application; and a device that did not answer or failed (FromDriver).
    kUnavailable,
    /// In use now, try again later: a session or a recording already running, a settings write in progress,
    /// a store write that would stall the 200 Hz tasks while the unit navigates. (pw::Status says UNAVAILABLE
    /// for this too; the console tells "wait or ABORT" from "the unit lacks it".)
    kBusy,
    /// Stored or recorded data failed its CRC, read-back or plausibility check: a record that cannot be read
    /// (never overwritten), a settings write that did not verify, a recording whose header is not valid.
    kDataLoss,
};

/// Lower-case words for the console ("ok", "invalid argument", ..., "corrupt data"); "unknown" for a value
/// that is no code. One definition (status.cpp), shared by the -Os and the -O2 files.
const char* ToString(Status s);

/// The application's reading of a driver or bus result, where it crosses into the application (a store over
/// its NvStorage, the settings writer over the EEPROM driver). A device that did not answer, answered wrongly
/// or failed its self-test is kUnavailable to the application; a failed CRC or plausibility check is
/// kDataLoss; the other codes keep their meaning.
inline Status FromDriver(drivers::Status s) {
  switch (s) {
    case drivers::Status::kOk:
      return Status::kOk;
    case drivers::Status::kInvalidArgument:
      return Status::kInvalidArgument;
    case drivers::Status::kOutOfRange:
      return Status::kOutOfRange;
    case drivers::Status::kBusy:
      return Status::kBusy;
    case drivers::Status::kCorrupt:
      return Status::kDataLoss;
    case drivers::Status::kTimeout:
    case drivers::Status::kNack:
    case drivers::Status::kBusError:
    case drivers::Status::kUnavailable:
    case drivers::Status::kIdentityMismatch:
    case drivers::Status::kSelfTestFailed:
      return Status::kUnavailable;
  }
  return Status::kUnavailable;
}

}  // namespace tn::app
