#include "host_sim/flightlog/ulog_reader.hpp"

#include <cctype>
#include <cinttypes>
#include <cmath>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "drivers/common/little_endian.hpp"
#include "math/rotation.hpp"

namespace tn::flightlog {
namespace {

namespace le = tn::drivers;

constexpr unsigned char kMagic[7] = {0x55, 0x4c, 0x6f, 0x67, 0x01, 0x12, 0x35};  // "ULog" 01 12 35
constexpr unsigned char kSyncMagic[8] = {0x2F, 0x73, 0x13, 0x20, 0x25, 0x0C, 0xBB, 0x12};
constexpr std::size_t kMsgHeaderBytes = 3;             // uint16 msg_size, uint8 msg_type
constexpr std::size_t kFlagBitsBytes = 8 + 8 + 3 * 8;  // compat[8], incompat[8], appended_offsets[3]
constexpr std::uint8_t kIncompatDataAppended = 0x01;   // incompat_flags[0] bit 0
// A message of an unknown type is skipped by its length only when that length is plausible (the format lets
// new message types appear; a zero length or type 0 is damage).
constexpr std::uint16_t kMaxUnknownMsgBytes = 10000;
// PX4's "no sample" marker of sensor_combined's relative timestamps (RELATIVE_TIMESTAMP_INVALID).
constexpr std::int64_t kRelativeTimestampInvalid = 2147483647;
constexpr double kSecondsPerMicro = 1e-6;
constexpr double kUtPerGauss = 100.0;  // 1 G = 1e-4 T = 100 uT
constexpr double kDegPerE7 = 1e-7;     // lat/lon as int32 1e-7 deg
constexpr double kMPerMm = 1e-3;
// EKF2's 24-state vector: quaternion (0-3), velocity (4-6), position (7-9), delta-angle bias (10-12),
// delta-velocity bias (13-15), earth field (16-18), body field (19-21), wind north/east (22-23).
constexpr int kEkf2WindNorthState = 22;
constexpr std::size_t kReadChunk = 1u << 16;

enum class Kind : std::uint8_t {
  kI8,
  kU8,
  kI16,
  kU16,
  kI32,
  kU32,
  kI64,
  kU64,
  kF32,
  kF64,
  kBool,
  kChar,
  kNested
};

struct BasicType {
  const char* name;
  Kind kind;
  std::uint8_t size;
};
constexpr BasicType kBasicTypes[] = {
    {"int8_t", Kind::kI8, 1},    {"uint8_t", Kind::kU8, 1},   {"int16_t", Kind::kI16, 2},
    {"uint16_t", Kind::kU16, 2}, {"int32_t", Kind::kI32, 4},  {"uint32_t", Kind::kU32, 4},
    {"int64_t", Kind::kI64, 8},  {"uint64_t", Kind::kU64, 8}, {"float", Kind::kF32, 4},
    {"double", Kind::kF64, 8},   {"bool", Kind::kBool, 1},    {"char", Kind::kChar, 1},
};

const BasicType* FindBasic(const std::string& name) {
  for (const auto& b : kBasicTypes) {
    if (name == b.name) return &b;
  }
  return nullptr;
}

bool IsFloatKind(Kind k) { return k == Kind::kF32 || k == Kind::kF64; }

// One field of an F definition, as written: "type[count] name".
struct FieldDef {
  std::string type;  // basic type or the name of a nested definition
  std::uint32_t count = 1;
  bool is_array = false;
  std::string name;
};

struct FormatDef {
  std::vector<FieldDef> fields;
};

// One leaf field of a topic after nesting is resolved: its byte offset in the data message (after msg_id).
struct Leaf {
  std::string name;  // nested names joined with '.', nested array elements as name[i]
  Kind kind = Kind::kU8;
  std::uint8_t size = 1;
  std::uint32_t count = 1;
  std::uint32_t offset = 0;
};

struct FieldRef {
  bool present = false;
  Kind kind = Kind::kU8;
  std::uint32_t count = 0;
  std::uint32_t offset = 0;
  std::uint8_t size = 0;
};

// The topics mapped to records, and the one that stands in for another when that is absent from the log.
enum class Topic : std::uint8_t {
  kOther,
  kSensorCombined,
  kSensorAccel,
  kSensorGyro,
  kVehicleGpsPosition,
  kSensorGps,
  kVehicleMagnetometer,
  kSensorMag,
  kVehicleAirData,
  kAirspeed,
  kDifferentialPressure,
  kVehicleAttitude,
  kVehicleGlobalPosition,
  kVehicleLocalPosition,
  kWind,
  kEstimatorStatus,
  kCount
};

struct TopicName {
  const char* name;
  Topic topic;
};
constexpr TopicName kTopicNames[] = {
    {"sensor_combined", Topic::kSensorCombined},
    {"sensor_accel", Topic::kSensorAccel},
    {"sensor_gyro", Topic::kSensorGyro},
    {"vehicle_gps_position", Topic::kVehicleGpsPosition},
    {"sensor_gps", Topic::kSensorGps},
    {"vehicle_magnetometer", Topic::kVehicleMagnetometer},
    {"sensor_mag", Topic::kSensorMag},
    {"vehicle_air_data", Topic::kVehicleAirData},
    {"airspeed", Topic::kAirspeed},
    {"differential_pressure", Topic::kDifferentialPressure},
    {"vehicle_attitude", Topic::kVehicleAttitude},
    {"vehicle_global_position", Topic::kVehicleGlobalPosition},
    {"vehicle_local_position", Topic::kVehicleLocalPosition},
    {"wind", Topic::kWind},
    {"wind_estimate", Topic::kWind},
    {"estimator_status", Topic::kEstimatorStatus},
};

Topic TopicOf(const std::string& name) {
  for (const auto& t : kTopicNames) {
    if (name == t.name) return t.topic;
  }
  return Topic::kOther;
}

// The fields a mapped topic is read from; a field the topic's version does not have stays !present. Newer and
// older PX4 versions spell some differently, so both spellings are listed where they changed.
enum Slot : int {
  kTimestampSample,
  kGyro,      // sensor_combined gyro_rad[3]
  kGyroDt,    // gyro_integral_dt: float s (older) or uint32 us (newer)
  kAccelRel,  // accelerometer_timestamp_relative
  kAccel,     // accelerometer_m_s2[3]
  kAccelDt,
  kMagRel,  // older sensor_combined: magnetometer_timestamp_relative, magnetometer_ga[3]
  kMagGa,
  kBaroRel,  // older sensor_combined: baro_timestamp_relative, baro_alt_meter, baro_temp_celcius
  kBaroAlt,
  kBaroTemp,
  kBaroPressure,  // vehicle_air_data baro_pressure_pa
  kX,
  kY,
  kZ,  // sensor_accel/gyro/mag
  kTemperature,
  kLatE7,
  kLonE7,
  kAltMm,
  kAltEllMm,  // vehicle_gps_position (int32 1e-7 deg, mm)
  kLatDeg,
  kLonDeg,
  kAltM,
  kAltEllM,  // sensor_gps newer (double deg, m)
  kEph,
  kEpv,
  kSVariance,
  kHdop,
  kVelN,
  kVelE,
  kVelD,
  kVelValid,
  kFixType,
  kSats,
  kTimeUtc,
  kIas,
  kTas,
  kAirTemp,
  kDiffFiltered,
  kDiffRaw,
  kDiffPa,
  kQ,
  kPosLat,
  kPosLon,
  kPosAlt,
  kPosVelN,
  kPosVelE,
  kPosVelD,
  kVx,
  kVy,
  kVz,
  kVxyValid,
  kVzValid,
  kWindN,
  kWindE,
  kStates,
  kSlotCount
};

struct SlotName {
  Slot slot;
  const char* name;
};
// Looked up in every mapped topic (a name that is not in the topic's definition is simply absent).
constexpr SlotName kSlotNames[] = {
    {kTimestampSample, "timestamp_sample"},
    {kGyro, "gyro_rad"},
    {kGyroDt, "gyro_integral_dt"},
    {kAccelRel, "accelerometer_timestamp_relative"},
    {kAccel, "accelerometer_m_s2"},
    {kAccelDt, "accelerometer_integral_dt"},
    {kMagRel, "magnetometer_timestamp_relative"},
    {kMagGa, "magnetometer_ga"},
    {kBaroRel, "baro_timestamp_relative"},
    {kBaroAlt, "baro_alt_meter"},
    {kBaroTemp, "baro_temp_celcius"},
    {kBaroPressure, "baro_pressure_pa"},
    {kX, "x"},
    {kY, "y"},
    {kZ, "z"},
    {kTemperature, "temperature"},
    {kLatE7, "lat"},
    {kLonE7, "lon"},
    {kAltMm, "alt"},
    {kAltEllMm, "alt_ellipsoid"},
    {kLatDeg, "latitude_deg"},
    {kLonDeg, "longitude_deg"},
    {kAltM, "altitude_msl_m"},
    {kAltEllM, "altitude_ellipsoid_m"},
    {kEph, "eph"},
    {kEpv, "epv"},
    {kSVariance, "s_variance_m_s"},
    {kHdop, "hdop"},
    {kVelN, "vel_n_m_s"},
    {kVelE, "vel_e_m_s"},
    {kVelD, "vel_d_m_s"},
    {kVelValid, "vel_ned_valid"},
    {kFixType, "fix_type"},
    {kSats, "satellites_used"},
    {kTimeUtc, "time_utc_usec"},
    {kIas, "indicated_airspeed_m_s"},
    {kTas, "true_airspeed_m_s"},
    {kAirTemp, "air_temperature_celsius"},
    {kDiffFiltered, "differential_pressure_filtered_pa"},
    {kDiffRaw, "differential_pressure_raw_pa"},
    {kDiffPa, "differential_pressure_pa"},
    {kQ, "q"},
    {kPosLat, "lat"},
    {kPosLon, "lon"},
    {kPosAlt, "alt"},
    {kPosVelN, "vel_n"},
    {kPosVelE, "vel_e"},
    {kPosVelD, "vel_d"},
    {kVx, "vx"},
    {kVy, "vy"},
    {kVz, "vz"},
    {kVxyValid, "v_xy_valid"},
    {kVzValid, "v_z_valid"},
    {kWindN, "windspeed_north"},
    {kWindE, "windspeed_east"},
    {kStates, "states"},
};

struct Subscription {
  std::string topic_name;
  Topic topic = Topic::kOther;
  int multi_id = 0;
  bool broken = false;
  std::uint32_t size_full = 0;  // every field
  std::uint32_t size_min = 0;   // without the trailing padding fields, which the logger does not write
  FieldRef timestamp;
  FieldRef slot[kSlotCount];
  std::uint64_t count = 0;
};

// Sequential reader over a FILE* with a bounded window: Need(n) makes n bytes available at Data().
class ByteStream {
 public:
  explicit ByteStream(std::FILE* in) : in_(in), buf_(2 * kReadChunk + 65536 + kMsgHeaderBytes) {}

  // Bytes available at Data(), at least n unless the file ends first.
  std::size_t Need(std::size_t n) {
    if (end_ - begin_ >= n || eof_) return end_ - begin_;
    if (begin_ > 0) {
      std::memmove(buf_.data(), buf_.data() + begin_, end_ - begin_);
      end_ -= begin_;
      begin_ = 0;
    }
    while (end_ < n && !eof_) {
      const std::size_t want = buf_.size() - end_ < kReadChunk ? buf_.size() - end_ : kReadChunk;
      const std::size_t got = std::fread(buf_.data() + end_, 1, want, in_);
      end_ += got;
      if (got < want) {
        if (std::ferror(in_)) error_ = true;
        eof_ = true;
      }
    }
    return end_ - begin_;
  }
  const std::uint8_t* Data() const { return buf_.data() + begin_; }
  void Consume(std::size_t n) {
    begin_ += n;
    offset_ += n;
  }
  std::uint64_t Offset() const { return offset_; }
  bool Error() const { return error_; }

 private:
  std::FILE* in_;
  std::vector<std::uint8_t> buf_;
  std::size_t begin_ = 0, end_ = 0;
  std::uint64_t offset_ = 0;
  bool eof_ = false, error_ = false;
};

double ReadScalar(const std::uint8_t* p, Kind k) {
  switch (k) {
    case Kind::kI8:
      return static_cast<double>(static_cast<std::int8_t>(p[0]));
    case Kind::kU8:
    case Kind::kBool:
    case Kind::kChar:
      return static_cast<double>(p[0]);
    case Kind::kI16:
      return static_cast<double>(static_cast<std::int16_t>(le::GetLe16(p)));
    case Kind::kU16:
      return static_cast<double>(le::GetLe16(p));
    case Kind::kI32:
      return static_cast<double>(static_cast<std::int32_t>(le::GetLe32(p)));
    case Kind::kU32:
      return static_cast<double>(le::GetLe32(p));
    case Kind::kI64:
      return static_cast<double>(static_cast<std::int64_t>(le::GetLe64(p)));
    case Kind::kU64:
      return static_cast<double>(le::GetLe64(p));
    case Kind::kF32:
      return static_cast<double>(le::GetLeF32(p));
    case Kind::kF64: {
      const std::uint64_t u = le::GetLe64(p);
      double d;
      std::memcpy(&d, &u, sizeof d);
      return d;
    }
    case Kind::kNested:
      break;
  }
  return kAbsent;
}

// A record of type R at t_s from instance `instance` (the topic's multi_id).
template <typename R>
R Stamped(double t_s, int instance) {
  R r;
  r.t_s = t_s;
  r.instance = instance;
  return r;
}

class Reader {
 public:
  Reader(std::FILE* in, FlightLogSink& sink, ReadReport& report) : in_(in), sink_(sink), report_(report) {}

  bool Run() {
    report_ = ReadReport{};
    if (!ReadHeader()) return Finish(false);
    report_.format = Format::kULog;
    while (!refused_ && NextMessage()) {
    }
    FlushMultiInfo();
    return Finish(!refused_ && !in_.Error());
  }

 private:
  bool Finish(bool ok) {
    if (in_.Error() && report_.first_error.empty()) Error(in_.Offset(), "read error");
    report_.bytes = in_.Offset();
    report_.ok = ok;
    return ok;
  }

  // Names the first damage; `fatal` (the reason the log is refused) replaces an earlier one.
  void Error(std::uint64_t offset, const std::string& what, bool fatal = false) {
    if (!report_.first_error.empty() && !fatal) return;
    report_.first_error_offset = offset;
    report_.first_error = what + " at byte " + std::to_string(offset);
  }

  bool ReadHeader() {
    const std::size_t n = in_.Need(kULogHeaderBytes);
    if (n < kULogHeaderBytes || std::memcmp(in_.Data(), kMagic, sizeof kMagic) != 0) {
      Error(0, n < kULogHeaderBytes ? "not a ULog file: shorter than its 16-byte header"
                                    : "not a ULog file: no ULog magic");
      in_.Consume(n < kULogHeaderBytes ? n : 0);
      return false;
    }
    last_t_s_ = static_cast<double>(le::GetLe64(in_.Data() + 8)) * kSecondsPerMicro;
    in_.Consume(kULogHeaderBytes);
    return true;
  }

  static bool KnownType(std::uint8_t t) { return std::strchr("BFIMPQARDLCSO", t) != nullptr && t != 0; }

  // A header that could start a message at h (avail bytes from h on): a known type, a length that is not 0,
  // and, for data, a subscription whose size the length fits.
  bool PlausibleHeader(const std::uint8_t* h, std::size_t avail) const {
    if (avail < kMsgHeaderBytes) return false;
    const std::uint16_t size = le::GetLe16(h);
    const std::uint8_t type = h[2];
    if (!KnownType(type) || size == 0) return false;
    if (type == 'D') {
      if (avail < kMsgHeaderBytes + 2) return false;
      const auto it = subs_.find(le::GetLe16(h + kMsgHeaderBytes));
      return it != subs_.end() && !it->second.broken && size >= 2 && size - 2u >= it->second.size_min &&
             size - 2u <= it->second.size_full;
    }
    return true;
  }

  // While stepping over damage: a plausible header here, and another one right after its message (or the end
  // of the file), so that a stray byte pair inside the damage is not taken for a message.
  bool Plausible() {
    std::size_t avail = in_.Need(kMsgHeaderBytes + 2);
    if (!PlausibleHeader(in_.Data(), avail)) return false;
    const std::size_t next = kMsgHeaderBytes + le::GetLe16(in_.Data());
    avail = in_.Need(next + kMsgHeaderBytes + 2);
    if (avail == next) return true;  // the file ends right after it
    return avail > next && PlausibleHeader(in_.Data() + next, avail - next);
  }

  // Reads and handles one message; false at the end of the file.
  bool NextMessage() {
    std::size_t avail = in_.Need(kMsgHeaderBytes);
    if (avail == 0) return false;
    const std::uint64_t at = in_.Offset();
    if (next_appended_ < appended_.size()) {
      const std::uint64_t target = appended_[next_appended_];
      if (at >= target) {
        ++next_appended_;
      } else {
        std::uint64_t end = at + kMsgHeaderBytes;
        if (avail >= kMsgHeaderBytes) end += le::GetLe16(in_.Data());
        if (end > target) {
          // The main data stops before the appended offset; what lies between is not a message.
          SkipTo(target);
          ++next_appended_;
          return true;
        }
      }
    }
    if (avail < kMsgHeaderBytes) return Truncated(at, kMsgHeaderBytes, avail);
    const std::uint16_t size = le::GetLe16(in_.Data());
    const std::uint8_t type = in_.Data()[2];
    if (!KnownType(type)) {
      if (type == 0 || size == 0 || size > kMaxUnknownMsgBytes || resyncing_) return StepOverDamage(at, type);
      avail = in_.Need(kMsgHeaderBytes + size);
      if (avail < kMsgHeaderBytes + size) return Truncated(at, kMsgHeaderBytes + size, avail);
      ++report_.unknown_messages;
      Error(at, "unknown message type 0x" + Hex(type));
      in_.Consume(kMsgHeaderBytes + size);
      return true;
    }
    if (resyncing_ && !Plausible()) return StepOverDamage(at, type);
    avail = in_.Need(kMsgHeaderBytes + size);
    if (avail < kMsgHeaderBytes + size) return Truncated(at, kMsgHeaderBytes + size, avail);
    resyncing_ = false;
    const std::uint8_t* body = in_.Data() + kMsgHeaderBytes;
    Handle(type, body, size, at);
    in_.Consume(kMsgHeaderBytes + size);
    return true;
  }

  bool StepOverDamage(std::uint64_t at, std::uint8_t type) {
    if (!resyncing_) Error(at, "damaged message header (type 0x" + Hex(type) + ")");
    resyncing_ = true;
    ++report_.skipped_bytes;
    in_.Consume(1);
    return true;
  }

  bool Truncated(std::uint64_t at, std::size_t need, std::size_t avail) {
    report_.truncated = true;
    report_.skipped_bytes += avail;
    Error(at, "file ends inside a message (" + std::to_string(need) + " bytes, " + std::to_string(avail) +
                  " left)");
    in_.Consume(avail);
    return false;
  }

  void SkipTo(std::uint64_t target) {
    while (in_.Offset() < target) {
      const std::size_t avail = in_.Need(1);
      if (avail == 0) return;
      const std::uint64_t left = target - in_.Offset();
      in_.Consume(left < avail ? static_cast<std::size_t>(left) : avail);
    }
  }

  static std::string Hex(std::uint8_t v) {
    char s[4];
    std::snprintf(s, sizeof s, "%02x", v);
    return s;
  }

  void Bad(std::uint64_t at, const std::string& what) {
    ++report_.bad_messages;
    Error(at, what);
  }

  void Handle(std::uint8_t type, const std::uint8_t* b, std::uint16_t n, std::uint64_t at) {
    switch (type) {
      case 'B':
        return FlagBits(b, n, at);
      case 'F':
        return Definition(b, n, at);
      case 'I':
        return Info(b, n, at, false, 0);
      case 'M':
        return n < 1 ? Bad(at, "short info message") : Info(b + 1, n - 1u, at, true, b[0]);
      case 'P':
        return Param(b, n, at);
      case 'Q':
        ++report_.messages;
        return;  // default parameters: not the vehicle's settings
      case 'A':
        return AddLogged(b, n, at);
      case 'R':
        if (n < 2) return Bad(at, "short remove message");
        subs_.erase(le::GetLe16(b));
        ++report_.messages;
        return;
      case 'D':
        return Data(b, n, at);
      case 'L':
        return n < 9 ? Bad(at, "short logging message") : LogText(b + 9, n - 9u);
      case 'C':
        return n < 11 ? Bad(at, "short tagged logging message") : LogText(b + 11, n - 11u);
      case 'S':
        if (n < sizeof kSyncMagic || std::memcmp(b, kSyncMagic, sizeof kSyncMagic) != 0) {
          return Bad(at, "sync message without its magic");
        }
        ++report_.messages;
        return;
      case 'O':
        if (n < 2) return Bad(at, "short dropout message");
        ++report_.dropouts;
        report_.dropout_s += le::GetLe16(b) * 1e-3;
        ++report_.messages;
        return;
      default:
        return;
    }
  }

  void FlagBits(const std::uint8_t* b, std::uint16_t n, std::uint64_t at) {
    if (n < kFlagBitsBytes) return Bad(at, "short flag-bits message");
    const std::uint8_t* incompat = b + 8;
    bool unknown = (incompat[0] & ~kIncompatDataAppended) != 0;
    for (int k = 1; k < 8; ++k) unknown = unknown || incompat[k] != 0;
    if (unknown) {
      Error(at, "unknown incompatible flag set in the flag-bits message: the log cannot be read", true);
      refused_ = true;
      return;
    }
    ++report_.messages;
    if ((incompat[0] & kIncompatDataAppended) == 0) return;
    appended_.clear();
    for (int k = 0; k < 3; ++k) {
      const std::uint64_t off = le::GetLe64(b + 16 + 8 * k);
      if (off == 0) break;
      if (off > in_.Offset() + kMsgHeaderBytes + n && (appended_.empty() || off > appended_.back())) {
        appended_.push_back(off);
      }
    }
    next_appended_ = 0;
  }

  // "name:type field;type[N] field;..." (no terminating NUL).
  void Definition(const std::uint8_t* b, std::uint16_t n, std::uint64_t at) {
    const std::string text(reinterpret_cast<const char*>(b), n);
    const std::size_t colon = text.find(':');
    if (colon == std::string::npos || colon == 0) return Bad(at, "broken definition (no 'name:')");
    const std::string name = text.substr(0, colon);
    FormatDef def;
    std::size_t p = colon + 1;
    while (p < text.size()) {
      const std::size_t semi = text.find(';', p);
      const std::string item = text.substr(p, semi == std::string::npos ? std::string::npos : semi - p);
      p = semi == std::string::npos ? text.size() : semi + 1;
      if (item.empty()) continue;
      FieldDef f;
      if (!ParseField(item, &f)) {
        formats_.erase(name);
        return Bad(at, "broken definition of '" + name + "' (field '" + item + "')");
      }
      def.fields.push_back(f);
      if (def.fields.size() > kMaxFieldsPerTopic)
        return Bad(at, "definition of '" + name + "' has too many fields");
    }
    if (formats_.count(name) == 0 && formats_.size() >= kMaxFormats) return Bad(at, "too many definitions");
    if (definition_bytes_ + n > kMaxDefinitionBytes)
      return Bad(at, "definitions longer than the reader keeps");
    definition_bytes_ += n;
    formats_[name] = std::move(def);
    ++report_.messages;
  }

  static bool ValidName(const std::string& s) {
    if (s.empty()) return false;
    for (const char c : s) {
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
    }
    return true;
  }

  static bool ParseField(const std::string& item, FieldDef* f) {
    const std::size_t sp = item.find(' ');
    if (sp == std::string::npos || sp == 0) return false;
    std::string type = item.substr(0, sp);
    f->name = item.substr(sp + 1);
    if (!ValidName(f->name)) return false;
    const std::size_t br = type.find('[');
    if (br != std::string::npos) {
      if (type.back() != ']' || br + 2 >= type.size() || br + 8 < type.size()) return false;
      std::uint32_t count = 0;
      for (std::size_t k = br + 1; k + 1 < type.size(); ++k) {
        if (!std::isdigit(static_cast<unsigned char>(type[k]))) return false;
        count = count * 10 + static_cast<std::uint32_t>(type[k] - '0');
      }
      if (count == 0 || count > 65535) return false;
      f->count = count;
      f->is_array = true;
      type.resize(br);
    }
    if (!ValidName(type)) return false;
    f->type = type;
    return true;
  }

  // Resolves `type` into leaves at `offset`; false (with why) on an undefined type, a loop or too many
  // fields.
  bool Flatten(const std::string& type, const std::string& prefix, std::uint32_t* offset, int depth,
               std::vector<Leaf>* leaves, std::string* why) const {
    if (depth > kMaxNestingDepth) {
      *why = "nesting deeper than " + std::to_string(kMaxNestingDepth) + " levels (a loop?)";
      return false;
    }
    const auto it = formats_.find(type);
    if (it == formats_.end()) {
      *why = "type '" + type + "' is not defined";
      return false;
    }
    for (const FieldDef& f : it->second.fields) {
      if (const BasicType* basic = FindBasic(f.type)) {
        if (leaves->size() >= kMaxFieldsPerTopic) {
          *why = "more than " + std::to_string(kMaxFieldsPerTopic) + " fields";
          return false;
        }
        Leaf leaf;
        leaf.name = prefix + f.name;
        leaf.kind = basic->kind;
        leaf.size = basic->size;
        leaf.count = f.count;
        leaf.offset = *offset;
        *offset += basic->size * f.count;
        leaves->push_back(leaf);
      } else {
        for (std::uint32_t k = 0; k < f.count; ++k) {
          const std::string sub = prefix + f.name + (f.is_array ? "[" + std::to_string(k) + "]" : "") + ".";
          if (!Flatten(f.type, sub, offset, depth + 1, leaves, why)) return false;
        }
      }
      if (*offset > 65535) {
        *why = "longer than a message can be";
        return false;
      }
    }
    return true;
  }

  void AddLogged(const std::uint8_t* b, std::uint16_t n, std::uint64_t at) {
    if (n < 4) return Bad(at, "short subscription message");
    Subscription s;
    s.multi_id = b[0];
    const std::uint16_t msg_id = le::GetLe16(b + 1);
    s.topic_name.assign(reinterpret_cast<const char*>(b + 3), n - 3u);
    s.topic = TopicOf(s.topic_name);
    if (subs_.count(msg_id) == 0 && subs_.size() >= kMaxSubscriptions)
      return Bad(at, "too many subscriptions");
    std::vector<Leaf> leaves;
    std::string why;
    std::uint32_t size = 0;
    if (!Flatten(s.topic_name, "", &size, 0, &leaves, &why)) {
      s.broken = true;
      subs_[msg_id] = std::move(s);
      return Bad(at, "subscription to '" + subs_[msg_id].topic_name + "': " + why);
    }
    s.size_full = size;
    s.size_min = size;
    for (std::size_t k = leaves.size(); k-- > 0;) {
      if (leaves[k].name.rfind("_padding", 0) != 0) break;
      s.size_min = leaves[k].offset;
    }
    for (const Leaf& l : leaves) {
      if (l.name == "timestamp") s.timestamp = Ref(l);
      if (s.topic == Topic::kOther) continue;
      for (const SlotName& sn : kSlotNames) {
        if (l.name == sn.name) s.slot[sn.slot] = Ref(l);
      }
    }
    seen_[static_cast<int>(s.topic)] = true;
    subs_[msg_id] = std::move(s);
    ++report_.messages;
  }

  static FieldRef Ref(const Leaf& l) {
    FieldRef r;
    r.present = true;
    r.kind = l.kind;
    r.count = l.count;
    r.offset = l.offset;
    r.size = l.size;
    return r;
  }

  // Element k of a field, NaN when the topic's version has no such field.
  static double Get(const std::uint8_t* d, std::size_t n, const FieldRef& r, std::uint32_t k = 0) {
    if (!r.present || k >= r.count || r.offset + (k + 1u) * r.size > n) return kAbsent;
    return ReadScalar(d + r.offset + k * r.size, r.kind);
  }

  void Data(const std::uint8_t* b, std::uint16_t n, std::uint64_t at) {
    if (n < 2) return Bad(at, "short data message");
    const std::uint16_t msg_id = le::GetLe16(b);
    const auto it = subs_.find(msg_id);
    if (it == subs_.end()) {
      ++report_.unknown_messages;
      return Error(at, "data message for msg_id " + std::to_string(msg_id) + ", which has no subscription");
    }
    Subscription& s = it->second;
    if (s.broken) return Bad(at, "data message of '" + s.topic_name + "', whose definition is broken");
    const std::size_t len = n - 2u;
    if (len < s.size_min || len > s.size_full) {
      return Bad(at, "data message of '" + s.topic_name + "' is " + std::to_string(len) +
                         " bytes, its definition " + std::to_string(s.size_min) +
                         (s.size_min == s.size_full ? "" : "-" + std::to_string(s.size_full)));
    }
    const std::uint8_t* d = b + 2;
    const double t_us = Get(d, len, s.timestamp);
    const double t_s = std::isfinite(t_us) ? t_us * kSecondsPerMicro : kAbsent;
    if (std::isfinite(t_s) && t_s > last_t_s_) last_t_s_ = t_s;
    ++s.count;
    ++report_.messages;
    sink_.OnMessage(s.topic_name, s.multi_id, t_s);
    if (s.topic != Topic::kOther) Decode(s, d, len, t_s);
  }

  bool Seen(Topic t) const { return seen_[static_cast<int>(t)]; }

  // The sample time: timestamp_sample where the topic has one (the time of the measurement, not of
  // publishing).
  static double SampleTime(const Subscription& s, const std::uint8_t* d, std::size_t n, double t_s) {
    const double ts = Get(d, n, s.slot[kTimestampSample]);
    return std::isfinite(ts) && ts > 0 ? ts * kSecondsPerMicro : t_s;
  }

  // An integration interval: float seconds in older versions, integer microseconds in newer ones.
  static double IntervalS(const std::uint8_t* d, std::size_t n, const FieldRef& r) {
    const double v = Get(d, n, r);
    return r.present && !IsFloatKind(r.kind) ? v * kSecondsPerMicro : v;
  }

  // One message's fields by slot (NaN where the version lacks the field).
  struct Fields {
    const Subscription& s;
    const std::uint8_t* d;
    std::size_t n;
    double operator()(int slot, std::uint32_t k = 0) const { return Get(d, n, s.slot[slot], k); }
    bool Has(int slot) const { return s.slot[slot].present; }
  };

  // The topics the import reads; where two carry the same quantity, the preferred one wins once seen.
  void Decode(const Subscription& s, const std::uint8_t* d, std::size_t n, double t_s) {
    const Fields g{s, d, n};
    const double ts = SampleTime(s, d, n, t_s);
    switch (s.topic) {
      case Topic::kSensorCombined:
        return SensorCombined(s, d, n, t_s);
      case Topic::kSensorAccel:
        if (!Seen(Topic::kSensorCombined)) SensorAccel(g);
        return;
      case Topic::kSensorGyro:
        if (!Seen(Topic::kSensorCombined)) SensorGyro(g, ts);
        return;
      case Topic::kSensorGps:
        if (Seen(Topic::kVehicleGpsPosition)) return;
        [[fallthrough]];
      case Topic::kVehicleGpsPosition:
        return Gps(s, d, n, ts);
      case Topic::kSensorMag:
        if (Seen(Topic::kVehicleMagnetometer) || mag_in_combined_) return;
        [[fallthrough]];
      case Topic::kVehicleMagnetometer:
        return Mag(g, ts);
      case Topic::kVehicleAirData:
        return AirData(g, ts);
      case Topic::kDifferentialPressure:
        if (Seen(Topic::kAirspeed)) return;
        [[fallthrough]];
      case Topic::kAirspeed:
        return Airspeed(g, ts);
      case Topic::kVehicleAttitude:
        return Attitude(g, ts);
      case Topic::kVehicleGlobalPosition:
        return GlobalPosition(g, ts);
      case Topic::kVehicleLocalPosition:
        return LocalPosition(g, ts);
      case Topic::kEstimatorStatus:
        if (Seen(Topic::kWind) || s.slot[kStates].count < kEkf2WindNorthState + 2) return;
        [[fallthrough]];
      case Topic::kWind:
        return Wind(g, ts);
      case Topic::kOther:
      case Topic::kCount:
        return;
    }
  }

  // sensor_accel and sensor_gyro (no sensor_combined): the accelerometer is held until its instance's gyro.
  void SensorAccel(const Fields& g) {
    Pending& p = accel_[g.s.multi_id & 0xff];
    p.valid = true;
    for (int k = 0; k < 3; ++k) p.v[k] = g(kX + k);
  }

  void SensorGyro(const Fields& g, double ts) {
    const Pending& p = accel_[g.s.multi_id & 0xff];
    if (!p.valid) return;
    auto r = Stamped<ImuRecord>(ts, g.s.multi_id);
    r.has_rate = true;
    for (int k = 0; k < 3; ++k) {
      r.gyro_body_radps[k] = g(kX + k);
      r.accel_body_mps2[k] = p.v[k];
    }
    r.temperature_c = g(kTemperature);
    r.source = "sensor_gyro+sensor_accel";
    sink_.OnImu(r);
  }

  void Mag(const Fields& g, double ts) {
    auto r = Stamped<MagRecord>(ts, g.s.multi_id);
    const bool ga = g.Has(kMagGa);
    for (int k = 0; k < 3; ++k) r.field_body_ut[k] = (ga ? g(kMagGa, k) : g(kX + k)) * kUtPerGauss;
    r.source = g.s.topic == Topic::kSensorMag ? "sensor_mag" : "vehicle_magnetometer";
    sink_.OnMag(r);
  }

  void AirData(const Fields& g, double ts) {
    auto r = Stamped<BaroRecord>(ts, g.s.multi_id);
    r.pressure_pa = g(kBaroPressure);
    r.temperature_c = g(kBaroTemp);
    r.alt_m = g(kBaroAlt);
    r.source = "vehicle_air_data";
    sink_.OnBaro(r);
  }

  void Airspeed(const Fields& g, double ts) {
    auto r = Stamped<AirspeedRecord>(ts, g.s.multi_id);
    if (g.s.topic == Topic::kAirspeed) {
      r.ias_mps = g(kIas);
      r.tas_mps = g(kTas);
      r.temperature_c = g(kAirTemp);
      r.diff_pressure_pa = g(kDiffFiltered);
      r.source = "airspeed";
    } else {
      // The unfiltered reading where the version has one: the estimator does its own filtering.
      r.diff_pressure_pa = g.Has(kDiffPa) ? g(kDiffPa) : g.Has(kDiffRaw) ? g(kDiffRaw) : g(kDiffFiltered);
      r.temperature_c = g(kTemperature);
      r.source = "differential_pressure";
    }
    sink_.OnAirspeed(r);
  }

  void Attitude(const Fields& g, double ts) {
    auto r = Stamped<OnboardRecord>(ts, g.s.multi_id);
    r.source = "vehicle_attitude";
    // PX4's q is q_ned_from_body (Hamilton, w first), the project's convention.
    const math::Quat<double> q(g(kQ, 0), g(kQ, 1), g(kQ, 2), g(kQ, 3));
    if (q.coeffs().allFinite() && q.norm() > 0.5) {
      const math::Euler<double> e = math::EulerFromQuat<double>(q);
      r.roll_rad = e.roll_rad;
      r.pitch_rad = e.pitch_rad;
      r.yaw_rad = e.yaw_rad;
    }
    sink_.OnOnboard(r);
  }

  void GlobalPosition(const Fields& g, double ts) {
    auto r = Stamped<OnboardRecord>(ts, g.s.multi_id);
    r.source = "vehicle_global_position";
    r.lat_deg = g(kPosLat);
    r.lon_deg = g(kPosLon);
    r.alt_msl_m = g(kPosAlt);
    r.vel_ned_mps[0] = g(kPosVelN);
    r.vel_ned_mps[1] = g(kPosVelE);
    r.vel_ned_mps[2] = g(kPosVelD);
    sink_.OnOnboard(r);
  }

  void LocalPosition(const Fields& g, double ts) {
    auto r = Stamped<OnboardRecord>(ts, g.s.multi_id);
    r.source = "vehicle_local_position";
    const bool xy = !g.Has(kVxyValid) || g(kVxyValid) != 0;
    const bool z = !g.Has(kVzValid) || g(kVzValid) != 0;
    if (xy) {
      r.vel_ned_mps[0] = g(kVx);
      r.vel_ned_mps[1] = g(kVy);
    }
    if (z) r.vel_ned_mps[2] = g(kVz);
    sink_.OnOnboard(r);
  }

  // wind, or the wind states of EKF2's estimator_status in versions without the wind topic.
  void Wind(const Fields& g, double ts) {
    auto r = Stamped<OnboardRecord>(ts, g.s.multi_id);
    if (g.s.topic == Topic::kWind) {
      r.wind_ned_mps[0] = g(kWindN);
      r.wind_ned_mps[1] = g(kWindE);
      r.source = "wind";
    } else {
      r.wind_ned_mps[0] = g(kStates, kEkf2WindNorthState);
      r.wind_ned_mps[1] = g(kStates, kEkf2WindNorthState + 1);
      r.source = "estimator_status";
    }
    sink_.OnOnboard(r);
  }

  // sensor_combined: the gyro and accelerometer averages over their integration intervals (t = the gyro's
  // timestamp, the accelerometer's relative to it); older versions also carry the magnetometer and baro.
  void SensorCombined(const Subscription& s, const std::uint8_t* d, std::size_t n, double t_s) {
    const Fields g{s, d, n};
    auto r = Stamped<ImuRecord>(t_s, s.multi_id);
    r.has_rate = true;
    for (int k = 0; k < 3; ++k) {
      r.gyro_body_radps[k] = g(kGyro, static_cast<std::uint32_t>(k));
      r.accel_body_mps2[k] = g(kAccel, static_cast<std::uint32_t>(k));
    }
    const double dt_gyro_s = IntervalS(d, n, s.slot[kGyroDt]);
    const double dt_accel_s = IntervalS(d, n, s.slot[kAccelDt]);
    if (std::isfinite(dt_gyro_s) && std::isfinite(dt_accel_s) && dt_gyro_s > 0 && dt_accel_s > 0) {
      r.has_delta = true;
      r.dt_s = dt_gyro_s;
      for (int k = 0; k < 3; ++k) {
        r.dtheta_body_rad[k] = r.gyro_body_radps[k] * dt_gyro_s;
        r.dvel_body_mps[k] = r.accel_body_mps2[k] * dt_accel_s;
      }
    }
    r.source = "sensor_combined";
    sink_.OnImu(r);
    if (s.slot[kMagGa].present) {
      mag_in_combined_ = true;
      const double rel = g(kMagRel);
      if (std::isfinite(rel) && rel != static_cast<double>(kRelativeTimestampInvalid)) {
        auto m = Stamped<MagRecord>(t_s + rel * kSecondsPerMicro, s.multi_id);
        for (int k = 0; k < 3; ++k)
          m.field_body_ut[k] = g(kMagGa, static_cast<std::uint32_t>(k)) * kUtPerGauss;
        m.source = "sensor_combined";
        sink_.OnMag(m);
      }
    }
    if (s.slot[kBaroAlt].present && !Seen(Topic::kVehicleAirData)) {
      const double rel = g(kBaroRel);
      if (std::isfinite(rel) && rel != static_cast<double>(kRelativeTimestampInvalid)) {
        auto b = Stamped<BaroRecord>(t_s + rel * kSecondsPerMicro, s.multi_id);
        b.alt_m = g(kBaroAlt);
        b.temperature_c = g(kBaroTemp);
        b.source = "sensor_combined";
        sink_.OnBaro(b);
      }
    }
  }

  void Gps(const Subscription& s, const std::uint8_t* d, std::size_t n, double t_s) {
    const Fields g{s, d, n};
    auto r = Stamped<GpsRecord>(t_s, s.multi_id);
    const double fix = g(kFixType), sats = g(kSats);
    r.fix_type = std::isfinite(fix) ? static_cast<int>(fix) : 0;
    r.num_sats = std::isfinite(sats) ? static_cast<int>(sats) : 0;
    if (s.slot[kLatDeg].present) {
      r.lat_deg = g(kLatDeg);
      r.lon_deg = g(kLonDeg);
      r.alt_msl_m = g(kAltM);
      r.alt_ellipsoid_m = g(kAltEllM);
    } else if (s.slot[kLatE7].present && IsFloatKind(s.slot[kLatE7].kind)) {
      r.lat_deg = g(kLatE7);  // a version with lat/lon in degrees and alt in metres under the old names
      r.lon_deg = g(kLonE7);
      r.alt_msl_m = g(kAltMm);
      r.alt_ellipsoid_m = g(kAltEllMm);
    } else {
      r.lat_deg = g(kLatE7) * kDegPerE7;
      r.lon_deg = g(kLonE7) * kDegPerE7;
      r.alt_msl_m = g(kAltMm) * kMPerMm;
      r.alt_ellipsoid_m = g(kAltEllMm) * kMPerMm;
    }
    if (!s.slot[kVelValid].present || g(kVelValid) != 0) {
      r.vel_ned_mps[0] = g(kVelN);
      r.vel_ned_mps[1] = g(kVelE);
      r.vel_ned_mps[2] = g(kVelD);
    }
    r.hacc_m = g(kEph);
    r.vacc_m = g(kEpv);
    r.sacc_mps = g(kSVariance);
    r.hdop = g(kHdop);
    r.time_utc_us = g(kTimeUtc);
    r.source = s.topic == Topic::kSensorGps ? "sensor_gps" : "vehicle_gps_position";
    sink_.OnGps(r);
  }

  // Parses "type key" and the value of an info or parameter message.
  struct KeyValue {
    std::string type, key;
    const std::uint8_t* value = nullptr;
    std::size_t value_len = 0;
  };
  static bool SplitKey(const std::uint8_t* b, std::size_t n, KeyValue* kv) {
    if (n < 1 || static_cast<std::size_t>(b[0]) + 1 > n) return false;
    const std::string tk(reinterpret_cast<const char*>(b + 1), b[0]);
    const std::size_t sp = tk.find(' ');
    if (sp == std::string::npos || sp == 0 || sp + 1 >= tk.size()) return false;
    kv->type = tk.substr(0, sp);
    kv->key = tk.substr(sp + 1);
    kv->value = b + 1 + b[0];
    kv->value_len = n - 1 - b[0];
    return true;
  }

  // The value as text: strings as they are (up to a NUL), numbers in decimal; false for another type or a
  // value whose length does not fit its type.
  static bool ValueText(const KeyValue& kv, std::string* out) {
    if (kv.type.rfind("char[", 0) == 0) {
      const char* v = reinterpret_cast<const char*>(kv.value);
      const void* nul = std::memchr(v, 0, kv.value_len);
      out->assign(v, nul ? static_cast<const char*>(nul) - v : kv.value_len);
      return true;
    }
    const BasicType* basic = FindBasic(kv.type);
    if (basic == nullptr || basic->kind == Kind::kChar || kv.value_len != basic->size) return false;
    const double v = ReadScalar(kv.value, basic->kind);
    char s[40];
    if (basic->kind == Kind::kU64) {
      std::snprintf(s, sizeof s, "%" PRIu64, le::GetLe64(kv.value));
    } else if (basic->kind == Kind::kI64) {
      std::snprintf(s, sizeof s, "%" PRId64, static_cast<std::int64_t>(le::GetLe64(kv.value)));
    } else if (IsFloatKind(basic->kind)) {
      std::snprintf(s, sizeof s, "%.9g", v);
    } else {
      std::snprintf(s, sizeof s, "%.0f", v);
    }
    *out = s;
    return true;
  }

  void Info(const std::uint8_t* b, std::size_t n, std::uint64_t at, bool multi, std::uint8_t continued) {
    KeyValue kv;
    std::string value;
    if (!SplitKey(b, n, &kv)) return Bad(at, "broken info message");
    if (!ValueText(kv, &value)) {
      ++report_.messages;  // an array or other binary value: well formed, not text
      return;
    }
    ++report_.messages;
    if (!multi) return sink_.OnInfo(kv.key, value);
    if (continued && multi_pending_ && kv.key == multi_key_) {
      const std::size_t room = kMaxInfoBytes - multi_value_.size();
      multi_value_.append(value, 0, value.size() < room ? value.size() : room);
      return;
    }
    FlushMultiInfo();
    multi_pending_ = true;
    multi_key_ = kv.key;
    multi_value_.assign(value, 0, value.size() < kMaxInfoBytes ? value.size() : kMaxInfoBytes);
  }

  void FlushMultiInfo() {
    if (!multi_pending_) return;
    multi_pending_ = false;
    sink_.OnInfo(multi_key_, multi_value_);
  }

  void Param(const std::uint8_t* b, std::uint16_t n, std::uint64_t at) {
    KeyValue kv;
    if (!SplitKey(b, n, &kv)) return Bad(at, "broken parameter message");
    const BasicType* basic = FindBasic(kv.type);
    if (basic == nullptr || (basic->kind != Kind::kI32 && basic->kind != Kind::kF32) || kv.value_len != 4) {
      return Bad(at, "parameter '" + kv.key + "' of type '" + kv.type + "' (int32_t or float expected)");
    }
    ++report_.messages;
    sink_.OnParam(last_t_s_, kv.key, ReadScalar(kv.value, basic->kind));
  }

  void LogText(const std::uint8_t* b, std::size_t n) {
    ++report_.messages;
    const char* v = reinterpret_cast<const char*>(b);
    const void* nul = std::memchr(v, 0, n);
    sink_.OnInfo("log", std::string(v, nul ? static_cast<const char*>(nul) - v : n));
  }

  struct Pending {
    bool valid = false;
    double v[3] = {0, 0, 0};
  };

  ByteStream in_;
  FlightLogSink& sink_;
  ReadReport& report_;
  std::map<std::string, FormatDef> formats_;
  std::size_t definition_bytes_ = 0;  // text of the definitions read (a redefinition counts again)
  std::map<std::uint16_t, Subscription> subs_;
  bool seen_[static_cast<int>(Topic::kCount)] = {};
  bool mag_in_combined_ = false;
  Pending accel_[256];
  std::vector<std::uint64_t> appended_;
  std::size_t next_appended_ = 0;
  double last_t_s_ = 0;
  bool resyncing_ = false;
  bool refused_ = false;
  bool multi_pending_ = false;
  std::string multi_key_, multi_value_;
};

}  // namespace

bool ReadULog(std::FILE* in, FlightLogSink& sink, ReadReport& report) {
  Reader reader(in, sink, report);
  return reader.Run();
}

}  // namespace tn::flightlog
