// Inclinometer and tilt-compensated magnetic compass with interference detection.
//
// Frames (docs/conventions.md): body FRD, earth NED, attitude q_ned_from_body, Euler 3-2-1 (yaw, pitch,
// roll). Accelerometers measure specific force f = a - g, so a unit at rest and level reads (0, 0, -g).
//
// Roll and pitch come from the gravity vector when the unit is unaccelerated (|f| close to g and the caller
// does not report motion), from the INS attitude when it is moving. The magnetometer vector is then levelled
// with roll and pitch: m_level = Ry(pitch) Rx(roll) m_body, and magnetic heading = atan2(-m_level.y,
// m_level.x). True heading = magnetic heading + declination D of the magnetic model at the current position.
//
// Interference: the measured |m| and dip atan2(m_level.z, |m_level.xy|) are compared with the model's F and
// I; a named flag is raised when they differ by more than CompassParams thresholds, and the heading is marked
// unreliable.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

#include "math/magnetic_model.hpp"
#include "math/result.hpp"
#include "math/units.hpp"

namespace tn::math {

enum class AttitudeSource : uint8_t {
  kGravity,                  ///< unaccelerated: roll/pitch from the accelerometer (inclinometer)
  kIns,                      ///< moving or accelerated: roll/pitch from the INS attitude
  kGravityWhileAccelerated,  ///< accelerated but no valid INS attitude: gravity used anyway, unreliable
};

/// Bits in CompassOutput::flags. Any of them makes heading_reliable false.
namespace compass_flag {
/// | |m| - F | > field_tolerance_fraction * F: a magnetic disturbance (iron, currents, bad calibration).
inline constexpr uint32_t kFieldStrengthMismatch = 1u << 0;
/// |dip - I| > dip_tolerance_rad: the field is tilted away from the Earth's (or roll/pitch are wrong).
inline constexpr uint32_t kDipMismatch = 1u << 1;
/// |pitch| > max_abs_pitch_rad: too close to gimbal lock for a heading.
inline constexpr uint32_t kTiltTooLarge = 1u << 2;
/// Accelerated without a valid INS attitude: roll/pitch from a gravity vector that includes acceleration.
inline constexpr uint32_t kAttitudeUnreliable = 1u << 3;
/// The model's horizontal intensity H is below min_horizontal_nt (WMM blackout zone near the dip poles).
inline constexpr uint32_t kWeakHorizontalField = 1u << 4;
/// Horizontal part of the measured field is (almost) zero: heading undefined.
inline constexpr uint32_t kNoHorizontalField = 1u << 5;
}  // namespace compass_flag

/// Tunables. Defaults: accelerometer magnitude within 0.3 m/s^2 of g counts as unaccelerated (about 1.7 deg
/// of tilt error at most); 10 % field strength and 5 deg dip: larger than the WMM's own global error (about
/// 150 nT in F, 0.2 deg in I, WMM2025 report section 4) plus a calibrated HMC5883L's residual, smaller than a
/// steel object a few tens of centimetres away.
template <typename T>
struct CompassParams {
  T gravity_mps2 = T(kStandardGravity_mps2);  /// magnitude of g used for the unaccelerated test (m/s^2)
  T accel_tolerance_mps2 = T(0.3);            ///< ||f| - g| below this: unaccelerated (m/s^2)
  T field_tolerance_fraction = T(0.10);       ///< allowed | |m| - F | / F
  T dip_tolerance_rad = T(0.0872664626);      ///< allowed |dip - I| (rad), 5 deg
  T max_abs_pitch_rad = T(1.4835298642);      ///< heading computed up to this |pitch| (rad), 85 deg
  T min_horizontal_nt = T(2000);              ///< model H below this: unreliable (nT), WMM blackout zone
};

/// The model field at the current position and date.
template <typename T>
struct CompassReference {
  T decl_rad{};  ///< declination D (rad), positive east
  T incl_rad{};  ///< inclination I (rad), positive down
  T f_nt{};      ///< total intensity F (nT)
  T h_nt{};      ///< horizontal intensity H (nT)
};
template <typename T>
CompassReference<T> CompassReferenceFromModel(const MagneticElements<T>& e) {
  return {e.decl_rad, e.incl_rad, e.f_nt, e.h_nt};
}

template <typename T>
struct CompassInput {
  Eigen::Matrix<T, 3, 1> specific_force_body_mps2 = Eigen::Matrix<T, 3, 1>::Zero();  ///< accelerometer, FRD
  Eigen::Matrix<T, 3, 1> mag_body_nt = Eigen::Matrix<T, 3, 1>::Zero();  ///< calibrated magnetometer, FRD (nT)
  bool moving = false;              ///< the navigator reports motion (GPS speed, turn rate): prefer the INS
  bool ins_attitude_valid = false;  ///< q_ned_from_body is a valid INS attitude
  Eigen::Quaternion<T> q_ned_from_body = Eigen::Quaternion<T>::Identity();  ///< INS attitude
};

template <typename T>
struct CompassOutput {
  T roll_rad{};   ///< roll used for tilt compensation (rad), (-pi, pi]
  T pitch_rad{};  ///< pitch used (rad), [-pi/2, pi/2]
  AttitudeSource source{AttitudeSource::kGravity};
  T magnetic_heading_rad{};      ///< heading of the body x axis from magnetic north (rad), [0, 2 pi)
  T true_heading_rad{};          ///< magnetic heading + D (rad), [0, 2 pi)
  T measured_field_nt{};         ///< |m| (nT)
  T measured_dip_rad{};          ///< dip of the measured field after levelling (rad), positive down
  uint32_t flags{0};             ///< compass_flag bits
  bool heading_reliable{false};  ///< no flag set
};

enum class CompassError : uint8_t {
  kNonFiniteInput,    ///< NaN/Inf in any input vector, quaternion or reference
  kNoGravity,         ///< |f| ~ 0 (free fall) and no INS attitude: no roll/pitch reference
  kNoMagneticField,   ///< |m| ~ 0: magnetometer reads nothing
  kInvalidReference,  ///< reference F <= 0
};

template <typename T>
struct RollPitch {
  T roll_rad{};   ///< (-pi, pi]
  T pitch_rad{};  ///< [-pi/2, pi/2]
};

/// Inclinometer: roll = atan2(-f_y, -f_z), pitch = atan2(f_x, sqrt(f_y^2 + f_z^2)) from the specific force of
/// an unaccelerated unit (FRD). Valid upside down too; roll is undefined at pitch = +-90 deg.
template <typename T>
RollPitch<T> RollPitchFromGravity(const Eigen::Matrix<T, 3, 1>& specific_force_body_mps2);

/// Roll and pitch (3-2-1 Euler) of an attitude quaternion q_ned_from_body.
template <typename T>
RollPitch<T> RollPitchFromQuaternion(const Eigen::Quaternion<T>& q_ned_from_body);

/// Magnetometer vector levelled by roll and pitch: Ry(pitch) Rx(roll) m_body, i.e. the field in the frame
/// that has the body heading but no tilt (x horizontal along the nose, z down).
template <typename T>
Eigen::Matrix<T, 3, 1> LevelMagneticField(const Eigen::Matrix<T, 3, 1>& mag_body_nt, T roll_rad, T pitch_rad);

/// Tilt-compensated magnetic heading (rad, [0, 2 pi)) of the body x axis.
template <typename T>
T TiltCompensatedHeading(const Eigen::Matrix<T, 3, 1>& mag_body_nt, T roll_rad, T pitch_rad);

/// The whole compass: attitude source selection, tilt compensation, true heading, interference flags.
template <typename T>
[[nodiscard]] Result<CompassOutput<T>, CompassError> ComputeCompass(const CompassInput<T>& in,
                                                                    const CompassReference<T>& ref,
                                                                    const CompassParams<T>& params = {});

}  // namespace tn::math
