#include "firmware/app/front_end.hpp"

#include <cmath>

#include "firmware/app/calibration/apply.hpp"

namespace tn::app {

bool SensorFrontEnd::Attach(SensorObserver* obs, std::uint8_t streams) {
  streams &= kStreamAll;
  if (obs == nullptr || streams == 0) return false;
  for (SensorObserver* o : observers_) {
    if (o == obs) return false;
  }
  for (std::size_t i = 0; i < kMaxObservers; ++i) {
    if (observers_[i] == nullptr) {
      observers_[i] = obs;
      streams_[i] = streams;
      Refresh();
      return true;
    }
  }
  return false;
}

void SensorFrontEnd::Detach(SensorObserver* obs) {
  for (std::size_t i = 0; i < kMaxObservers; ++i) {
    if (observers_[i] == obs) {
      observers_[i] = nullptr;
      streams_[i] = 0;
    }
  }
  Refresh();
}

void SensorFrontEnd::Refresh() {
  std::uint8_t any = 0;
  for (std::uint8_t s : streams_) any = static_cast<std::uint8_t>(any | s);
  any_ = any;
}

std::size_t SensorFrontEnd::ObserverCount(SensorStream stream) const {
  std::size_t n = 0;
  for (std::size_t i = 0; i < kMaxObservers; ++i) n += (streams_[i] & stream) != 0 ? 1u : 0u;
  return n;
}

// Each loop re-reads the slot: an observer may detach itself (or another) from inside its call.
void SensorFrontEnd::Imu(UnitContext& unit, ImuRaw& raw) {
  if ((any_ & kStreamImu) != 0) {
    for (std::size_t i = 0; i < kMaxObservers; ++i) {
      if ((streams_[i] & kStreamImu) != 0) observers_[i]->OnImu(unit, raw);
    }
  }
  // Stored SELF_CALIBRATE result at the plate temperature; raw while a session collects poses.
  calibration::ApplyImu(unit, raw, ImuTempUsable(raw.imu_temp_c) ? raw.imu_temp_c : NAN);
}

MagSample SensorFrontEnd::Mag(UnitContext& unit, const nav::MagFrame& raw) {
  if ((any_ & kStreamMag) != 0) {
    for (std::size_t i = 0; i < kMaxObservers; ++i) {
      if ((streams_[i] & kStreamMag) != 0) observers_[i]->OnMag(unit, raw);
    }
  }
  MagSample s;
  s.t_us = raw.t_us;
  for (int k = 0; k < 3; ++k) s.mag_body_nt[k] = raw.mag_sensor_nt[k];
  calibration::ApplyMag(unit, s.mag_body_nt);  // pass-through when none is stored
  return s;
}

void SensorFrontEnd::Air(UnitContext& unit, const nav::AirFrame& air) {
  if ((any_ & kStreamAir) == 0) return;
  for (std::size_t i = 0; i < kMaxObservers; ++i) {
    if ((streams_[i] & kStreamAir) != 0) observers_[i]->OnAir(unit, air);
  }
}

void SensorFrontEnd::Nmea(UnitContext& unit, std::uint64_t t_us, const char* sentence, std::size_t len) {
  if ((any_ & kStreamNmea) == 0 || sentence == nullptr || len == 0) return;
  for (std::size_t i = 0; i < kMaxObservers; ++i) {
    if ((streams_[i] & kStreamNmea) != 0) observers_[i]->OnNmea(unit, t_us, sentence, len);
  }
}

}  // namespace tn::app
