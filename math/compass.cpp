// Inclinometer, tilt-compensated compass and interference flags (see compass.hpp).
#include "math/compass.hpp"

#include <cmath>

#include "math/numeric.hpp"
#include "math/units.hpp"

namespace tn::math {
namespace {

template <typename T>
T Wrap2Pi(T a) {
  const T two_pi = T(2 * kPi);
  a = std::fmod(a, two_pi);
  if (a < T(0)) a += two_pi;
  if (a >= two_pi) a -= two_pi;  // fmod of a tiny negative number plus 2 pi can round to 2 pi
  return a;
}

}  // namespace

template <typename T>
RollPitch<T> RollPitchFromGravity(const Eigen::Matrix<T, 3, 1>& f) {
  // f = C_body_from_ned (0, 0, -g) = g (sin(pitch), -sin(roll) cos(pitch), -cos(roll) cos(pitch)).
  RollPitch<T> rp;
  rp.roll_rad = std::atan2(-f.y(), -f.z());
  rp.pitch_rad = std::atan2(f.x(), std::sqrt(f.y() * f.y() + f.z() * f.z()));
  return rp;
}

template <typename T>
RollPitch<T> RollPitchFromQuaternion(const Eigen::Quaternion<T>& q_ned_from_body) {
  const Eigen::Matrix<T, 3, 3> c = q_ned_from_body.normalized().toRotationMatrix();  // C_ned_from_body
  RollPitch<T> rp;
  // Third row of C_ned_from_body = (-sin(pitch), sin(roll) cos(pitch), cos(roll) cos(pitch)).
  T s = -c(2, 0);
  if (s > T(1)) s = T(1);
  if (s < T(-1)) s = T(-1);
  rp.pitch_rad = std::asin(s);
  rp.roll_rad = std::atan2(c(2, 1), c(2, 2));
  return rp;
}

template <typename T>
Eigen::Matrix<T, 3, 1> LevelMagneticField(const Eigen::Matrix<T, 3, 1>& m, T roll_rad, T pitch_rad) {
  const T cr = std::cos(roll_rad), sr = std::sin(roll_rad);
  const T cp = std::cos(pitch_rad), sp = std::sin(pitch_rad);
  const T y_r = cr * m.y() - sr * m.z();  // Rx(roll) m
  const T z_r = sr * m.y() + cr * m.z();
  return Eigen::Matrix<T, 3, 1>(cp * m.x() + sp * z_r, y_r, -sp * m.x() + cp * z_r);  // Ry(pitch) ...
}

template <typename T>
T TiltCompensatedHeading(const Eigen::Matrix<T, 3, 1>& mag_body_nt, T roll_rad, T pitch_rad) {
  // The levelled field is Rz(heading)^T (H, 0, Z) = (H cos(heading), -H sin(heading), Z).
  const Eigen::Matrix<T, 3, 1> l = LevelMagneticField(mag_body_nt, roll_rad, pitch_rad);
  return Wrap2Pi(std::atan2(-l.y(), l.x()));
}

template <typename T>
Result<CompassOutput<T>, CompassError> ComputeCompass(const CompassInput<T>& in,
                                                      const CompassReference<T>& ref,
                                                      const CompassParams<T>& params) {
  const auto& qc = in.q_ned_from_body.coeffs();
  if (!AllFinite(in.specific_force_body_mps2) || !AllFinite(in.mag_body_nt) || !std::isfinite(ref.decl_rad) ||
      !std::isfinite(ref.incl_rad) || !std::isfinite(ref.f_nt) || !std::isfinite(ref.h_nt) ||
      (in.ins_attitude_valid &&
       !(std::isfinite(qc.x()) && std::isfinite(qc.y()) && std::isfinite(qc.z()) && std::isfinite(qc.w())))) {
    return CompassError::kNonFiniteInput;
  }
  if (!(ref.f_nt > T(0))) return CompassError::kInvalidReference;
  const T m_norm = in.mag_body_nt.norm();
  if (!(m_norm > T(1e-6) * ref.f_nt)) return CompassError::kNoMagneticField;
  const bool ins_ok = in.ins_attitude_valid && in.q_ned_from_body.norm() > T(0.5);
  const T f_norm = in.specific_force_body_mps2.norm();
  if (!(f_norm > T(1e-3) * params.gravity_mps2) && !ins_ok) return CompassError::kNoGravity;

  CompassOutput<T> out;
  const bool accelerated = in.moving || std::fabs(f_norm - params.gravity_mps2) > params.accel_tolerance_mps2;
  RollPitch<T> rp;
  if (accelerated && ins_ok) {
    rp = RollPitchFromQuaternion(in.q_ned_from_body);
    out.source = AttitudeSource::kIns;
  } else {
    rp = RollPitchFromGravity(in.specific_force_body_mps2);
    out.source = accelerated ? AttitudeSource::kGravityWhileAccelerated : AttitudeSource::kGravity;
    if (accelerated) out.flags |= compass_flag::kAttitudeUnreliable;
  }
  out.roll_rad = rp.roll_rad;
  out.pitch_rad = rp.pitch_rad;

  const Eigen::Matrix<T, 3, 1> l = LevelMagneticField(in.mag_body_nt, rp.roll_rad, rp.pitch_rad);
  const T h_meas = std::sqrt(l.x() * l.x() + l.y() * l.y());
  out.measured_field_nt = m_norm;
  out.measured_dip_rad = std::atan2(l.z(), h_meas);
  if (h_meas > T(1e-6) * m_norm) {
    out.magnetic_heading_rad = Wrap2Pi(std::atan2(-l.y(), l.x()));
  } else {
    out.flags |= compass_flag::kNoHorizontalField;
  }
  out.true_heading_rad = Wrap2Pi(out.magnetic_heading_rad + ref.decl_rad);

  if (std::fabs(m_norm - ref.f_nt) > params.field_tolerance_fraction * ref.f_nt) {
    out.flags |= compass_flag::kFieldStrengthMismatch;
  }
  if (std::fabs(out.measured_dip_rad - ref.incl_rad) > params.dip_tolerance_rad) {
    out.flags |= compass_flag::kDipMismatch;
  }
  if (std::fabs(rp.pitch_rad) > params.max_abs_pitch_rad) out.flags |= compass_flag::kTiltTooLarge;
  if (ref.h_nt < params.min_horizontal_nt) out.flags |= compass_flag::kWeakHorizontalField;
  out.heading_reliable = out.flags == 0;
  return out;
}

#define TN_COMPASS_INSTANTIATE(T)                                                             \
  template RollPitch<T> RollPitchFromGravity<T>(const Eigen::Matrix<T, 3, 1>&);               \
  template RollPitch<T> RollPitchFromQuaternion<T>(const Eigen::Quaternion<T>&);              \
  template Eigen::Matrix<T, 3, 1> LevelMagneticField<T>(const Eigen::Matrix<T, 3, 1>&, T, T); \
  template T TiltCompensatedHeading<T>(const Eigen::Matrix<T, 3, 1>&, T, T);                  \
  template Result<CompassOutput<T>, CompassError> ComputeCompass<T>(                          \
      const CompassInput<T>&, const CompassReference<T>&, const CompassParams<T>&);
TN_COMPASS_INSTANTIATE(float)
TN_COMPASS_INSTANTIATE(double)
#undef TN_COMPASS_INSTANTIATE

}  // namespace tn::math
