// A flight log summarised (`tnav log info`) and imported into the text set `tnav ins` reads (`tnav log
// import`, `tnav ins --log`): imu.txt gnss.txt mag.txt baro.txt airspeed.txt reference.nav meta.json, in the
// formats of docs/flight_logs.md. Both stream the log (the import reads it twice: once to choose instances
// and fit the onboard solution's origin, once to write); memory does not grow with the log's length.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "host_sim/flightlog/flight_log.hpp"

namespace tn::flightlog {

/// Count and time span of one record stream (one sensor instance, one message type).
struct StreamStats {
  std::uint64_t n = 0;
  double t0_s = kAbsent;
  double t1_s = kAbsent;
  void Add(double t_s);
  /// Mean rate over the span (Hz); 0 with fewer than two records.
  double Rate_hz() const;
};

/// What `tnav log info` shows, and what the import chooses from.
struct FlightSummary {
  ReadReport report;
  std::string firmware;            // "APM:Copter V3.3-dev (ae3192b8)", VER's FWS, PX4's ver_sw
  std::string vehicle;             // Copter, Plane, Rover, Sub, ... (from the firmware string)
  std::string frame;               // "QUAD" from "Frame: QUAD"
  std::vector<std::string> texts;  // the first kMaxTexts MSG texts
  static constexpr std::size_t kMaxTexts = 16;
  StreamStats all;                                                      // every message with a time
  std::map<int, StreamStats> imu, imu_delta, gps, mag, baro, airspeed;  // by instance
  std::map<std::string, StreamStats> onboard;                           // by source message (core 0)
  StreamStats gps_fix;                                  // fixes with status >= 3 (any instance)
  double gps_week = kAbsent;                            // of the first fix with a week
  std::map<std::string, double> params;                 // last value of each parameter
  std::map<std::string, std::uint64_t> message_counts;  // "IMU", "IMU[1]" for instance 1, ...
  bool have_origin = false;  // EKF origin (ORGN logged, or fitted to the GNSS fixes)
  bool origin_logged = false;
  double origin_lat_deg = kAbsent, origin_lon_deg = kAbsent, origin_alt_m = kAbsent;
  std::uint64_t origin_pairs = 0;  // GNSS fixes the fitted origin averages
};

/// Reads the whole log once into *s. Returns s->report.ok (false: s->report.first_error says why).
bool SummariseFlightLog(const std::string& path, FlightSummary* s);

struct ImportOptions {
  int imu = -1;  // IMU instance; -1: the lowest one logged
  int mag = -1;
  int baro = -1;
};

/// Rows of one source the import left out as physically impossible (a NaN, a negative airspeed or pressure,
/// a latitude beyond the pole, a rate or field no sensor can measure: the rules of flight_import.cpp, the
/// same for every log format); the rest of the log is used.
struct SkippedRows {
  std::uint64_t n = 0;
  double first_t_s = kAbsent;  // log time of the first one
  std::string first_reason;    // "IAS -0.38 m/s < 0"
  void Add(double t_s, const std::string& why);
};

struct ImportResult {
  FlightSummary summary;
  int imu = -1, mag = -1, baro = -1, gps = -1;  // instances written (-1: none in the log)
  bool imu_from_deltas = false;                 // imu.txt from IMT delta angles/velocities
  std::string reference_source;                 // EKF1, NKF1, XKF1 or ATT
  std::uint64_t imu_rows = 0, gnss_rows = 0, mag_rows = 0, baro_rows = 0, airspeed_rows = 0,
                reference_rows = 0;
  std::uint64_t dropped_rows = 0;              // records whose time did not increase
  std::map<std::string, SkippedRows> skipped;  // by text file stem: "imu", "gnss", "mag", "baro", "airspeed"
};

/// "skipped N physically impossible rows: airspeed 3 (first at t = 1.234 s: IAS -0.38 m/s < 0), baro 1 (...)"
/// for the tools' stderr summary; "" when none was skipped.
std::string SkippedRowsSummary(const ImportResult& r);

/// The names of the files the import writes into `outdir`.
std::vector<std::string> ImportOutputs(const std::string& outdir);

/// Reads the log at `path` once and chooses what an import takes from it (IMU, magnetometer, barometer and
/// GPS instances, the onboard solution's source) into *result (summary included). False with *err: unreadable
/// log, no IMU records, an instance option the log does not have (the message lists the instances logged).
bool ChooseImportSources(const std::string& path, const ImportOptions& opts, ImportResult* result,
                         std::string* err);
/// Imports the log at `path` into `outdir` (created when missing). False with *err ("no IMU records in 'x'",
/// "--imu 2: the log has IMU instances 0 1", a read or write error) and nothing replaced in `outdir`
/// when it fails before writing; every file is written through tn::host::OutputFile.
bool ImportFlightLog(const std::string& path, const std::string& outdir, const ImportOptions& opts,
                     ImportResult* result, std::string* err);

}  // namespace tn::flightlog
