// Flight logs the autopilots write (ArduPilot DataFlash .bin/.log, PX4 ULog .ulg), read as a stream of typed
// records. A reader decodes the file by its own format definitions and hands each sensor or onboard-solution
// record to a FlightLogSink as it goes, so memory does not grow with the file's length. Units are SI; frames
// are the vehicle's body FRD and NED (each reader's conversions are listed in docs/flight_logs.md). A value
// the log does not hold is NaN.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>

namespace tn::flightlog {

inline constexpr double kAbsent = std::numeric_limits<double>::quiet_NaN();

enum class Format { kUnknown, kDataFlashBinary, kDataFlashText, kULog };

/// One inertial sample of one IMU instance: rates and specific force sampled at t (has_rate), and/or the
/// increments over the interval ending at t (has_delta: PX4 sensor_combined, ArduPilot delta-angle messages).
struct ImuRecord {
  double t_s = 0;    // log time, s since boot
  int instance = 0;  // IMU index (ArduPilot I field, PX4 multi-instance)
  bool has_rate = false;
  double gyro_body_radps[3] = {0, 0, 0};  // angular rate, body FRD
  double accel_body_mps2[3] = {0, 0, 0};  // specific force, body FRD
  bool has_delta = false;
  double dtheta_body_rad[3] = {0, 0, 0};  // delta angle over dt_s, body FRD
  double dvel_body_mps[3] = {0, 0, 0};    // delta velocity over dt_s, body FRD
  double dt_s = kAbsent;                  // integration interval of the deltas
  double temperature_c = kAbsent;
  const char* source = "";  // message or topic it came from (static storage)
};

/// One GNSS solution as the receiver reported it, stamped with the log time at which it was logged.
struct GpsRecord {
  double t_s = 0;  // log time, s since boot
  int instance = 0;
  int fix_type = 0;  // 0-1 no fix, 2 2D, 3 3D, 4 DGPS, 5 RTK float, 6 RTK fixed (ArduPilot numbering)
  int num_sats = 0;
  double lat_deg = kAbsent;
  double lon_deg = kAbsent;
  double alt_msl_m = kAbsent;        // height above mean sea level
  double alt_ellipsoid_m = kAbsent;  // ellipsoidal height when the log has it
  double vel_ned_mps[3] = {kAbsent, kAbsent, kAbsent};
  double hacc_m = kAbsent;    // 1-sigma horizontal accuracy (GPA / eph)
  double vacc_m = kAbsent;    // 1-sigma vertical accuracy (GPA / epv)
  double sacc_mps = kAbsent;  // 1-sigma speed accuracy
  double hdop = kAbsent;
  double gps_week = kAbsent;  // GPS week and time of week when logged
  double gps_tow_s = kAbsent;
  double time_utc_us = kAbsent;  // UTC microseconds since 1970 when logged (PX4)
  double latency_s = kAbsent;    // the log's own latency field when it has one
  const char* source = "";       // message or topic it came from (static storage)
};

struct MagRecord {
  double t_s = 0;
  int instance = 0;
  double field_body_ut[3] = {0, 0, 0};  // magnetic field, body FRD, microtesla (offsets as logged)
  const char* source = "";              // message or topic it came from (static storage)
};

struct BaroRecord {
  double t_s = 0;
  int instance = 0;
  double pressure_pa = kAbsent;
  double temperature_c = kAbsent;
  double alt_m = kAbsent;   // the autopilot's barometric altitude (relative to its ground reference)
  const char* source = "";  // message or topic it came from (static storage)
};

struct AirspeedRecord {
  double t_s = 0;
  int instance = 0;
  double ias_mps = kAbsent;           // indicated (or equivalent) airspeed as logged
  double tas_mps = kAbsent;           // true airspeed when logged
  double diff_pressure_pa = kAbsent;  // pitot-static differential pressure
  double temperature_c = kAbsent;
  const char* source = "";  // message or topic it came from (static storage)
};

/// The autopilot's onboard solution (ATT/EKF1/XKF1/POS,
/// vehicle_attitude/global_position/local_position/wind).
struct OnboardRecord {
  double t_s = 0;
  int instance =
      0;  // estimator instance: ArduPilot EKF core (C field), PX4 multi-instance topic; 0 = the primary
  double roll_rad = kAbsent;
  double pitch_rad = kAbsent;
  double yaw_rad = kAbsent;  // from north, clockwise
  double lat_deg = kAbsent;
  double lon_deg = kAbsent;
  double alt_msl_m = kAbsent;
  double vel_ned_mps[3] = {kAbsent, kAbsent, kAbsent};
  double wind_ned_mps[2] = {kAbsent, kAbsent};        // north, east
  double pos_ned_m[3] = {kAbsent, kAbsent, kAbsent};  // position from the EKF origin (EKF1/XKF1 PN PE PD; the
                                                      // origin is an ORGN record, or not logged)
  const char* source = "";                            // message or topic it came from (static storage)
};

/// Sink of decoded records. Every callback has an empty default, so a consumer overrides what it needs.
class FlightLogSink {
 public:
  virtual ~FlightLogSink() = default;
  virtual void OnImu(const ImuRecord&) {}
  virtual void OnGps(const GpsRecord&) {}
  virtual void OnMag(const MagRecord&) {}
  virtual void OnBaro(const BaroRecord&) {}
  virtual void OnAirspeed(const AirspeedRecord&) {}
  virtual void OnOnboard(const OnboardRecord&) {}
  /// A parameter (ArduPilot PARM, PX4 parameter / changed parameter), at log time t_s.
  virtual void OnParam(double /*t_s*/, const std::string& /*name*/, double /*value*/) {}
  /// Free text the log carries about the vehicle (ArduPilot MSG/VER, PX4 info messages: sys_name, ver_sw,
  /// ...).
  virtual void OnInfo(const std::string& /*key*/, const std::string& /*value*/) {}
  /// Every message (DataFlash) or data record (ULog) decoded, by its type name and instance; for counts.
  virtual void OnMessage(const std::string& /*type*/, int /*instance*/, double /*t_s*/) {}
};

/// What a reader reports at the end. ok is false when nothing could be read (no format, not the file type);
/// a damaged part is skipped and counted, and the first damage is named with its byte offset.
struct ReadReport {
  bool ok = false;
  Format format = Format::kUnknown;
  std::uint64_t bytes = 0;             // bytes read
  std::uint64_t messages = 0;          // messages decoded
  std::uint64_t skipped_bytes = 0;     // bytes not part of a decodable message (resynchronised over)
  std::uint64_t unknown_messages = 0;  // messages of a type with no definition
  std::uint64_t bad_messages = 0;      // messages whose definition is damaged or whose length does not fit
  bool truncated = false;              // the file ends inside a message
  std::uint64_t dropouts = 0;          // gaps the logger itself recorded (ULog dropout messages)
  double dropout_s = 0;                // their total length
  std::uint64_t first_error_offset = 0;
  std::string first_error;  // empty when the file read cleanly
};

/// The format of a file from its first bytes (ULog magic, DataFlash 0xA3 0x95 head, "FMT," text).
Format DetectFormat(const unsigned char* head, std::size_t n);

/// The name of a format for messages ("DataFlash binary", "DataFlash text", "ULog", "unknown").
const char* FormatName(Format f);

/// Reads the flight log at `path` (a regular file, opened with tn::host::OpenRegularInput) by its content
/// (DetectFormat) and hands its records to `sink`. Returns report.ok; on failure report.first_error says why
/// ("cannot open 'x': ...", "'x' is not a flight log (...)", "byte N: ...").
bool ReadFlightLog(const std::string& path, FlightLogSink& sink, ReadReport& report);

}  // namespace tn::flightlog
