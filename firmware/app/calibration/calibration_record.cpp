// The stored calibration record (calibration_set.hpp "Record layout"): encoding and the decoder that
// validates what the record store loads. Pure (no App, no storage), so the settings-record fuzz target
// (tests/fuzz/fuzz_settings.cpp) builds it on its own.
#include <cmath>

#include "drivers/common/little_endian.hpp"
#include "firmware/app/calibration/calibration_set.hpp"

namespace tn::app::calibration {
namespace {

using drivers::GetLe32;
using drivers::PutLe32;
void PutF(std::uint8_t*& p, float f) {
  drivers::PutLeF32(p, f);
  p += 4;
}
float GetF(const std::uint8_t*& p) {
  const float f = drivers::GetLeF32(p);
  p += 4;
  return f;
}

}  // namespace

bool EncodeRecord(const CalibrationSet& set, std::uint8_t* out, std::size_t cap) {
  if (out == nullptr || cap < kRecordSize) return false;
  PutLe32(out, kRecordMagic);
  out[4] = static_cast<std::uint8_t>(kRecordVersion);
  out[5] = static_cast<std::uint8_t>(kRecordVersion >> 8);
  out[6] = static_cast<std::uint8_t>(kSlotCount);
  out[7] = 0;
  PutLe32(out + 8, set.valid_mask);
  std::uint8_t* p = out + 12;
  for (std::size_t s = 0; s < kSlotCount; ++s) {
    const calib::SensorModel<float>& m = set.model[s];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) PutF(p, m.matrix(r, c));
    for (int i = 0; i < 3; ++i) PutF(p, m.bias(i));
    for (int i = 0; i < 3; ++i) PutF(p, m.bias_drift_per_c(i));
    PutF(p, m.scale_drift_per_c);
    PutF(p, m.t_cal_c);
    PutF(p, m.has_temperature ? 1.0f : 0.0f);
    PutF(p, set.residual_rms[s]);
    p[0] = static_cast<std::uint8_t>(set.poses[s]);
    p[1] = static_cast<std::uint8_t>(set.poses[s] >> 8);
    p[2] = set.parameters[s];
    p[3] = 0;
    p += 4;
  }
  return true;
}

bool DecodeRecord(const std::uint8_t* data, std::size_t len, CalibrationSet& out) {
  if (data == nullptr || len != kRecordSize || GetLe32(data) != kRecordMagic) return false;
  if ((data[4] | (data[5] << 8)) != kRecordVersion || data[6] != kSlotCount) return false;
  CalibrationSet set;
  set.valid_mask = GetLe32(data + 8);
  if ((set.valid_mask >> kSlotCount) != 0) return false;
  const std::uint8_t* p = data + 12;
  for (std::size_t s = 0; s < kSlotCount; ++s) {
    calib::SensorModel<float>& m = set.model[s];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) m.matrix(r, c) = GetF(p);
    for (int i = 0; i < 3; ++i) m.bias(i) = GetF(p);
    for (int i = 0; i < 3; ++i) m.bias_drift_per_c(i) = GetF(p);
    m.scale_drift_per_c = GetF(p);
    m.t_cal_c = GetF(p);
    m.has_temperature = GetF(p) != 0.0f;
    set.residual_rms[s] = GetF(p);
    set.poses[s] = static_cast<std::uint16_t>(p[0] | (p[1] << 8));
    set.parameters[s] = p[2];
    p += 4;
    const bool finite = m.matrix.allFinite() && m.bias.allFinite() && m.bias_drift_per_c.allFinite() &&
                        std::isfinite(m.scale_drift_per_c) && std::isfinite(m.t_cal_c) &&
                        std::isfinite(set.residual_rms[s]);
    if (!finite) return false;
  }
  out = set;
  return true;
}

}  // namespace tn::app::calibration
