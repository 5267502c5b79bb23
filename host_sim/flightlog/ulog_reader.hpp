// PX4 ULog (.ulg) reader: decodes a log by its own definitions and streams the sensor and onboard-solution
// records to a FlightLogSink (host_sim/flightlog/flight_log.hpp). The format is PX4's "ULog File Format"
// (docs.px4.io, dev_log/ulog_file_format); which topic and field feed which record, and the unit and frame
// conversions, are in docs/flight_logs.md "PX4 ULog".
//
// Memory is bounded whatever the file's length: one read buffer, the definitions and subscriptions in bounded
// tables (kMaxFormats, kMaxDefinitionBytes, kMaxSubscriptions, kMaxFieldsPerTopic), one pending multi-part
// info value of at most kMaxInfoBytes; data messages are decoded one at a time and never kept.
#pragma once

#include <cstddef>
#include <cstdio>

#include "host_sim/flightlog/flight_log.hpp"

namespace tn::flightlog {

inline constexpr std::size_t kULogHeaderBytes = 16;           // magic (7), version (1), start timestamp (8)
inline constexpr std::size_t kMaxFormats = 4096;              // F definitions kept
inline constexpr std::size_t kMaxSubscriptions = 4096;        // A subscriptions alive at once
inline constexpr std::size_t kMaxDefinitionBytes = 8u << 20;  // text of all F definitions kept together
inline constexpr std::size_t kMaxFieldsPerTopic = 8192;  // leaf fields of one topic after nesting is resolved
inline constexpr int kMaxNestingDepth = 16;              // nested type levels in one topic
inline constexpr std::size_t kMaxInfoBytes = 1u << 20;   // a multi-part (M) info value is cut beyond this

/// Reads a ULog file from `in` (a stream: read front to back, never seeked) and hands every record to `sink`:
///   - every data message decoded: OnMessage(topic, multi_id, timestamp_s);
///   - sensor topics: OnImu, OnGps, OnMag, OnBaro, OnAirspeed (instance = the topic's multi_id); the onboard
///     solution (vehicle_attitude, vehicle_global_position, vehicle_local_position, wind/wind_estimate,
///     estimator_status): OnOnboard with its source topic;
///   - info messages (I, and M values joined over their continuations): OnInfo(key, value as text); logged
///     strings (L, C): OnInfo("log", text); parameters (P, the initial set and every later change): OnParam
///     at the time of the last data message before it (the log's start time for the initial set). Default
///     parameters (Q) are not the vehicle's settings and are not passed on.
/// Appended data (the flag-bits message's appended offsets) is read where it starts; the bytes between the
/// end of the last whole message and an appended offset are skipped, as the format requires. Dropouts are
/// counted in report.dropouts and report.dropout_s.
///
/// Damage is skipped, counted and the first one named with its byte offset (report.first_error_offset and, in
/// words, report.first_error): a truncated file (report.truncated), a definition that does not parse or names
/// a type that is not defined (report.bad_messages; its data messages are then counted bad too), a data
/// message for a msg_id without subscription (report.unknown_messages), a data message shorter than its
/// definition less the trailing padding or longer than the definition (report.bad_messages), an unknown
/// message type (report.unknown_messages, skipped by its length) or a damaged message header
/// (report.skipped_bytes: the reader steps one byte on until a plausible header follows). Whatever can be
/// read is read.
///
/// Returns report.ok: false when the input is not a ULog file (shorter than the header, wrong magic), has an
/// incompatible flag this reader does not know (the format requires refusing it), or cannot be read (I/O
/// error); true otherwise, even when damage was skipped.
[[nodiscard]] bool ReadULog(std::FILE* in, FlightLogSink& sink, ReadReport& report);

}  // namespace tn::flightlog
