#include "firmware/app/recording/recorder.hpp"

#include <cstring>

#include "firmware/app/task_rates.hpp"
#include "firmware/app/unit_context.hpp"

namespace tn::app::recording {
namespace {

namespace rec = tn::drivers::recording;

constexpr float kArrayCubeSide_m = 0.1f;  // the original design's 100 mm cube (math/accel_array.hpp)

}  // namespace

bool Active(UnitContext& unit) { return unit.recorder.active(); }

Status Recorder::Start(UnitContext& unit, const RecordConfig& cfg) {
  if (state_ != State::kIdle) return Status::kBusy;
  if (cfg.seconds == 0 || cfg.seconds > kMaxSeconds || cfg.decimation == 0 ||
      cfg.decimation > kMaxDecimation) {
    return Status::kInvalidArgument;
  }
  if (!unit.front_end.Attach(this, kStreamAll)) return Status::kUnavailable;
  cfg_ = cfg;
  summary_ = RecordSummary{};
  header_sent_ = false;
  cycle_ = 0;
  temp_sent_ = false;
  next_temp_us_ = 0;
  stop_run_ = 0;
  len_ = 0;
  state_ = State::kStreaming;
  return Status::kOk;
}

bool Recorder::Queue(const std::uint8_t* data, std::size_t len) {
  if (len > kBufferSize - len_) return false;
  std::memcpy(buf_ + len_, data, len);
  len_ += len;
  return true;
}

void Recorder::QueueFrame(const rec::Frame& f) {
  std::uint8_t tmp[rec::kMaxFrameSize];
  const std::size_t n = rec::EncodeFrame(f, tmp, sizeof(tmp));
  if (n == 0) return;
  if (Queue(tmp, n)) {
    ++summary_.frames;
  } else {
    ++summary_.dropped;
  }
}

void Recorder::Drain(UnitContext& unit) {
  if (len_ == 0) return;
  const std::size_t n = unit.platform.console_uart.Write(buf_, len_);
  summary_.bytes += n;
  if (n > 0) {
    std::memmove(buf_, buf_ + n, len_ - n);
    len_ -= n;
  }
}

void Recorder::PollStop(UnitContext& unit) {
  std::uint8_t rx[64];
  for (int chunk = 0; chunk < 4; ++chunk) {  // bounded: 256 bytes per cycle
    const std::size_t n = unit.platform.console_uart.Read(rx, sizeof(rx));
    for (std::size_t i = 0; i < n; ++i) {
      stop_run_ = rx[i] == kStopByte ? stop_run_ + 1 : 0;
      if (stop_run_ >= kStopCount && state_ == State::kStreaming) Stop(unit, StopReason::kStopSequence);
    }
    if (n < sizeof(rx)) break;
  }
}

void Recorder::Stop(UnitContext& unit, StopReason reason) {
  summary_.reason = reason;
  rec::Frame ev;
  ev.type = rec::FrameType::kEvent;
  ev.t_us = summary_.duration_us;
  FixedTextOut<rec::kMaxPayload> text;
  text.Str("RECORD end frames ").Uint(summary_.frames + 1).Str(" dropped ").Uint(summary_.dropped);
  ev.text_len = static_cast<std::uint8_t>(text.size());
  std::memcpy(ev.text, text.c_str(), text.size());
  QueueFrame(ev);
  state_ = State::kDraining;
  Drain(unit);
}

void Recorder::OnImu(UnitContext& unit, const ImuRaw& raw) {
  if (state_ == State::kIdle) return;
  if (state_ == State::kDraining) {
    PollStop(unit);
    Drain(unit);
    if (len_ == 0) {
      state_ = State::kIdle;
      unit.front_end.Detach(this);
      unit.out.Line()
          .Str("RECORD done frames ")
          .Uint(summary_.frames)
          .Str(" dropped ")
          .Uint(summary_.dropped)
          .Str(" bytes ")
          .Uint(summary_.bytes)
          .Str(" seconds ")
          .Fixed(static_cast<float>(summary_.duration_us) * 1e-6f, 3)
          .Str(summary_.reason == StopReason::kStopSequence ? " stopped by host" : " time elapsed")
          .Line();
    }
    return;
  }
  if (!header_sent_) {
    header_sent_ = true;
    t0_us_ = raw.t_us;
    rec::FileHeader h;
    h.sensor_set = rec::kSensorAccelArray | rec::kSensorGyro | rec::kSensorMag | rec::kSensorAir |
                   rec::kSensorGps | rec::kSensorImuTemp;
    h.array_sensor_count = 4;
    h.array_cube_side_m = kArrayCubeSide_m;
    h.accel_rate_hz = static_cast<std::uint16_t>(kImuRate_hz / cfg_.decimation);
    h.gyro_rate_hz = h.accel_rate_hz;
    h.mag_rate_hz = static_cast<std::uint16_t>(kMagRate_hz);
    h.air_rate_hz = static_cast<std::uint16_t>(kAirRate_hz);
    h.gps_baud = 4800;
    h.calibration_id = 0;  // raw readings
    std::strncpy(h.description, "tetranav RECORD", rec::kDescriptionSize - 1);
    std::uint8_t hdr[rec::kHeaderSize];
    if (rec::EncodeHeader(h, hdr, sizeof(hdr))) static_cast<void>(Queue(hdr, sizeof(hdr)));
  }
  summary_.duration_us = Rel(raw.t_us);
  if (cycle_++ % cfg_.decimation == 0) {
    rec::Frame f;
    f.type = rec::FrameType::kAccelArray;
    f.t_us = Rel(raw.t_us);
    f.value_count = 12;
    for (int s = 0; s < 4; ++s)
      for (int i = 0; i < 3; ++i) f.values[s * 3 + i] = raw.accel_sensor_mps2[s][i];
    QueueFrame(f);
    rec::Frame g;
    g.type = rec::FrameType::kGyro;
    g.t_us = f.t_us;
    g.value_count = 3;
    for (int i = 0; i < 3; ++i) g.values[i] = raw.gyro_axis_radps[i];
    QueueFrame(g);
  }
  // The plate temperature once a second (the DS1620 converts in ~0.75 s), so a replay has what the
  // calibration's temperature terms and the gyro drift model use.
  if (ImuTempUsable(raw.imu_temp_c) && (!temp_sent_ || raw.t_us >= next_temp_us_)) {
    rec::Frame t;
    t.type = rec::FrameType::kImuTemp;
    t.t_us = Rel(raw.t_us);
    t.value_count = 1;
    t.values[0] = raw.imu_temp_c;
    QueueFrame(t);
    temp_sent_ = true;
    next_temp_us_ = raw.t_us + 1000000u;
  }
  PollStop(unit);
  if (state_ == State::kStreaming &&
      summary_.duration_us >= static_cast<std::uint64_t>(cfg_.seconds) * 1000000u) {
    Stop(unit, StopReason::kTime);
  }
  Drain(unit);
}

void Recorder::OnMag(UnitContext&, const nav::MagFrame& raw) {
  if (state_ != State::kStreaming || !header_sent_) return;
  rec::Frame f;
  f.type = rec::FrameType::kMag;
  f.t_us = Rel(raw.t_us);
  f.value_count = 3;
  for (int i = 0; i < 3; ++i) f.values[i] = raw.mag_sensor_nt[i];
  QueueFrame(f);
}

void Recorder::OnAir(UnitContext&, const nav::AirFrame& air) {
  if (state_ != State::kStreaming || !header_sent_) return;
  rec::Frame f;
  f.type = rec::FrameType::kAir;
  f.t_us = Rel(air.t_us);
  f.value_count = 3;
  f.values[0] = air.static_pa;
  f.values[1] = air.diff_pa;
  f.values[2] = air.static_temp_c;
  QueueFrame(f);
}

void Recorder::OnNmea(UnitContext&, std::uint64_t t_us, const char* sentence, std::size_t len) {
  if (state_ != State::kStreaming || !header_sent_ || len > rec::kMaxPayload) return;
  rec::Frame f;
  f.type = rec::FrameType::kGpsNmea;
  f.t_us = Rel(t_us);
  f.text_len = static_cast<std::uint8_t>(len);
  std::memcpy(f.text, sentence, len);
  QueueFrame(f);
}

}  // namespace tn::app::recording
