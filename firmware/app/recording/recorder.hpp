// RECORD: switches the console UART into a binary raw-frame stream (docs/formats.md, "Recording from the
// unit"): the 64-byte file header, then from every acquisition cycle (every `decimation`-th) one accel-array
// frame (four sensors, m/s^2, sensor frames) and one gyro frame (rad/s, each gyro about its axis), plus
// magnetometer/air/GPS frames as they arrive: the recorder observes every stream of the sensor front end
// (firmware/app/front_end.hpp). Readings are raw (before calibration; the header's calibration_id is 0). The
// stream ends after the given time or when the host sends the stop sequence (three Ctrl-C bytes 0x03 0x03
// 0x03 in a row); a final event frame "RECORD end ..." closes it and the console prints one summary line in
// text mode.
//
// Bounded: frames go into a 2 KB buffer that drains into the UART as fast as it accepts bytes; a frame that
// does not fit is dropped whole (never sent cut) and counted. At 115200 baud the link carries ~11.5 KB/s;
// every cycle at 200 Hz is 18.4 KB/s, so the default decimation is 2 (100 Hz, 9.2 KB/s).
#pragma once

#include <cstddef>
#include <cstdint>

#include "drivers/recording/format.hpp"
#include "firmware/app/format.hpp"
#include "firmware/app/front_end.hpp"
#include "firmware/app/status.hpp"

namespace tn::app::recording {

inline constexpr std::uint8_t kStopByte = 0x03;  ///< Ctrl-C
inline constexpr int kStopCount = 3;             ///< consecutive stop bytes that end the stream
inline constexpr std::uint32_t kMaxSeconds = 86400;
inline constexpr std::uint32_t kMaxDecimation = 200;
inline constexpr std::size_t kBufferSize = 2048;

struct RecordConfig {
  std::uint32_t seconds = 10;    ///< 1..kMaxSeconds
  std::uint32_t decimation = 2;  ///< record every n-th 200 Hz cycle, 1..kMaxDecimation
};

enum class StopReason : std::uint8_t { kNone, kTime, kStopSequence };

struct RecordSummary {
  std::uint32_t frames = 0;   ///< frames sent (header not counted)
  std::uint32_t dropped = 0;  ///< frames dropped because the link was too slow
  std::uint64_t bytes = 0;    ///< bytes handed to the UART (header included)
  std::uint64_t duration_us = 0;
  StopReason reason = StopReason::kNone;
};

class Recorder final : public SensorObserver {
 public:
  /// Starts streaming. Errors: kBusy (already recording), kInvalidArgument, kUnavailable (the front end's
  /// observer table is full).
  Status Start(UnitContext& unit, const RecordConfig& cfg);
  bool active() const { return state_ != State::kIdle; }
  const RecordSummary& summary() const { return summary_; }

  void OnImu(UnitContext& unit, const ImuRaw& raw) override;
  void OnMag(UnitContext& unit, const nav::MagFrame& raw) override;
  void OnAir(UnitContext& unit, const nav::AirFrame& air) override;
  void OnNmea(UnitContext& unit, std::uint64_t t_us, const char* sentence, std::size_t len) override;

 private:
  enum class State : std::uint8_t { kIdle, kStreaming, kDraining };
  bool Queue(const std::uint8_t* data, std::size_t len);
  void QueueFrame(const tn::drivers::recording::Frame& f);
  void Drain(UnitContext& unit);
  void PollStop(UnitContext& unit);
  void Stop(UnitContext& unit, StopReason reason);
  std::uint64_t Rel(std::uint64_t t_us) const { return t_us >= t0_us_ ? t_us - t0_us_ : 0; }

  State state_ = State::kIdle;
  RecordConfig cfg_;
  RecordSummary summary_;
  bool header_sent_ = false;
  bool temp_sent_ = false;          ///< an imu_temp frame went out in this recording
  std::uint64_t next_temp_us_ = 0;  ///< next imu_temp frame due (1 Hz)
  std::uint64_t t0_us_ = 0;
  std::uint32_t cycle_ = 0;
  int stop_run_ = 0;
  std::uint8_t buf_[kBufferSize] = {};
  std::size_t len_ = 0;
};

/// True while `unit` is streaming (unit.recorder) (the console must then leave the UART's input to
/// the recorder).
bool Active(UnitContext& unit);
/// Console task: true when it must not read the console UART (the recorder owns it).
inline bool ConsoleCaptured(UnitContext& unit) { return Active(unit); }

}  // namespace tn::app::recording
