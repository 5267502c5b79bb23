// `tnav ins --imu FILE.tnr`: a recording of the unit as estimator input (see tnav_ins_tnr.hpp).
#include "host_sim/tools/tnav_ins_tnr.hpp"

#include <sys/stat.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "drivers/gps/gps.hpp"
#include "drivers/nmea/nmea.hpp"
#include "drivers/recording/format.hpp"
#include "firmware/app/nav/array_aiding.hpp"
#include "firmware/app/nav/nav_health.hpp"
#include "firmware/app/nav/nav_system.hpp"
#include "host_sim/recording_io.hpp"
#include "math/accel_array.hpp"
#include "math/array_degraded.hpp"
#include "math/atmosphere.hpp"
#include "math/civil_time.hpp"
#include "math/imu6.hpp"
#include "math/magnetic_model.hpp"
#include "math/units.hpp"

namespace tn::host {
namespace {

using math::kPi;
constexpr std::uint64_t kGpsLagUs = 100000;       // NavParams::gps_first_sentence_lag_s
constexpr std::uint64_t kGpsCycleGapUs = 150000;  // NavParams::gps_cycle_gap_us
using Vec3d = Eigen::Vector3d;

// Horizontal/vertical 1-sigma of a fix as the unit's filter takes it (nav_system.cpp).
double SigmaH(const drivers::nmea::Fix& f) {
  return 1.5 * (f.has_hdop && f.hdop > 0.5f ? static_cast<double>(f.hdop) : 1.5);
}

bool UsableFix(const drivers::nmea::Fix& f) {
  return f.has_position && f.has_alt &&
         (f.mode == drivers::nmea::FixMode::k2d || f.mode == drivers::nmea::FixMode::k3d);
}

}  // namespace

struct TnrInsSource::Impl {
  std::string path;
  RecordingReader reader;
  drivers::recording::FileHeader header;
  std::uint64_t file_size = 0;
  math::GyroArrayImu<double, 4> imu;
  bool unit = false;                      // SetUnitMode: NavSystem's decode and rules
  math::GyroArrayImu<float, 4> imu_unit;  // the unit's float decode
  bool have_unit_decode = false;
  std::uint64_t last_unit_decode_us = 0;
  app::nav::NavHealth health;  // the unit's sensor health monitor: a faulty H48C is left out, as NavSystem
  std::int8_t inflated_for = -1;
  float array_w_std_radps2 = 0;  // NavSystem::Install: the array-rate sample's noise scale
  // Array/gyro pairing.
  bool have_array = false;
  drivers::recording::Frame array{};
  bool have_gyro = false;
  double gyro[3] = {};
  bool have_prev = false;
  std::uint64_t prev_t_us = 0;
  Vec3d prev_w = Vec3d::Zero(), prev_f = Vec3d::Zero();
  // GPS cycle.
  drivers::nmea::FixAssembler fixes;
  bool cycle_open = false;
  std::uint64_t cycle_first_us = 0, last_nmea_us = 0;
  drivers::nmea::Date last_date{};
  // Events waiting for the look-ahead, in time order per kind (each kind arrives in order).
  std::deque<TnrEvent> imu_q, aux_q;
  std::uint64_t horizon_us = 0;
  bool eof = false;
  std::string error;

  void PushAux(const TnrEvent& e) {
    // Aux events of different kinds interleave: keep the queue sorted (insertion from the back, short moves).
    auto it = aux_q.end();
    while (it != aux_q.begin() && (it - 1)->t_us > e.t_us) --it;
    aux_q.insert(it, e);
  }

  std::uint64_t arrival_us = 0;  // the frame time at which the cycle being emitted closed

  void EmitFix(const drivers::nmea::Fix& f, std::uint64_t first_us, TnrStats* st) {
    if (f.date.valid) last_date = f.date;
    if (!UsableFix(f)) {
      ++st->no_fix_cycles;
      return;
    }
    std::uint64_t t_us = first_us >= kGpsLagUs ? first_us - kGpsLagUs : 0;
    if (!unit && f.time.valid && last_date.valid && header.start_unix_s != 0) {
      // The fix's own UTC on the recording clock, when it is consistent with the arrival (0..1 s before it).
      const std::int64_t unix_ms =
          math::DaysFromCivil(last_date.year, last_date.month, last_date.day) * 86400000 +
          static_cast<std::int64_t>(f.time.ms);
      const std::int64_t rel_us = (unix_ms - static_cast<std::int64_t>(header.start_unix_s) * 1000) * 1000;
      if (rel_us >= 0 && static_cast<std::uint64_t>(rel_us) <= first_us &&
          first_us - static_cast<std::uint64_t>(rel_us) <= 1000000) {
        t_us = static_cast<std::uint64_t>(rel_us);
      }
    }
    TnrEvent e;
    e.kind = TnrEvent::kGnss;
    e.t_us = t_us;
    e.lat_deg = f.lat_deg;
    e.lon_deg = f.lon_deg;
    e.h_m = static_cast<double>(f.alt_msl_m) + (f.has_geoid_sep ? static_cast<double>(f.geoid_sep_m) : 0.0);
    const double sh = SigmaH(f);
    e.pos_std_m[0] = e.pos_std_m[1] = sh;
    e.pos_std_m[2] = 2.0 * sh;
    if (f.has_speed && f.has_track) {
      e.has_vel = true;
      const double tr = static_cast<double>(f.track_deg) * kPi / 180.0;
      e.vel_ned_mps[0] = static_cast<double>(f.speed_mps) * std::cos(tr);
      e.vel_ned_mps[1] = static_cast<double>(f.speed_mps) * std::sin(tr);
      e.vel_ned_mps[2] = 0.0;
      e.vel_std_mps[0] = e.vel_std_mps[1] = 0.2;
      e.vel_std_mps[2] = 5.0;  // RMC has no vertical speed: effectively unknown
    }
    if (unit) {
      // NavSystem::HandleFix: the velocity from drivers/gps in float, a looser vertical sigma.
      float vn = 0.0f, ve = 0.0f;
      e.has_vel = drivers::gps::VelocityNe(f, vn, ve);
      e.vel_ned_mps[0] = static_cast<double>(vn);
      e.vel_ned_mps[1] = static_cast<double>(ve);
      e.vel_ned_mps[2] = 0.0;
      e.vel_std_mps[0] = e.vel_std_mps[1] = 0.2;
      e.vel_std_mps[2] = 10.0;
      e.speed_mps = f.has_speed ? f.speed_mps : 0.0f;
    }
    e.arrival_us = arrival_us;
    ++st->gnss;
    PushAux(e);
  }

  void OnNmea(const drivers::recording::Frame& fr, TnrStats* st) {
    drivers::nmea::Sentence s;
    const drivers::nmea::ParseError pe = drivers::nmea::ParseSentence(fr.text, fr.text_len, s);
    last_nmea_us = fr.t_us;
    if (pe == drivers::nmea::ParseError::kUnsupported) return;
    if (pe != drivers::nmea::ParseError::kOk) {
      ++st->nmea_bad;
      return;
    }
    drivers::nmea::Fix closed;
    arrival_us = fr.t_us;
    if (fixes.Add(s, closed)) {
      EmitFix(closed, cycle_first_us, st);
      cycle_first_us = fr.t_us;
    } else if (!cycle_open) {
      cycle_first_us = fr.t_us;
    }
    cycle_open = true;
  }

  void CloseCycleIfQuiet(std::uint64_t now_us, TnrStats* st) {
    if (!cycle_open || now_us < last_nmea_us + kGpsCycleGapUs) return;
    arrival_us = last_nmea_us + kGpsCycleGapUs;
    drivers::nmea::Fix closed;
    if (fixes.Flush(closed)) EmitFix(closed, cycle_first_us, st);
    cycle_open = false;
  }

  // Decodes the pending array frame with the latest gyro frame at or before it.
  void DecodeArray(TnrStats* st) {
    have_array = false;
    if (!have_gyro) return;
    if (unit) {
      DecodeArrayUnit(st);
      return;
    }
    std::array<Vec3d, 4> arr;
    for (int i = 0; i < 4; ++i) {
      arr[static_cast<std::size_t>(i)] =
          Vec3d(array.values[3 * i], array.values[3 * i + 1], array.values[3 * i + 2]);
    }
    const double dt = have_prev && array.t_us > prev_t_us
                          ? static_cast<double>(array.t_us - prev_t_us) * 1e-6
                          : (header.accel_rate_hz > 0 ? 1.0 / header.accel_rate_hz : 0.005);
    const auto r = imu.Update(arr, Vec3d(gyro[0], gyro[1], gyro[2]), dt);
    if (!r.ok()) {
      ++st->decode_errors;
      return;
    }
    const Vec3d w = r->omega_gyro_radps, f = r->a_c_mps2;
    if (have_prev && array.t_us > prev_t_us) {
      // Trapezoid: increments over (t_prev, t] from the point samples at both ends.
      TnrEvent e;
      e.kind = TnrEvent::kImu;
      e.t_us = array.t_us;
      e.dt_s = dt;
      for (int k = 0; k < 3; ++k) {
        e.dtheta_rad[k] = 0.5 * (prev_w(k) + w(k)) * dt;
        e.dv_mps[k] = 0.5 * (prev_f(k) + f(k)) * dt;
      }
      imu_q.push_back(e);
      ++st->imu;
    }
    have_prev = true;
    prev_t_us = array.t_us;
    prev_w = w;
    prev_f = f;
  }

  // NavSystem::Decoder: the float decode with the interval since the last decoded sample (the nominal one
  // first); the event carries the point samples (the unit's mechanization takes rate x interval).
  void DecodeArrayUnit(TnrStats* st) {
    std::array<Eigen::Vector3f, 4> arr;
    for (int i = 0; i < 4; ++i) {
      arr[static_cast<std::size_t>(i)] =
          Eigen::Vector3f(array.values[3 * i], array.values[3 * i + 1], array.values[3 * i + 2]);
    }
    float dt = 0.005f;
    if (have_unit_decode && array.t_us > last_unit_decode_us) {
      dt = static_cast<float>(array.t_us - last_unit_decode_us) * 1e-6f;
    }
    const Eigen::Vector3f g(static_cast<float>(gyro[0]), static_cast<float>(gyro[1]),
                            static_cast<float>(gyro[2]));
    app::nav::InertialFrame hf;
    hf.t_us = array.t_us;
    hf.has_array = hf.has_gyro = true;
    for (int i = 0; i < 12; ++i) hf.array_mps2[i / 3][i % 3] = array.values[i];
    for (int k = 0; k < 3; ++k) hf.gyro_radps[k] = static_cast<float>(gyro[k]);
    health.OnInertial(hf);
    const app::nav::HealthSnapshot snap = health.Snapshot(array.t_us);
    TnrEvent e;
    e.kind = TnrEvent::kImu;
    e.t_us = array.t_us;
    if (app::nav::NavHealth::ArrayExclusion(snap) == app::nav::kArrayUnusable) {
      ++st->decode_errors;  // NavSystem::Decoder: no array solution, the sample is refused
      return;
    }
    if (snap.array_excluded < 0) {
      inflated_for = -1;
      const auto r = imu_unit.Update(arr, g, dt);
      if (!r.ok()) {
        ++st->decode_errors;
        return;
      }
      for (int k = 0; k < 3; ++k) {
        e.f_body_mps2[k] = r->a_c_mps2(k);
        e.omega_body_radps[k] = r->omega_gyro_radps(k);
      }
      e.has_array_rate = !app::nav::Faulty(static_cast<drivers::SensorState>(snap.state[app::nav::kGyros]));
      for (int i = 0; i < 9; ++i) e.omega_outer_radps2[i] = r->omega_outer_radps2(i / 3, i % 3);
      e.array_w_std_radps2 = array_w_std_radps2;
    } else {
      // NavSystem::DecodeDegraded: the other three and the gyro rate (math/array_degraded.hpp).
      const math::AccelArrayDecoder<float, 4>& dec = imu_unit.array();
      if (dec.has_rotations()) {
        for (std::size_t i = 0; i < 4; ++i) arr[i] = dec.rotations()[i] * arr[i];
      }
      const auto w = imu_unit.gyros().Rate(g);
      if (!w.ok()) {
        ++st->decode_errors;
        return;
      }
      const auto m = math::DecodeArrayWithout<float, 4>(dec.R(), arr, snap.array_excluded, *w);
      if (!m.ok()) {
        ++st->decode_errors;
        return;
      }
      if (snap.array_excluded != inflated_for) {
        inflated_for = snap.array_excluded;
        const std::uint64_t since_us =
            snap.since_us[app::nav::kH48c0 + static_cast<std::size_t>(inflated_for)];
        e.unmodelled_accel_mps2 = app::nav::FullDecodeError_mps2(arr, m->a_c_mps2);
        e.unmodelled_s = array.t_us > since_us ? static_cast<float>(array.t_us - since_us) * 1e-6f : 0.0f;
      }
      for (int k = 0; k < 3; ++k) {
        e.f_body_mps2[k] = m->a_c_mps2(k);
        e.omega_body_radps[k] = (*w)(k);
      }
    }
    last_unit_decode_us = array.t_us;
    have_unit_decode = true;
    imu_q.push_back(e);
    ++st->imu;
  }

  // Reads one frame; false at the end or on error.
  bool ReadOne(TnrStats* st) {
    drivers::recording::Frame fr;
    const RecordingReader::Status rs = reader.Next(fr);
    if (rs == RecordingReader::kError) {
      error = path + ": " + reader.error();
      return false;
    }
    if (rs == RecordingReader::kEnd) {
      if (have_array) DecodeArray(st);
      CloseCycleIfQuiet(UINT64_MAX / 2, st);
      if (cycle_open) {
        drivers::nmea::Fix closed;
        if (fixes.Flush(closed)) EmitFix(closed, cycle_first_us, st);
        cycle_open = false;
      }
      st->damaged_frames = reader.stats().crc_errors + reader.stats().bad_length + reader.stats().truncated;
      eof = true;
      return false;
    }
    if (reader.stats().segments > 1) {
      char buf[64];
      std::snprintf(buf, sizeof buf, " (byte %llu)", static_cast<unsigned long long>(reader.frame_offset()));
      error =
          path + buf + ": a second recording starts here (a further header or a sensor's time going back)";
      return false;
    }
    if (fr.t_us > horizon_us) horizon_us = fr.t_us;
    if (have_array && fr.t_us > array.t_us) DecodeArray(st);
    CloseCycleIfQuiet(fr.t_us, st);
    switch (fr.type) {
      case drivers::recording::FrameType::kAccelArray:
        if (fr.value_count != 12) break;  // only a 4-sensor array feeds the decoder (as RecordingFeed)
        if (have_array) DecodeArray(st);
        array = fr;
        have_array = true;
        break;
      case drivers::recording::FrameType::kGyro:
        if (have_array && fr.t_us > array.t_us) DecodeArray(st);
        for (int k = 0; k < 3; ++k) gyro[k] = fr.values[k];
        have_gyro = true;
        break;
      case drivers::recording::FrameType::kMag: {
        TnrEvent e;
        e.kind = TnrEvent::kMag;
        e.t_us = fr.t_us;
        for (int k = 0; k < 3; ++k) e.mag_nt[k] = fr.values[k];
        ++st->mag;
        PushAux(e);
        break;
      }
      case drivers::recording::FrameType::kAir: {
        const auto h = math::atmosphere::PressureAltitude_m<double>(static_cast<double>(fr.values[0]));
        if (!h.ok()) break;
        TnrEvent e;
        e.static_pa = fr.values[0];
        e.kind = TnrEvent::kBaro;
        e.t_us = fr.t_us;
        e.baro_h_m = *h;
        ++st->baro;
        PushAux(e);
        break;
      }
      case drivers::recording::FrameType::kGpsNmea:
        OnNmea(fr, st);
        break;
      default:
        break;
    }
    if (imu_q.size() + aux_q.size() > kMaxPending) {
      error = path + ": more than " + std::to_string(kMaxPending) +
              " samples within the look-ahead: streams too far apart in the file";
      return false;
    }
    return true;
  }
};

TnrInsSource::TnrInsSource() : impl_(new Impl) {}
TnrInsSource::~TnrInsSource() = default;

bool IsTnrFile(const std::string& path) {
  if (path.size() >= 4 && path.compare(path.size() - 4, 4, ".tnr") == 0) return true;
  // Only a regular file is sniffed: reading the magic from a pipe would take it from the text reader, and
  // opening a FIFO with no writer would block (a device or directory is refused by the text reader).
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return false;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return false;
  std::uint8_t m[8] = {};
  const std::size_t n = std::fread(m, 1, 8, f);
  std::fclose(f);
  return n == 8 && std::memcmp(m, drivers::recording::kMagic, 8) == 0;
}

namespace {

// "" if the header describes what the replay needs (a 4-sensor array on a cube, rate gyros), else why not.
std::string CheckTnrHeader(const drivers::recording::FileHeader& h) {
  if (!(h.sensor_set & drivers::recording::kSensorAccelArray) || h.array_sensor_count != 4 ||
      !(h.array_cube_side_m > 0.0f) || !std::isfinite(h.array_cube_side_m)) {
    return "the recording has no 4-sensor accelerometer array with a cube side (header)";
  }
  if (!(h.sensor_set & drivers::recording::kSensorGyro)) return "the recording has no rate gyros (header)";
  return std::string();
}

// The gyro-plus-array IMU of the header's cube (sensors on alternate corners, gyros on the body axes), in
// scalar T. False if the geometry does not decode.
template <typename T>
bool MakeCubeImu(float cube_side_m, math::GyroArrayImu<T, 4>* imu) {
  using V = Eigen::Matrix<T, 3, 1>;
  const auto positions = math::CubeArrayPositions<T>(static_cast<T>(cube_side_m));
  const auto array = math::AccelArrayDecoder<T, 4>::Create(positions);
  const std::array<V, 3> axes = {V(1, 0, 0), V(0, 1, 0), V(0, 0, 1)};
  const auto gyros = math::Imu6<T>::Create(axes);
  if (!array.ok() || !gyros.ok()) return false;
  *imu = math::GyroArrayImu<T, 4>(*gyros, *array);
  return true;
}

// The field at the first usable GPS fix (WMM2025 on its date, or the header's start date).
struct FirstFixField {
  bool frames = false;  // the recording holds at least one valid frame
  bool valid = false;   // a fix and a date were found and the model evaluated
  double decl_rad = 0, f_nt = 0, incl_rad = 0;
};

// First pass (streaming, GPS only): the first usable fix and its date give the magnetic declination.
bool ScanFirstFix(const std::string& path, const drivers::recording::FileHeader& h, FirstFixField* out,
                  std::string& err) {
  RecordingReader pre;
  if (!pre.Open(path, err)) return false;
  drivers::nmea::FixAssembler fa;
  drivers::recording::Frame fr;
  drivers::nmea::Date date{};
  while (pre.Next(fr) == RecordingReader::kFrame) {
    out->frames = true;
    if (fr.type != drivers::recording::FrameType::kGpsNmea) continue;
    drivers::nmea::Sentence s;
    if (drivers::nmea::ParseSentence(fr.text, fr.text_len, s) != drivers::nmea::ParseError::kOk) continue;
    drivers::nmea::Fix closed;
    if (!fa.Add(s, closed)) continue;
    if (closed.date.valid) date = closed.date;
    if (!UsableFix(closed)) continue;
    int y = date.year, m = date.month, dd = date.day;
    if (!date.valid) {
      if (h.start_unix_s == 0) break;
      math::CivilFromDays(static_cast<std::int64_t>(h.start_unix_s / 86400), y, m, dd);
    }
    const auto dy = math::DecimalYear(y, m, dd);
    if (!dy.ok()) break;
    const auto el = math::EvaluateWmm2025<double>(closed.lat_deg * kPi / 180.0, closed.lon_deg * kPi / 180.0,
                                                  static_cast<double>(closed.alt_msl_m), *dy);
    if (el.ok()) {
      out->valid = true;
      out->decl_rad = el->decl_rad;
      out->f_nt = el->f_nt;
      out->incl_rad = el->incl_rad;
    }
    break;
  }
  return true;
}

}  // namespace

bool TnrInsSource::Open(const std::string& path, std::string& error) {
  Impl& d = *impl_;
  d.path = path;
  std::string err;
  if (!d.reader.Open(path, err)) {
    error = path + ": not a readable tetranav recording: " + err;
    return false;
  }
  d.header = d.reader.header();
  const drivers::recording::FileHeader& h = d.header;
  if (const std::string why = CheckTnrHeader(h); !why.empty()) {
    error = path + ": " + why;
    return false;
  }
  if (!MakeCubeImu<double>(h.array_cube_side_m, &d.imu) ||
      (unit_ && !MakeCubeImu<float>(h.array_cube_side_m, &d.imu_unit))) {
    error = path + ": cannot build the array decoder for this header";
    return false;
  }
  d.unit = unit_;
  if (unit_) {  // the unit's array-rate noise from its float decoder (NavSystem does the same)
    const auto array_f =
        math::AccelArrayDecoder<float, 4>::Create(math::CubeArrayPositions<float>(h.array_cube_side_m));
    d.array_w_std_radps2 =
        app::nav::ArrayRateStd_radps2(array_f->P(), app::nav::NavParams{}.array_accel_noise_mps2);
  }
  has_gps_ = (h.sensor_set & drivers::recording::kSensorGps) != 0;
  if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
    std::fseek(f, 0, SEEK_END);
    d.file_size = static_cast<std::uint64_t>(std::ftell(f));
    std::fclose(f);
  }
  FirstFixField field;
  if (!ScanFirstFix(path, h, &field, err)) {
    error = path + ": " + err;
    return false;
  }
  if (field.valid) {
    has_decl_ = true;
    decl_rad_ = field.decl_rad;
    field_nt_ = field.f_nt;
    incl_rad_ = field.incl_rad;
  }
  if (!field.frames) {
    error = path + ": the recording holds no valid frames";
    return false;
  }
  return true;
}

bool TnrInsSource::Next(TnrEvent* e, std::string* error) {
  Impl& d = *impl_;
  while (true) {
    const bool imu_ready = !d.imu_q.empty() && (d.eof || d.imu_q.front().t_us + kLookaheadUs <= d.horizon_us);
    const bool aux_ready = !d.aux_q.empty() && (d.eof || d.aux_q.front().t_us + kLookaheadUs <= d.horizon_us);
    // An aux sample at or before the next IMU sample goes first (the text inputs' rule).
    if (aux_ready && (d.imu_q.empty() || d.aux_q.front().t_us <= d.imu_q.front().t_us)) {
      *e = d.aux_q.front();
      d.aux_q.pop_front();
      return true;
    }
    if (imu_ready && (d.aux_q.empty() || d.imu_q.front().t_us < d.aux_q.front().t_us)) {
      *e = d.imu_q.front();
      d.imu_q.pop_front();
      return true;
    }
    if (d.eof) {
      if (d.imu_q.empty() && d.aux_q.empty()) {
        stats_.damaged_frames =
            d.reader.stats().crc_errors + d.reader.stats().bad_length + d.reader.stats().truncated;
        error->clear();
        return false;
      }
      continue;
    }
    if (!d.ReadOne(&stats_)) {
      if (!d.error.empty()) {
        *error = d.error;
        return false;
      }
    }
  }
}

double TnrInsSource::progress() const {
  return impl_->file_size > 0
             ? static_cast<double>(impl_->reader.frame_offset()) / static_cast<double>(impl_->file_size)
             : 0.0;
}

}  // namespace tn::host
