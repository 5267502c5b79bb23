// tetranav recorded sensor stream, format version 1 (docs/formats.md is the normative description).
//
// A recording is one FileHeader followed by frames. All integers and floats are little-endian; floats are
// IEEE-754 binary32 in SI units (the unit of each field is in its name). Every frame carries its own CRC-32,
// so a reader can skip a damaged frame and resynchronise on the next sync pattern.
//
// This code is pure (no I/O, no heap) so the firmware uses it to record and the host to read and convert.
#pragma once

#include <cstddef>
#include <cstdint>

namespace tn::drivers::recording {

inline constexpr std::uint8_t kMagic[8] = {'T', 'N', 'R', 'E', 'C', 0x0D, 0x0A, 0x1A};
inline constexpr std::uint16_t kFormatVersion = 1;
inline constexpr std::size_t kHeaderSize = 64;
inline constexpr std::size_t kDescriptionSize = 20;

/// Which sensors a recording contains (FileHeader::sensor_set bits).
enum SensorBit : std::uint32_t {
  kSensorAccelArray = 1u << 0,  ///< gyro-free array: N triaxial accelerometers (H48C)
  kSensorGyro = 1u << 1,        ///< three single-axis rate gyros (LISY300)
  kSensorAccelTriad = 1u << 2,  ///< the 6DOF IMU's accelerometer triad
  kSensorMag = 1u << 3,         ///< 3-axis magnetometer (HMC5883L)
  kSensorGps = 1u << 4,         ///< NMEA 0183 sentences from the GPS receiver
  kSensorAir = 1u << 5,         ///< static and differential pressure (SCP1000, MPXV7002DP)
  kSensorHumidity = 1u << 6,    ///< air temperature and humidity (SHT11)
  kSensorImuTemp = 1u << 7,     ///< IMU block temperature (DS1620)
};

struct FileHeader {
  std::uint16_t version = kFormatVersion;
  std::uint32_t sensor_set = 0;             ///< SensorBit mask
  std::uint8_t array_sensor_count = 0;      ///< accelerometers in the array (0 without an array)
  float array_cube_side_m = 0.0f;           ///< side of the cube the tetrahedral array is inscribed in [m]
  std::uint16_t accel_rate_hz = 0;          ///< array / triad sample rate [Hz]
  std::uint16_t gyro_rate_hz = 0;           ///< rate-gyro sample rate [Hz]
  std::uint16_t mag_rate_hz = 0;            ///< magnetometer sample rate [Hz]
  std::uint16_t air_rate_hz = 0;            ///< air-data sample rate [Hz]
  std::uint32_t gps_baud = 0;               ///< GPS serial rate [baud]
  std::uint32_t calibration_id = 0;         ///< CRC-32 of the calibration record applied (0: none, raw SI)
  std::uint32_t start_unix_s = 0;           ///< UTC start time, seconds since 1970 (0: unknown)
  char description[kDescriptionSize] = {};  ///< free text, NUL padded
};

enum class FrameType : std::uint8_t {
  kAccelArray = 1,  ///< N x (x,y,z) specific force [m/s^2], sensor frames; N = payload_len / 12, 1..8
  kGyro = 2,        ///< rate about each gyro's sensitive axis [rad/s], 3 floats
  kAccelTriad = 3,  ///< specific force (x,y,z) [m/s^2], sensor frame
  kMag = 4,         ///< magnetic flux density (x,y,z) [nT], sensor frame
  kGpsNmea = 5,     ///< one NMEA sentence as received, without CR LF (ASCII, 1..kMaxPayload bytes)
  kAir = 6,         ///< static pressure [Pa], differential pressure [Pa], static-sensor temperature [C]
  kHumidity = 7,    ///< air temperature [C], relative humidity [%]
  kImuTemp = 8,     ///< IMU block temperature [C]
  kEvent = 9,       ///< free text marker (console command, note), ASCII
};

inline constexpr std::uint8_t kSync0 = 0xA5;
inline constexpr std::uint8_t kSync1 = 0x5A;
inline constexpr std::size_t kMaxPayload = 128;
inline constexpr std::size_t kMaxArraySensors = 8;
/// sync(2) + type(1) + len(1) + t_us(8)
inline constexpr std::size_t kFrameHeadSize = 12;
inline constexpr std::size_t kFrameCrcSize = 4;
inline constexpr std::size_t kMaxFrameSize = kFrameHeadSize + kMaxPayload + kFrameCrcSize;

/// One decoded frame. Numeric payloads are in `values` (count `value_count`); text payloads in `text`.
struct Frame {
  FrameType type = FrameType::kEvent;
  std::uint64_t t_us = 0;  ///< time since recording start [us]
  std::uint8_t value_count = 0;
  float values[kMaxArraySensors * 3] = {};  ///< SI values, layout per FrameType
  std::uint8_t text_len = 0;
  char text[kMaxPayload] = {};  ///< not NUL terminated; text_len bytes
};

/// Payload length a numeric frame type must have, or 0 for variable/text types.
std::size_t FixedPayloadSize(FrameType type);
/// True for the frame types this version defines.
bool IsKnownType(std::uint8_t type);
const char* TypeName(FrameType type);

enum class EncodeError : std::uint8_t { kBufferTooSmall, kBadPayload };

/// Serialises the header into exactly kHeaderSize bytes. Returns false when `cap` < kHeaderSize.
[[nodiscard]] bool EncodeHeader(const FileHeader& h, std::uint8_t* out, std::size_t cap);

enum class HeaderError : std::uint8_t { kOk, kTooShort, kBadMagic, kUnsupportedVersion, kBadCrc, kBadField };
const char* ToString(HeaderError e);
/// Parses and checks a header (magic, version, CRC, field ranges). `h` is written only on kOk.
[[nodiscard]] HeaderError DecodeHeader(const std::uint8_t* data, std::size_t len, FileHeader& h);

/// Repairs a header (exactly kHeaderSize bytes, changed in place) that fails its CRC by up to two flipped
/// bits anywhere in its 64 bytes (magic, fields or the CRC itself). CRC-32 has a Hamming distance of 5 over a
/// 480-bit message (Koopman), so an error of at most two bits has exactly one correction; the search also
/// counts the candidates and repairs only when there is exactly one. Returns the number of bits corrected
/// (1 or 2), or 0 when the header is intact or cannot be repaired (then `data` is unchanged).
[[nodiscard]] int RepairHeader(std::uint8_t* data);
/// Number of bits in which the first 8 bytes of `data` differ from kMagic (`len` >= 8).
int MagicDistance(const std::uint8_t* data);

/// Serialises a frame; returns the byte count written (0 when `cap` is too small or the frame is invalid:
/// wrong value count for its type, text longer than kMaxPayload, non-finite values are allowed and kept).
[[nodiscard]] std::size_t EncodeFrame(const Frame& f, std::uint8_t* out, std::size_t cap);

/// Counters of what a tolerant scan met.
struct ScanStats {
  std::uint32_t frames_ok = 0;
  std::uint32_t crc_errors = 0;    ///< frames whose CRC did not match (skipped)
  std::uint32_t bad_length = 0;    ///< sync followed by an impossible length (skipped)
  std::uint32_t unknown_type = 0;  ///< CRC-valid frames of a type this version does not know (skipped)
  std::uint32_t truncated = 0;     ///< a frame cut off by the end of the data
  /// Valid frames older than the previous valid frame of any type (kept). Normal in a healthy recording:
  /// the streams interleave (a GPS sentence is stamped with the fix epoch but written when it has arrived,
  /// after the 200 Hz frames of the next 100-140 ms).
  std::uint32_t time_reversals = 0;
  /// Valid frames older than the previous frame of the same type: one sensor's own clock going back, which
  /// a healthy recording never has (a restarted recording appended without a header, or a writer fault).
  std::uint32_t stream_reversals = 0;
  /// Further valid file headers met inside the data (a concatenated recording, `cat a.tnr b.tnr`); skipped.
  std::uint32_t headers = 0;
  /// Recordings met so far: 1 with the first frame, +1 after each further header and at each stream reversal.
  std::uint32_t segments = 0;
  std::uint64_t bytes_skipped = 0;  ///< bytes not part of any valid frame (headers included)
  std::uint64_t last_t_us = 0;
  std::uint64_t last_t_by_type_us[10] =
      {};  ///< per FrameType (index = type), valid when bit set in seen_types
  std::uint16_t seen_types = 0;
  bool header_pending = false;  ///< a further header was met; the next frame starts a segment
};

/// Tolerant frame scanner over a byte buffer (a whole file on the host, a block on the target).
/// Next() returns the next valid frame at or after `pos`, advancing `pos` past it; damaged frames are skipped
/// and counted in `stats`. Returns false at the end of the data (a trailing partial frame counts as truncated
/// only when `final_block` is true; otherwise `pos` stays at its start so the caller can append more bytes).
/// A complete further file header in the data is skipped whole and counted in `headers`; the next frame then
/// starts a new segment (`segments`), as does a frame whose type's time goes back (`stream_reversals`).
[[nodiscard]] bool NextFrame(const std::uint8_t* data, std::size_t len, std::size_t& pos, bool final_block,
                             Frame& out, ScanStats& stats);

}  // namespace tn::drivers::recording
