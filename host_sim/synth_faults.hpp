// Faults injected into a recording (tnav faults): GPS position jump, GPS outage, IMU dropout, magnetic
// disturbance, bumps, stuck accelerometers, each over a time window. Applied frame by frame, so a tool can
// stream any recording through it.
#pragma once

#include <string>

#include "drivers/recording/format.hpp"

namespace tn::host {

struct FaultWindow {
  bool active = false;
  double start_s = 0, duration_s = 0;
  bool Contains(double t_s) const { return active && t_s >= start_s && t_s < start_s + duration_s; }
};

/// Largest --gps-jump [m]: pole to pole along a meridian (180 deg x 60 arc-minutes x 1852 m, the nautical
/// mile the shift uses). A larger jump is refused; a smaller one that would carry a fix past a pole stops at
/// the pole.
inline constexpr double kMaxGpsJump_m = 180.0 * 60.0 * 1852.0;

struct FaultPlan {
  FaultWindow gps_jump;  ///< GGA/RMC latitudes moved north by gps_jump_north_m, |value| <= kMaxGpsJump_m
  double gps_jump_north_m = 0;
  FaultWindow gps_outage;       ///< no NMEA sentences
  FaultWindow imu_dropout;      ///< no accelerometer-array, gyro or triad frames
  FaultWindow mag_disturbance;  ///< mag_disturbance_nt added to every magnetometer frame
  double mag_disturbance_nt[3] = {0, 0, 0};
  /// Bumps: inside the window, every bump_period_s a burst of bump_len_s during which each
  /// accelerometer-array value gets a deterministic zero-mean vibration of amplitude bump_amp_mps2 (a 37 Hz
  /// sine with a phase per value): it splits a still phase into many still intervals, i.e. SELF_CALIBRATE
  /// poses.
  FaultWindow bumps;
  double bump_period_s = 0, bump_len_s = 0, bump_amp_mps2 = 0;
  /// Stuck H48Cs: inside the window the raw channels (x, y, z, m/s^2 in sensor axes) of every H48C whose bit
  /// is set in h48c_stuck_mask (bit i: sensor i, 0..3) read h48c_stuck_value.
  FaultWindow h48c_stuck;
  unsigned h48c_stuck_mask = 0;
  double h48c_stuck_value_mps2 = 0;
};

/// Parses the --h48c-stuck value "SENSOR|all,T,DUR[,VALUE]" (SENSOR 0..3; VALUE in m/s^2, default 0) into
/// plan.h48c_stuck*. False for an unknown sensor or a malformed window (ParseFaultWindow's rules).
bool ParseH48cStuck(const std::string& text, FaultPlan& plan);

/// Parses "T,DUR[,V...]" with exactly `values` extra numbers into `w` (and `v`). False for malformed text,
/// NaN, a negative start or a non-positive duration.
bool ParseFaultWindow(const std::string& text, int values, FaultWindow& w, double* v);

/// Applies the plan to one frame. Returns false when the frame is to be dropped. `at_pole` (optional) is
/// incremented for a GPS sentence whose jump stopped at a pole.
bool ApplyFaults(const FaultPlan& plan, drivers::recording::Frame& f, unsigned* at_pole = nullptr);

/// Moves the latitude of a GGA or RMC sentence (no CR LF) north by `north_m` (1 arc-minute = 1852 m, the
/// nautical mile) and recomputes its checksum. A latitude that would pass a pole stays at the pole (90 deg
/// 00.00000' N or S; `*at_pole` set true); the field written is always DDMM.MMMMM with DD <= 90 and MM < 60.
/// Other sentences are returned unchanged; false for a GGA/RMC whose latitude field cannot be parsed or lies
/// beyond 90 deg, or a non-finite or larger than kMaxGpsJump_m shift (left unchanged).
bool ShiftNmeaLatitude(std::string& sentence, double north_m, bool* at_pole = nullptr);

}  // namespace tn::host
