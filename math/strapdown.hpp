// Strapdown inertial mechanization on the rotating WGS84 Earth, local-level NED navigation frame.
//
// State: attitude q_ned_from_body, NED velocity, geodetic latitude/longitude/height. Each update takes one
// IMU interval as increments (delta-theta, delta-v), as rates, or as omega + alpha from the gyro-free array,
// and applies (Savage, "Strapdown Analytics" ch. 7; Titterton & Weston ch. 3):
//   attitude : two-sample coning correction  phi = dtheta + (1/12) dtheta_prev x dtheta, and the NED frame
//              rotation zeta = (omega_ie + omega_en) dt, composed in the body frame as
//              q+ = q (exp(-C^T zeta) exp(phi)) so that the tiny Earth-rate terms cancel before they meet the
//              O(1) quaternion (this matters in float);
//   velocity : rotation terms 1/2 dtheta x dv + 1/6 dtheta x (dtheta x dv), sculling
//              (1/12)(dtheta_prev x dv + dv_prev x dtheta), the
//              half-interval frame rotation, normal gravity (math/gravity.hpp, J2..J8 with height) and the
//              Coriolis / transport terms with an extrapolated mid-interval velocity;
//   position : trapezoidal integration of latitude, longitude, height with the meridian and prime-vertical
//              radii; latitude and longitude are kept as compensated (Kahan) sums so float keeps sub-mm
//              resolution of the accumulated position.
// Why NED rather than ECEF: the outputs (NED velocity, roll/pitch/yaw, lat/lon/h) and the aiding sensors
// (GPS NED velocity, baro height, magnetometer heading) live in the local-level frame, the state has O(1)
// numbers suited to float, and gravity/Earth-rate are functions of latitude only. The cost is the polar
// singularity of the transport rate: updates beyond |lat| = kMaxLatitude_rad are refused.
// Templated on the scalar: double on host, float on target (instantiated for both in strapdown.cpp).
#pragma once

#include <cstdint>

#include "math/geodesy.hpp"
#include "math/gravity.hpp"
#include "math/rotation.hpp"
#include "math/units.hpp"

namespace tn::math {

enum class [[nodiscard]] StrapdownStatus : uint8_t{
    kOk,
    kNotInitialized,  // Update before Init
    kNonFinite,       // NaN or infinite input
    kBadTimeStep,     // dt_s outside (0, kMaxTimeStep_s]
    kOutOfRange,      // latitude beyond kMaxLatitude_rad or height outside [-1e4 m, 1e6 m], or |q| not ~1
};

inline constexpr double kMaxLatitude_rad = 89.9 * kPi / 180.0;
inline constexpr double kMaxTimeStep_s = 1.0;
inline constexpr double kMinNavHeight_m = -1.0e4;
inline constexpr double kMaxNavHeight_m = 1.0e6;

struct StrapdownParams {
  bool coning_correction = true;    // two-sample coning term in the attitude update
  bool sculling_correction = true;  // rotation compensation and two-sample sculling in the velocity update
};

/// Navigation solution, everything derived from the state at one instant.
template <typename T>
struct NavOutput {
  T lat_rad{};          // geodetic latitude
  T lon_rad{};          // longitude, (-pi, pi]
  T alt_m{};            // height above the WGS84 ellipsoid
  Vec3<T> pos_ecef_m;   // ECEF position (float: quantized to ~0.5 m by the format)
  Vec3<T> vel_ned_mps;  // velocity relative to the Earth in NED
  Quat<T> q_ned_from_body;
  Euler<T> euler;  // roll, pitch, yaw (rad) of q_ned_from_body
};

template <typename T>
class Strapdown {
 public:
  explicit Strapdown(const StrapdownParams& params = StrapdownParams{}) : params_(params) {}

  /// Sets the state. Errors: kNonFinite, kOutOfRange (latitude, height or a non-unit quaternion, |q| off 1 by
  /// more than 1e-3). On error nothing changes.
  StrapdownStatus Init(const Geodetic<T>& pos, const Vec3<T>& vel_ned_mps, const Quat<T>& q_ned_from_body);

  /// One IMU interval of length dt_s: integrated angular rate dtheta_body_rad (rad) and integrated specific
  /// force dv_body_mps (m/s), both in the body frame (what an integrating IMU outputs). Errors:
  /// kNotInitialized, kNonFinite, kBadTimeStep, kOutOfRange (the step would cross kMaxLatitude_rad or the
  /// height limits); on error the state is unchanged and fault_count() increments.
  StrapdownStatus UpdateIncrements(const Vec3<T>& dtheta_body_rad, const Vec3<T>& dv_body_mps, T dt_s);

  /// Rates sampled at the end of each interval: angular rate omega_body_radps and specific force
  /// accel_body_mps2 (FRD). Integrated by the trapezoid rule with the previous sample (rectangle on the
  /// first).
  StrapdownStatus UpdateRates(const Vec3<T>& omega_body_radps, const Vec3<T>& accel_body_mps2, T dt_s);

  /// Gyro-free accelerometer array: angular rate omega and angular acceleration alpha measured directly at
  /// the end of the interval, plus the specific force at the reference point. alpha supplies the higher-order
  /// attitude terms: with the previous sample, dtheta is the cubic Hermite integral
  /// h/2 (w0 + w1) + h^2/12 (a0 - a1) and the coning term is (h^3/12) omega_mid x alpha_mid (exact for a
  /// linear rate, where it equals the Bortz integral 1/2 int theta x omega); on the first sample dtheta =
  /// omega h - alpha h^2 / 2 and the term is (h^3/12) omega x alpha. dv is the trapezoid of accel.
  StrapdownStatus UpdateOmegaAlpha(const Vec3<T>& omega_body_radps, const Vec3<T>& alpha_body_radps2,
                                   const Vec3<T>& accel_body_mps2, T dt_s);

  NavOutput<T> Output() const;

  /// Applies an estimator's correction to the state without touching the coning/sculling history (an
  /// error-state filter corrects the mechanization in place instead of re-initialising it): position by
  /// dpos_ned_m (north, east, down metres, converted with the local radii into the compensated
  /// latitude/longitude sums), velocity by dvel_ned_mps, attitude by the small NED rotation dtheta_ned_rad
  /// (q <- exp(dtheta) q). Errors: kNotInitialized, kNonFinite, kOutOfRange (as Init); on error nothing
  /// changes.
  StrapdownStatus ApplyCorrection(const Vec3<T>& dpos_ned_m, const Vec3<T>& dvel_ned_mps,
                                  const Vec3<T>& dtheta_ned_rad);

  /// Latitude and longitude with the compensated low parts kept (double: a float sum quantises to ~0.5 m).
  double lat_rad_precise() const { return static_cast<double>(lat_hi_) - static_cast<double>(lat_lo_); }
  double lon_rad_precise() const { return static_cast<double>(lon_hi_) - static_cast<double>(lon_lo_); }

  bool initialized() const { return initialized_; }
  // Kahan's compensation term holds the negative of the lost low part: the sum is hi - lo.
  T lat_rad() const { return lat_hi_ - lat_lo_; }
  T lon_rad() const { return lon_hi_ - lon_lo_; }
  T alt_m() const { return h_m_; }
  const Vec3<T>& vel_ned_mps() const { return vel_ned_mps_; }
  const Quat<T>& q_ned_from_body() const { return q_ned_from_body_; }
  uint32_t fault_count() const { return fault_count_; }

 private:
  StrapdownStatus Step(const Vec3<T>& dtheta, const Vec3<T>& dv, T dt, const Vec3<T>* coning_override);
  // Keeps an accepted rate sample for the next interval's quadrature; `alpha_body_radps2` non-null: it came
  // from UpdateOmegaAlpha(), else from UpdateRates().
  void KeepRates(const Vec3<T>& omega_body_radps, const Vec3<T>& accel_body_mps2,
                 const Vec3<T>* alpha_body_radps2);
  StrapdownStatus Fault(StrapdownStatus s) {
    ++fault_count_;
    return s;
  }

  StrapdownParams params_;
  bool initialized_ = false;
  bool have_prev_ = false;       // previous increments valid (for coning/sculling)
  bool have_prev_rate_ = false;  // previous rate sample valid (UpdateRates)
  bool have_prev_oa_ = false;    // previous omega/alpha sample valid (UpdateOmegaAlpha)
  T lat_hi_{}, lat_lo_{};        // compensated sum: value = hi - lo (Kahan)
  T lon_hi_{}, lon_lo_{};
  T h_m_{};
  Vec3<T> vel_ned_mps_ = Vec3<T>::Zero();
  Vec3<T> dvel_prev_ned_mps_ = Vec3<T>::Zero();  // velocity change of the last step (mid-point extrapolation)
  Quat<T> q_ned_from_body_ = Quat<T>::Identity();
  Vec3<T> dtheta_prev_ = Vec3<T>::Zero();
  Vec3<T> dv_prev_ = Vec3<T>::Zero();
  Vec3<T> omega_prev_ = Vec3<T>::Zero();
  Vec3<T> accel_prev_ = Vec3<T>::Zero();
  Vec3<T> alpha_prev_ = Vec3<T>::Zero();
  uint32_t fault_count_ = 0;
};

extern template class Strapdown<float>;
extern template class Strapdown<double>;

}  // namespace tn::math
