#include "firmware/app/nav/nav_health.hpp"

#include "drivers/hmc5883l/hmc5883l.hpp"
#include "drivers/scp1000/scp1000.hpp"
#include "firmware/app/nav/nav_system.hpp"
#include "firmware/app/task_rates.hpp"
#include "math/array_degraded.hpp"
#include "math/units.hpp"

namespace tn::app::nav {
namespace {

// Full scales: H48C +-3 g (Hitachi H48C / Parallax 28026 datasheet) and LISY300AL +-300 deg/s (ST datasheet);
// a reading within 1 % of it counts as saturated. Stuck: 1 s of identical readings (the IMU and magnetometer
// task rates of task_rates.hpp: one sample per run; 20 at the air data's 20 Hz). Silent: 10 missed periods
// (GPS: 3 s without a sentence; the PMB-648 sends several a second).
constexpr float kH48cFullScale_mps2 = 3.0f * math::kStandardGravityF_mps2 * 0.99f;
constexpr float kLisy300FullScale_radps = 300.0f * math::kPiF / 180.0f * 0.99f;  // 300 deg/s, bits as before
// Magnetometer: the largest reading the HMC5883L can give, 2048 counts at its least sensitive gain (GN = 7,
// 230 LSB/Ga, datasheet table 9), 1 Ga = 1e5 nT: 890,435 nT. Barometer: the top of the SCP1000's measuring
// range, 120 kPa (table 1); the impact pressure shares the limit (it cannot exceed the static pressure's
// range either). A reading at or beyond them (1e38 from a broken line) is saturated, not merely stuck.
constexpr float kHmc5883lMaxField_nt =
    2048.0f / drivers::hmc5883l::kGainLsbPerGauss[drivers::hmc5883l::kGainLsbPerGauss.size() - 1] * 1.0e5f;
constexpr float kScp1000MaxPressure_pa = drivers::Scp1000Params{}.max_pressure_pa;
constexpr std::uint32_t kAirDataRate_hz = 20;  // the pressure samples' rate (the air_data task runs faster)
constexpr drivers::SignalLimits kImuLimits{kH48cFullScale_mps2, kImuRate_hz, 10u * kImuPeriod_us};
constexpr drivers::SignalLimits kGyroLimits{kLisy300FullScale_radps, kImuRate_hz, 10u * kImuPeriod_us};
constexpr drivers::SignalLimits kLimits[kHealthSensorCount] = {
    kImuLimits,
    kImuLimits,
    kImuLimits,
    kImuLimits,
    kGyroLimits,
    {kHmc5883lMaxField_nt, kMagRate_hz, 10u * (1000000u / kMagRate_hz)},
    {kScp1000MaxPressure_pa, kAirDataRate_hz, 10u * (1000000u / kAirDataRate_hz)},
    {0.0f, 0, 3000000},
};

}  // namespace

float FullDecodeError_mps2(const std::array<math::Vec3<float>, 4>& arr_mps2,
                           const math::Vec3<float>& a_c_without_mps2) {
  const math::Vec3<float> mean = (arr_mps2[0] + arr_mps2[1] + arr_mps2[2] + arr_mps2[3]) * 0.25f;
  return (mean - a_c_without_mps2).cwiseAbs().maxCoeff();
}

const char* HealthSensorName(std::size_t i) {
  static const char* const kNames[kHealthSensorCount] = {"h48c0", "h48c1", "h48c2", "h48c3",
                                                         "gyro",  "mag",   "baro",  "gps"};
  return i < kHealthSensorCount ? kNames[i] : "?";
}

NavHealth::NavHealth() {
  for (std::size_t i = 0; i < kHealthSensorCount; ++i) mon_[i] = drivers::SignalMonitor(kLimits[i]);
}

void NavHealth::OnInertial(const InertialFrame& f) {
  if (f.has_array) {
    for (std::size_t i = 0; i < 4; ++i) mon_[kH48c0 + i].Sample(f.array_mps2[i], 3, f.t_us);
  }
  if (f.has_gyro) mon_[kGyros].Sample(f.gyro_radps, 3, f.t_us);
}

void NavHealth::OnMag(const MagFrame& m) { mon_[kMagnetometer].Sample(m.mag_sensor_nt, 3, m.t_us); }

void NavHealth::OnAir(const AirFrame& a) {
  const float v[2] = {a.static_pa, a.diff_pa};
  mon_[kBarometer].Sample(v, 2, a.t_us);
}

void NavHealth::OnNmea(std::uint64_t t_us, std::size_t len) {
  const float v = static_cast<float>(len);
  mon_[kGpsLink].Sample(&v, 1, t_us);
}

HealthSnapshot NavHealth::Snapshot(std::uint64_t now_us) const {
  HealthSnapshot s;
  for (std::size_t i = 0; i < kHealthSensorCount; ++i) {
    s.state[i] = static_cast<std::uint8_t>(mon_[i].State(now_us));
    s.since_us[i] = mon_[i].SinceUs(now_us);
  }
  const int ex = ArrayExclusion(s);
  s.array_excluded = static_cast<std::int8_t>(ex >= 0 && ex < 4 ? ex : -1);
  return s;
}

int NavHealth::ArrayExclusion(const HealthSnapshot& s) {
  int bad = -1, count = 0;
  for (int i = 0; i < 4; ++i) {
    if (Faulty(static_cast<drivers::SensorState>(s.state[kH48c0 + i]))) {
      bad = i;
      ++count;
    }
  }
  return count > 1 ? kArrayUnusable : bad;
}

void NavHealth::Print(const HealthSnapshot& s, TextOut& out) {
  out.Str("sensors");
  bool any = false;
  for (std::size_t i = 0; i < kHealthSensorCount; ++i) {
    const auto st = static_cast<drivers::SensorState>(s.state[i]);
    if (!Faulty(st)) continue;
    out.Str(any ? ", " : " ")
        .Str(HealthSensorName(i))
        .Char(' ')
        .Str(st == drivers::SensorState::kStale ? "silent" : drivers::ToString(st))
        .Str(" since ")
        // Via double: a 64-bit microsecond count goes to seconds exactly before float's 24-bit rounding
        // (once per STATUS line, not in a 200 Hz path).
        .Fixed(static_cast<float>(static_cast<double>(s.since_us[i]) * 1e-6), 3)
        .Str(" s");
    any = true;
  }
  if (!any) out.Str(" ok");
  const int ex = ArrayExclusion(s);
  if (ex >= 0 && ex < 4) {
    out.Str("; array degraded (")
        .Str(HealthSensorName(static_cast<std::size_t>(ex)))
        .Str(" out: specific force from the other three and the gyros, no array rate)");
  } else if (ex == kArrayUnusable) {
    out.Str("; array unusable (more than one H48C faulty: no array solution, inertial samples rejected)");
  }
  out.Line();
}

std::size_t NavHealth::FormatCsv(const HealthSnapshot& s, char* out, std::size_t cap) {
  FixedTextOut<160> t;
  for (std::size_t i = 0; i < kHealthSensorCount; ++i) {
    const auto st = static_cast<drivers::SensorState>(s.state[i]);
    if (!Faulty(st)) continue;
    if (t.size() > 0) t.Char(';');
    t.Str(HealthSensorName(i))
        .Char(':')
        .Str(st == drivers::SensorState::kStale        ? "silent"
             : st == drivers::SensorState::kOutOfRange ? "out_of_range"
             : st == drivers::SensorState::kNoAnswer   ? "no_answer"
                                                       : drivers::ToString(st))
        .Char('@')
        .Fixed(static_cast<float>(static_cast<double>(s.since_us[i]) * 1e-6), 3);
  }
  if (t.size() == 0) t.Str("none");
  if (cap == 0) return 0;
  std::size_t n = t.size() < cap - 1 ? t.size() : cap - 1;
  for (std::size_t i = 0; i < n; ++i) out[i] = t.c_str()[i];
  out[n] = '\0';
  return n;
}

// ---- NavSystem's degraded array mode (kept out of nav_system.cpp) ----

int NavSystem::DegradedArray(std::uint64_t t_us) {
  state_.health = health_.Snapshot(t_us);
  if (state_.health.array_excluded < 0) inflated_for_ = -1;
  return state_.health.array_excluded >= 0 ? state_.health.array_excluded
                                           : NavHealth::ArrayExclusion(state_.health);
}

// One H48C faulty: the specific force at the array centroid (and alpha) from the other three by least squares
// with the gyro rate (math/array_degraded.hpp); the array's own rate decode is off (omega_array 0). The gyro
// bias stays the estimator's state (the mechanization takes the raw rate, as in the full decode).
Status NavSystem::DecodeDegraded(const ImuRaw& raw, const std::array<math::Vec3<float>, 4>& arr,
                                 const math::Vec3<float>& gyro_readings, ImuSample& out) {
  const auto w = gyro_array_.gyros().Rate(gyro_readings);
  if (!w.ok()) {
    ++state_.decode_errors;
    return Status::kInvalidArgument;
  }
  const auto m =
      math::DecodeArrayWithout<float, 4>(gyro_array_.array().R(), arr, state_.health.array_excluded, *w);
  if (!m.ok()) {
    ++state_.decode_errors;
    return Status::kInvalidArgument;
  }
  // The monitor names a stuck sensor only after its run of identical readings (1 s): until then the full
  // decode integrated it, with the error it has now against the decode without the sensor. The estimator's
  // covariance is widened by that error over that interval (InsFilter::AddUnmodelledAccel), not left
  // claiming centimetres per second.
  const std::int8_t ex = state_.health.array_excluded;
  if (ex != inflated_for_) {
    inflated_for_ = ex;
    const std::uint64_t since_us = state_.health.since_us[kH48c0 + static_cast<std::size_t>(ex)];
    const float dt_s = raw.t_us > since_us ? static_cast<float>(raw.t_us - since_us) * 1e-6f : 0.0f;
    (void)ekf_.AddUnmodelledAccel(FullDecodeError_mps2(arr, m->a_c_mps2), dt_s);  // kNotAligned: none due
  }
  last_decode_us_ = raw.t_us;
  have_decode_time_ = true;
  const math::Vec3<float> w_gyro = *w;
  for (int k = 0; k < 3; ++k) {
    out.specific_force_body_mps2[k] = m->a_c_mps2(k);
    out.omega_body_radps[k] = w_gyro(k);
    state_.omega_gyro_radps[k] = w_gyro(k) - state_.gyro_bias_radps[k];
    state_.omega_array_radps[k] = 0.0f;
    state_.alpha_array_radps2[k] = m->alpha_radps2(k);
    state_.triad_mps2[k] = triad_[k];
    last_f_[k] = m->a_c_mps2(k);
  }
  ++state_.degraded_samples;
  out.t_us = raw.t_us;
  out.valid = true;
  return Status::kOk;
}

}  // namespace tn::app::nav
