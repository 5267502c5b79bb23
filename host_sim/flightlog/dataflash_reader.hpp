// ArduPilot DataFlash logs (binary .bin and text .log), read as a stream by their own format definitions.
//
// A binary log is a sequence of messages `0xA3 0x95 <type> <payload>`; the payload of each type is laid out
// by that type's FMT message (type 128: Type B, Length B = whole message with its 3-byte head, Name char[4],
// Format char[16], Columns char[64]). FMTU gives each field's unit and multiplier id, UNIT and MULT the ids'
// meanings (ArduPilot libraries/AP_Logger/LogStructure.h). A text log holds the same messages one a line,
// "NAME, v1, v2, ..." with the values as decoded (c C e E already divided by 100, L in degrees), after its
// "FMT, type, length, NAME, format, columns" lines (the way Mission Planner writes them).
//
// Memory is bounded: one 64 KiB read buffer and the 256 format definitions, whatever the file's length.
// Damage is skipped and counted in ReadReport (bytes without a message head resynchronised over, messages of
// a type without a definition, definitions that do not fit their length, a file ending inside a message); the
// first damage is named with its byte offset. No exceptions; nothing read is trusted before its length is
// checked.
#pragma once

#include <cstdint>
#include <cstdio>

#include "host_sim/flightlog/flight_log.hpp"

namespace tn::flightlog {

inline constexpr int kDfMaxFields = 16;  // Format is char[16]: one character per field

/// One type's definition: FMT, plus FMTU units and multipliers when the log has them.
struct DfFormat {
  bool defined = false;
  std::uint8_t type = 0;
  std::uint8_t length = 0;  // whole message, 3-byte head included
  char name[5] = {};
  char format[17] = {};
  int n_fields = 0;
  char columns[65] = {};                 // the Columns text, commas replaced by NULs
  const char* field[kDfMaxFields] = {};  // into columns
  int offset[kDfMaxFields] = {};         // byte offset of each field in the payload
  bool has_units = false;                // an FMTU for this type was read
  char unit_id[kDfMaxFields] = {};       // FMTU unit ids ('-' none)
  char mult_id[kDfMaxFields] = {};       // FMTU multiplier ids ('-' none)
  /// Index of the field named `col`, or -1.
  int Find(const char* col) const;
};

/// One decoded message. value[k] is the field as its format character says: integers and floats as stored,
/// c C e E divided by 100, L multiplied by 1e-7 (degrees); NaN for a text field or an array ('a'), whose
/// contents are text(k) and array(k).
struct DfMessage {
  const DfFormat* fmt = nullptr;
  std::uint64_t offset = 0;  // byte offset of the message in the file (the line's, for a text log)
  double value[kDfMaxFields] = {};
  const char* text_value[kDfMaxFields] = {};           // NUL-terminated text for n N Z fields (else "")
  const std::int16_t* array_value[kDfMaxFields] = {};  // 32 values for an 'a' field (else null)
  const char (*unit_labels)[65] =
      nullptr;                          // the log's UNIT table by id (the reader's, valid during the call)
  const double* multipliers = nullptr;  // the log's MULT table by id (0: not logged)
  /// The value of field `col`, or NaN when the type has no such field.
  double Get(const char* col) const;
  /// The value of `col` in SI-friendly units: the FMTU multiplier applied (for the fields whose format
  /// character carries no scale of its own); NaN when absent.
  double GetScaled(const char* col) const;
  /// The FMTU unit label of `col` ("deg", "Gauss", "m/s", ...), "" when the log says none.
  const char* Unit(const char* col) const;
  const char* Text(const char* col) const;
  bool Has(const char* col) const { return fmt != nullptr && fmt->Find(col) >= 0; }
};

/// Receives every decoded message (FMT, FMTU, UNIT and MULT included, after they took effect).
class DfVisitor {
 public:
  virtual ~DfVisitor() = default;
  virtual void OnDfMessage(const DfMessage& m) = 0;
};

/// Reads a DataFlash log (binary or text, told by its first bytes) from `f` to its end, handing each message
/// to `visitor`. Returns report.ok: true when at least one message was decoded. report names the format,
/// counts, and the first damage ("byte N: ...").
bool ReadDataFlashMessages(std::FILE* f, DfVisitor& visitor, ReadReport& report);

/// Reads a DataFlash log and hands its sensor, parameter and onboard-solution records to `sink` (message by
/// message: IMU/IMU2/IMU3 and IMT delta angles and velocities, GPS/GPS2 with GPA or UBX3 accuracies,
/// MAG/MAG2/ MAG3, BARO/BAR2/BAR3, ARSP/ASP2, PARM, MSG/VER text, and ATT, AHR2, EKF1-4 / NKF1-4 / XKF1-4,
/// POS, ORGN as the onboard solution). Field names of older and newer firmware both (TimeMS/TimeUS, Temp/T,
/// HDop/HDp, ...). The unit and frame conversions are those of docs/flight_logs.md. Returns report.ok.
bool ReadDataFlash(std::FILE* f, FlightLogSink& sink, ReadReport& report);

}  // namespace tn::flightlog
