#include "drivers/recording/format.hpp"

#include <cstring>

#include "drivers/common/little_endian.hpp"
#include "drivers/recording/crc32.hpp"

namespace tn::drivers::recording {
namespace {

using drivers::GetLe16;
using drivers::GetLe32;
using drivers::GetLe64;
using drivers::GetLeF32;
using drivers::PutLe16;
using drivers::PutLe32;
using drivers::PutLe64;
using drivers::PutLeF32;

bool IsTextType(FrameType t) { return t == FrameType::kGpsNmea || t == FrameType::kEvent; }

}  // namespace

std::size_t FixedPayloadSize(FrameType type) {
  switch (type) {
    case FrameType::kGyro:
    case FrameType::kAccelTriad:
    case FrameType::kMag:
    case FrameType::kAir:
      return 12;
    case FrameType::kHumidity:
      return 8;
    case FrameType::kImuTemp:
      return 4;
    case FrameType::kAccelArray:
    case FrameType::kGpsNmea:
    case FrameType::kEvent:
      return 0;
  }
  return 0;
}

bool IsKnownType(std::uint8_t type) { return type >= 1 && type <= 9; }

const char* TypeName(FrameType type) {
  switch (type) {
    case FrameType::kAccelArray:
      return "accel_array";
    case FrameType::kGyro:
      return "gyro";
    case FrameType::kAccelTriad:
      return "accel";
    case FrameType::kMag:
      return "mag";
    case FrameType::kGpsNmea:
      return "nmea";
    case FrameType::kAir:
      return "air";
    case FrameType::kHumidity:
      return "humidity";
    case FrameType::kImuTemp:
      return "imu_temp";
    case FrameType::kEvent:
      return "event";
  }
  return "unknown";
}

const char* ToString(HeaderError e) {
  switch (e) {
    case HeaderError::kOk:
      return "ok";
    case HeaderError::kTooShort:
      return "file shorter than the 64-byte header";
    case HeaderError::kBadMagic:
      return "not a tetranav recording (bad magic)";
    case HeaderError::kUnsupportedVersion:
      return "unsupported format version";
    case HeaderError::kBadCrc:
      return "header CRC mismatch";
    case HeaderError::kBadField:
      return "header field out of range";
  }
  return "unknown";
}

bool EncodeHeader(const FileHeader& h, std::uint8_t* out, std::size_t cap) {
  if (out == nullptr || cap < kHeaderSize) return false;
  std::memset(out, 0, kHeaderSize);
  std::memcpy(out, kMagic, sizeof kMagic);
  PutLe16(out + 8, h.version);
  PutLe16(out + 10, static_cast<std::uint16_t>(kHeaderSize));
  PutLe32(out + 12, h.sensor_set);
  PutLeF32(out + 16, h.array_cube_side_m);
  PutLe16(out + 20, h.accel_rate_hz);
  PutLe16(out + 22, h.gyro_rate_hz);
  PutLe16(out + 24, h.mag_rate_hz);
  PutLe16(out + 26, h.air_rate_hz);
  PutLe32(out + 28, h.gps_baud);
  PutLe32(out + 32, h.calibration_id);
  PutLe32(out + 36, h.start_unix_s);
  out[40] = h.array_sensor_count;
  std::memcpy(out + 41, h.description, kDescriptionSize - 1);  // keep one NUL
  PutLe32(out + 60, Crc32(out, 60));
  return true;
}

HeaderError DecodeHeader(const std::uint8_t* data, std::size_t len, FileHeader& h) {
  if (data == nullptr || len < kHeaderSize) return HeaderError::kTooShort;
  if (std::memcmp(data, kMagic, sizeof kMagic) != 0) return HeaderError::kBadMagic;
  if (GetLe16(data + 8) != kFormatVersion) return HeaderError::kUnsupportedVersion;
  if (GetLe32(data + 60) != Crc32(data, 60)) return HeaderError::kBadCrc;
  FileHeader t;
  t.version = GetLe16(data + 8);
  if (GetLe16(data + 10) != kHeaderSize) return HeaderError::kBadField;
  t.sensor_set = GetLe32(data + 12);
  t.array_cube_side_m = GetLeF32(data + 16);
  t.accel_rate_hz = GetLe16(data + 20);
  t.gyro_rate_hz = GetLe16(data + 22);
  t.mag_rate_hz = GetLe16(data + 24);
  t.air_rate_hz = GetLe16(data + 26);
  t.gps_baud = GetLe32(data + 28);
  t.calibration_id = GetLe32(data + 32);
  t.start_unix_s = GetLe32(data + 36);
  t.array_sensor_count = data[40];
  std::memcpy(t.description, data + 41, kDescriptionSize - 1);
  t.description[kDescriptionSize - 1] = '\0';
  const bool side_ok = t.array_cube_side_m >= 0.0f && t.array_cube_side_m < 10.0f;  // also rejects NaN
  if (!side_ok || t.array_sensor_count > kMaxArraySensors) return HeaderError::kBadField;
  h = t;
  return HeaderError::kOk;
}

int MagicDistance(const std::uint8_t* data) {
  int d = 0;
  for (std::size_t i = 0; i < sizeof kMagic; ++i) {
    for (std::uint8_t x = static_cast<std::uint8_t>(data[i] ^ kMagic[i]); x != 0; x = x & (x - 1)) ++d;
  }
  return d;
}

int RepairHeader(std::uint8_t* data) {
  constexpr std::size_t kMsgBits = 60 * 8;
  constexpr std::size_t kBits = kHeaderSize * 8;
  const std::uint32_t syndrome = Crc32(data, 60) ^ GetLe32(data + 60);
  if (syndrome == 0) return 0;
  // The CRC is affine in the message, so flipping message bit k changes it by a constant delta[k]; flipping
  // bit b of the stored CRC changes the syndrome by 1 << b.
  std::uint32_t delta[kBits];
  std::uint8_t zero[60] = {};
  const std::uint32_t crc0 = Crc32(zero, sizeof zero);
  for (std::size_t k = 0; k < kMsgBits; ++k) {
    zero[k / 8] = static_cast<std::uint8_t>(1u << (k % 8));
    delta[k] = Crc32(zero, sizeof zero) ^ crc0;
    zero[k / 8] = 0;
  }
  for (std::size_t b = 0; b < 32; ++b) delta[kMsgBits + b] = 1u << b;
  std::size_t found_i = 0, found_j = 0;
  int singles = 0, pairs = 0;
  for (std::size_t i = 0; i < kBits; ++i) {
    if (delta[i] == syndrome) {
      ++singles;
      found_i = i;
    }
  }
  if (singles == 0) {
    for (std::size_t i = 0; i < kBits; ++i) {
      for (std::size_t j = i + 1; j < kBits; ++j) {
        if ((delta[i] ^ delta[j]) == syndrome) {
          ++pairs;
          found_i = i;
          found_j = j;
        }
      }
    }
  }
  if (!(singles == 1 || (singles == 0 && pairs == 1))) return 0;
  std::uint8_t fixed[kHeaderSize];
  std::memcpy(fixed, data, kHeaderSize);
  fixed[found_i / 8] = static_cast<std::uint8_t>(fixed[found_i / 8] ^ (1u << (found_i % 8)));
  if (singles == 0)
    fixed[found_j / 8] = static_cast<std::uint8_t>(fixed[found_j / 8] ^ (1u << (found_j % 8)));
  FileHeader h;
  if (DecodeHeader(fixed, kHeaderSize, h) != HeaderError::kOk) return 0;
  std::memcpy(data, fixed, kHeaderSize);
  return singles == 1 ? 1 : 2;
}

std::size_t EncodeFrame(const Frame& f, std::uint8_t* out, std::size_t cap) {
  if (out == nullptr || !IsKnownType(static_cast<std::uint8_t>(f.type))) return 0;
  std::size_t payload = 0;
  if (IsTextType(f.type)) {
    if (f.text_len == 0 || f.text_len > kMaxPayload) return 0;
    payload = f.text_len;
  } else if (f.type == FrameType::kAccelArray) {
    if (f.value_count == 0 || f.value_count % 3 != 0 || f.value_count > kMaxArraySensors * 3) return 0;
    payload = 4u * f.value_count;
  } else {
    payload = FixedPayloadSize(f.type);
    if (f.value_count * 4u != payload) return 0;
  }
  const std::size_t total = kFrameHeadSize + payload + kFrameCrcSize;
  if (cap < total) return 0;
  out[0] = kSync0;
  out[1] = kSync1;
  out[2] = static_cast<std::uint8_t>(f.type);
  out[3] = static_cast<std::uint8_t>(payload);
  PutLe64(out + 4, f.t_us);
  if (IsTextType(f.type)) {
    std::memcpy(out + kFrameHeadSize, f.text, payload);
  } else {
    for (std::size_t i = 0; i < f.value_count; ++i) PutLeF32(out + kFrameHeadSize + 4 * i, f.values[i]);
  }
  PutLe32(out + kFrameHeadSize + payload, Crc32(out + 2, kFrameHeadSize - 2 + payload));
  return total;
}

bool NextFrame(const std::uint8_t* data, std::size_t len, std::size_t& pos, bool final_block, Frame& out,
               ScanStats& stats) {
  if (data == nullptr) return false;
  while (pos < len) {
    const std::size_t avail = len - pos;
    if (data[pos] == kMagic[0] &&
        std::memcmp(data + pos, kMagic, avail < sizeof kMagic ? avail : sizeof kMagic) == 0) {
      if (avail < kHeaderSize && !final_block) return false;  // wait for the rest of a possible header
      FileHeader h;
      if (DecodeHeader(data + pos, len - pos, h) == HeaderError::kOk) {
        ++stats.headers;
        stats.header_pending = true;
        pos += kHeaderSize;
        stats.bytes_skipped += kHeaderSize;
        continue;
      }
    }
    if (data[pos] != kSync0 || (pos + 1 < len && data[pos + 1] != kSync1)) {
      ++pos;
      ++stats.bytes_skipped;
      continue;
    }
    if (len - pos < kFrameHeadSize) {
      if (final_block) {
        ++stats.truncated;
        stats.bytes_skipped += len - pos;
        pos = len;
      }
      return false;
    }
    const std::size_t payload = data[pos + 3];
    if (payload == 0 || payload > kMaxPayload) {
      ++stats.bad_length;
      ++pos;
      ++stats.bytes_skipped;
      continue;
    }
    const std::size_t total = kFrameHeadSize + payload + kFrameCrcSize;
    if (len - pos < total) {
      if (final_block) {
        ++stats.truncated;
        stats.bytes_skipped += len - pos;
        pos = len;
      }
      return false;
    }
    const std::uint8_t* p = data + pos;
    if (GetLe32(p + kFrameHeadSize + payload) != Crc32(p + 2, kFrameHeadSize - 2 + payload)) {
      ++stats.crc_errors;
      ++pos;
      ++stats.bytes_skipped;
      continue;
    }
    const std::uint8_t type = p[2];
    if (!IsKnownType(type)) {
      ++stats.unknown_type;
      pos += total;
      stats.bytes_skipped += total;
      continue;
    }
    const FrameType ft = static_cast<FrameType>(type);
    bool shape_ok = true;
    if (IsTextType(ft)) {
      out.text_len = static_cast<std::uint8_t>(payload);
      std::memcpy(out.text, p + kFrameHeadSize, payload);
      out.value_count = 0;
    } else {
      const std::size_t fixed = FixedPayloadSize(ft);
      if (ft == FrameType::kAccelArray) {
        shape_ok = payload % 12 == 0 && payload / 4 <= kMaxArraySensors * 3;
      } else {
        shape_ok = payload == fixed;
      }
      if (shape_ok) {
        out.value_count = static_cast<std::uint8_t>(payload / 4);
        for (std::size_t i = 0; i < out.value_count; ++i)
          out.values[i] = GetLeF32(p + kFrameHeadSize + 4 * i);
        out.text_len = 0;
      }
    }
    if (!shape_ok) {  // CRC-valid but a payload size this version forbids: a writer bug, skip it whole
      ++stats.bad_length;
      pos += total;
      stats.bytes_skipped += total;
      continue;
    }
    out.type = ft;
    out.t_us = GetLe64(p + 4);
    if (stats.frames_ok > 0 && out.t_us < stats.last_t_us) ++stats.time_reversals;
    const std::uint16_t bit = static_cast<std::uint16_t>(1u << type);
    if (stats.header_pending) stats.seen_types = 0;  // after a further header the streams start afresh
    const bool stream_back = (stats.seen_types & bit) != 0 && out.t_us < stats.last_t_by_type_us[type];
    if (stream_back) ++stats.stream_reversals;
    if (stats.segments == 0 || stats.header_pending || stream_back) {
      ++stats.segments;
      stats.seen_types = 0;  // a new recording: its streams start afresh
      stats.header_pending = false;
    }
    stats.seen_types = static_cast<std::uint16_t>(stats.seen_types | bit);
    stats.last_t_by_type_us[type] = out.t_us;
    stats.last_t_us = out.t_us;
    ++stats.frames_ok;
    pos += total;
    return true;
  }
  return false;
}

}  // namespace tn::drivers::recording
