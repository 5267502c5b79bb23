// The sensor front end: the one place every sensor sample passes through, as ArduPilot's sensor backends hand
// their samples to one frontend. Per sample:
//
//   feed / source (raw) ──> observers of the raw stream (SELF_CALIBRATE, RECORD)
//                       ──> the stored calibration applied (calibration::ApplyImu / ApplyMag)
//                       ──> the estimator's glue (the 200 Hz chain through AppData; NavSystem for the rest)
//
// Who calls it: the acquisition task (tasks/acquisition.cpp) with each accelerometer/gyro sample from
// AppHooks::imu_source; the navigation hooks (nav/nav_system.cpp) with each magnetometer, air-data and NMEA
// reading from the SensorFeed. The observers see the RAW readings (a calibration session must fit raw data,
// and a recording carries raw frames: calibration_id 0). One unit, one front end: Services::front_end
// (firmware/app/services.hpp). Cheap when nothing listens: one byte test per sample.
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/app/hooks.hpp"
#include "firmware/app/nav/sensor_feed.hpp"

namespace tn::app {

/// The streams an observer can ask for (a bit set).
enum SensorStream : std::uint8_t {
  kStreamImu = 1u << 0,   ///< every accelerometer/gyro sample (200 Hz), ImuRaw before calibration
  kStreamMag = 1u << 1,   ///< every magnetometer reading, before calibration
  kStreamAir = 1u << 2,   ///< every static/differential pressure reading
  kStreamNmea = 1u << 3,  ///< every NMEA sentence as received
  kStreamAll = kStreamImu | kStreamMag | kStreamAir | kStreamNmea,
};

/// Receives the raw samples of the streams it attached for (default: ignore). Called from the sensor tasks:
/// must be short and bounded. An observer may detach itself from inside a call.
class SensorObserver {
 public:
  virtual ~SensorObserver() = default;
  /// Accelerometer array and gyros as read (sensor frames, before calibration), with the plate temperature.
  virtual void OnImu(UnitContext& /*unit*/, const ImuRaw& /*raw*/) {}
  /// Magnetic flux density as read, sensor frame [nT], before calibration.
  virtual void OnMag(UnitContext& /*unit*/, const nav::MagFrame& /*raw*/) {}
  /// Static and differential pressure [Pa], static-sensor temperature [C].
  virtual void OnAir(UnitContext& /*unit*/, const nav::AirFrame& /*air*/) {}
  /// One NMEA sentence without CR LF, received at t_us.
  virtual void OnNmea(UnitContext& /*unit*/, std::uint64_t /*t_us*/, const char* /*sentence*/,
                      std::size_t /*len*/) {}
};

/// A calibrated magnetometer sample, what the estimator and the compass take.
struct MagSample {
  std::uint64_t t_us = 0;     ///< sample time [us since start-up]
  float mag_body_nt[3] = {};  ///< flux density, body FRD [nT]: the HMC5883L's axes are mounted along the body
                              ///< axes (docs/wiring.md), hard/soft iron removed when a calibration is stored
};

class SensorFrontEnd {
 public:
  /// Observers attached at once (SELF_CALIBRATE and RECORD together, plus one spare).
  static constexpr std::size_t kMaxObservers = 3;

  /// Attaches `obs` for the streams in `streams` (SensorStream bits). False when `obs` is null, `streams` is
  /// empty, `obs` is already attached or the table is full.
  bool Attach(SensorObserver* obs, std::uint8_t streams);
  /// Detaches `obs` (no-op when it is not attached).
  void Detach(SensorObserver* obs);
  /// Observers attached for `stream`.
  std::size_t ObserverCount(SensorStream stream) const;

  /// An accelerometer/gyro sample read by the acquisition task: hands it to the kStreamImu observers, then
  /// applies `unit`'s calibration in place, at the plate temperature when it is usable (raw.imu_temp_c).
  void Imu(UnitContext& unit, ImuRaw& raw);
  /// A magnetometer reading from the feed: hands it to the kStreamMag observers, returns it calibrated.
  MagSample Mag(UnitContext& unit, const nav::MagFrame& raw);
  /// An air-data reading from the feed (no calibration of its own: the zero offsets are the driver's).
  void Air(UnitContext& unit, const nav::AirFrame& air);
  /// An NMEA sentence from the feed.
  void Nmea(UnitContext& unit, std::uint64_t t_us, const char* sentence, std::size_t len);

 private:
  SensorObserver* observers_[kMaxObservers] = {};
  std::uint8_t streams_[kMaxObservers] = {};  ///< SensorStream bits per slot
  std::uint8_t any_ = 0;                      ///< union of streams_ (the test on the 200 Hz path)
  void Refresh();
};

}  // namespace tn::app
