// Recording format: CRC check value from the CRC-32/ISO-HDLC catalogue, the documented byte layout,
// encode/decode round trips, and the tolerant reader against damaged streams built by hand in the test.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "drivers/recording/crc32.hpp"
#include "drivers/recording/format.hpp"

namespace rec = tn::drivers::recording;

namespace {

rec::Frame ArrayFrame(std::uint64_t t_us, float base) {
  rec::Frame f;
  f.type = rec::FrameType::kAccelArray;
  f.t_us = t_us;
  f.value_count = 12;
  for (int i = 0; i < 12; ++i) f.values[i] = base + static_cast<float>(i);
  return f;
}

rec::Frame TextFrame(rec::FrameType type, std::uint64_t t_us, const char* text) {
  rec::Frame f;
  f.type = type;
  f.t_us = t_us;
  f.text_len = static_cast<std::uint8_t>(std::strlen(text));
  std::memcpy(f.text, text, f.text_len);
  return f;
}

std::vector<std::uint8_t> Encode(const std::vector<rec::Frame>& frames) {
  std::vector<std::uint8_t> out;
  std::uint8_t buf[rec::kMaxFrameSize];
  for (const auto& f : frames) {
    const std::size_t n = rec::EncodeFrame(f, buf, sizeof buf);
    EXPECT_GT(n, 0u);
    out.insert(out.end(), buf, buf + n);
  }
  return out;
}

std::vector<rec::Frame> ScanAll(const std::vector<std::uint8_t>& bytes, rec::ScanStats& stats) {
  std::vector<rec::Frame> out;
  std::size_t pos = 0;
  rec::Frame f;
  while (rec::NextFrame(bytes.data(), bytes.size(), pos, true, f, stats)) out.push_back(f);
  return out;
}

}  // namespace

TEST(Crc32, CatalogueCheckValue) {
  // CRC-32/ISO-HDLC check value from the CRC RevEng catalogue.
  const char* s = "123456789";
  EXPECT_EQ(rec::Crc32(reinterpret_cast<const std::uint8_t*>(s), 9), 0xCBF43926u);
  std::uint32_t c = rec::Crc32Update(0, reinterpret_cast<const std::uint8_t*>(s), 4);
  c = rec::Crc32Update(c, reinterpret_cast<const std::uint8_t*>(s) + 4, 5);
  EXPECT_EQ(c, 0xCBF43926u);
}

TEST(RecordingFormat, HeaderLayoutAndRoundTrip) {
  rec::FileHeader h;
  h.sensor_set = rec::kSensorAccelArray | rec::kSensorGps;
  h.array_sensor_count = 4;
  h.array_cube_side_m = 0.1f;
  h.accel_rate_hz = 200;
  h.gps_baud = 4800;
  h.calibration_id = 0xDEADBEEF;
  std::strcpy(h.description, "bench run");
  std::uint8_t buf[rec::kHeaderSize];
  ASSERT_TRUE(rec::EncodeHeader(h, buf, sizeof buf));
  // Layout as documented in docs/formats.md: magic, version 1 LE at 8, size 64 at 10, 200 Hz LE at 20.
  EXPECT_EQ(0, std::memcmp(buf, "TNREC\r\n\x1a", 8));
  EXPECT_EQ(buf[8], 1);
  EXPECT_EQ(buf[10], 64);
  EXPECT_EQ(buf[20], 200);
  EXPECT_EQ(buf[28] | (buf[29] << 8), 4800);
  EXPECT_EQ(buf[40], 4);
  rec::FileHeader back;
  ASSERT_EQ(rec::DecodeHeader(buf, sizeof buf, back), rec::HeaderError::kOk);
  EXPECT_EQ(back.sensor_set, h.sensor_set);
  EXPECT_EQ(back.array_sensor_count, 4);
  EXPECT_FLOAT_EQ(back.array_cube_side_m, 0.1f);
  EXPECT_EQ(back.calibration_id, 0xDEADBEEFu);
  EXPECT_STREQ(back.description, "bench run");
}

TEST(RecordingFormat, HeaderErrorsLeaveOutputUntouched) {
  rec::FileHeader h;
  std::uint8_t buf[rec::kHeaderSize];
  ASSERT_TRUE(rec::EncodeHeader(h, buf, sizeof buf));
  rec::FileHeader out;
  out.gps_baud = 1234;
  EXPECT_EQ(rec::DecodeHeader(buf, 63, out), rec::HeaderError::kTooShort);
  std::uint8_t bad[rec::kHeaderSize];
  std::memcpy(bad, buf, sizeof bad);
  bad[0] = 'X';
  EXPECT_EQ(rec::DecodeHeader(bad, sizeof bad, out), rec::HeaderError::kBadMagic);
  std::memcpy(bad, buf, sizeof bad);
  bad[8] = 2;
  EXPECT_EQ(rec::DecodeHeader(bad, sizeof bad, out), rec::HeaderError::kUnsupportedVersion);
  std::memcpy(bad, buf, sizeof bad);
  bad[30] ^= 0x10;
  EXPECT_EQ(rec::DecodeHeader(bad, sizeof bad, out), rec::HeaderError::kBadCrc);
  EXPECT_EQ(out.gps_baud, 1234u);
}

TEST(RecordingFormat, FrameRoundTripAllShapes) {
  std::vector<rec::Frame> frames;
  frames.push_back(ArrayFrame(5000, 1.5f));
  rec::Frame g;
  g.type = rec::FrameType::kGyro;
  g.t_us = 5001;
  g.value_count = 3;
  g.values[0] = 0.1f;
  g.values[1] = -0.2f;
  g.values[2] = NAN;  // non-finite values travel unchanged; consumers validate them
  frames.push_back(g);
  rec::Frame hum;
  hum.type = rec::FrameType::kHumidity;
  hum.t_us = 1ull << 40;
  hum.value_count = 2;
  hum.values[0] = 21.5f;
  hum.values[1] = 45.0f;
  frames.push_back(hum);
  frames.push_back(TextFrame(rec::FrameType::kGpsNmea, (1ull << 40) + 1,
                             "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47"));
  const auto bytes = Encode(frames);
  rec::ScanStats stats;
  const auto back = ScanAll(bytes, stats);
  ASSERT_EQ(back.size(), frames.size());
  EXPECT_EQ(stats.frames_ok, 4u);
  EXPECT_EQ(stats.bytes_skipped, 0u);
  EXPECT_EQ(back[0].value_count, 12);
  EXPECT_FLOAT_EQ(back[0].values[11], 12.5f);
  EXPECT_TRUE(std::isnan(back[1].values[2]));
  EXPECT_EQ(back[2].t_us, 1ull << 40);
  ASSERT_EQ(back[3].text_len, frames[3].text_len);
  EXPECT_EQ(0, std::memcmp(back[3].text, frames[3].text, back[3].text_len));
  // A frame on the wire: 12-byte head + payload + 4-byte CRC.
  EXPECT_EQ(bytes.size(), (12 + 48 + 4) + (12 + 12 + 4) + (12 + 8 + 4) + (12 + frames[3].text_len + 4u));
  EXPECT_EQ(bytes[0], 0xA5);
  EXPECT_EQ(bytes[1], 0x5A);
  EXPECT_EQ(bytes[2], 1);   // type accel_array
  EXPECT_EQ(bytes[3], 48);  // payload length
  EXPECT_EQ(bytes[4] | (bytes[5] << 8), 5000);
}

TEST(RecordingFormat, EncodeRejectsInvalidFrames) {
  std::uint8_t buf[rec::kMaxFrameSize];
  rec::Frame f = ArrayFrame(0, 0.0f);
  f.value_count = 10;  // not a multiple of 3
  EXPECT_EQ(rec::EncodeFrame(f, buf, sizeof buf), 0u);
  f = ArrayFrame(0, 0.0f);
  EXPECT_EQ(rec::EncodeFrame(f, buf, 20), 0u);  // buffer too small
  rec::Frame t = TextFrame(rec::FrameType::kEvent, 0, "");
  EXPECT_EQ(rec::EncodeFrame(t, buf, sizeof buf), 0u);
  rec::Frame m;
  m.type = rec::FrameType::kMag;
  m.value_count = 2;
  EXPECT_EQ(rec::EncodeFrame(m, buf, sizeof buf), 0u);
  rec::Frame bad_type;
  bad_type.type = static_cast<rec::FrameType>(42);
  bad_type.text_len = 1;
  EXPECT_EQ(rec::EncodeFrame(bad_type, buf, sizeof buf), 0u);
}

TEST(RecordingFormat, ReaderSkipsAndCountsDamage) {
  std::vector<rec::Frame> frames;
  for (int i = 0; i < 10; ++i) frames.push_back(ArrayFrame(5000u * static_cast<unsigned>(i), float(i)));
  auto bytes = Encode(frames);
  const std::size_t frame_size = 12 + 48 + 4;
  // GIVEN a payload bit flipped in frame 2, garbage with a false sync and an impossible length before frame
  // 5, and the last frame cut short
  bytes[2 * frame_size + 20] ^= 0x04;
  const std::vector<std::uint8_t> garbage = {0x00, 0xA5, 0x5A, 0x01, 0xFF, 0x13, 0x37};
  bytes.insert(bytes.begin() + 5 * static_cast<long>(frame_size), garbage.begin(), garbage.end());
  bytes.resize(bytes.size() - 10);
  // WHEN scanned
  rec::ScanStats stats;
  const auto back = ScanAll(bytes, stats);
  // THEN frames 0, 1, 3..8 survive intact and each kind of damage is counted once
  ASSERT_EQ(back.size(), 8u);
  const int expected_ids[] = {0, 1, 3, 4, 5, 6, 7, 8};
  for (std::size_t k = 0; k < back.size(); ++k) {
    EXPECT_EQ(back[k].t_us, 5000u * static_cast<unsigned>(expected_ids[k]));
    EXPECT_FLOAT_EQ(back[k].values[0], static_cast<float>(expected_ids[k]));
  }
  EXPECT_EQ(stats.crc_errors, 1u);
  EXPECT_EQ(stats.bad_length, 1u);
  EXPECT_EQ(stats.truncated, 1u);
  EXPECT_EQ(stats.frames_ok, 8u);
  EXPECT_EQ(stats.bytes_skipped, frame_size + garbage.size() + (frame_size - 10));
}

TEST(RecordingFormat, StreamingReaderWaitsForMoreBytes) {
  const auto bytes = Encode({ArrayFrame(1, 0.0f), ArrayFrame(2, 1.0f)});
  rec::ScanStats stats;
  rec::Frame f;
  std::size_t pos = 0;
  // Only part of the second frame has arrived: not final, so it is neither returned nor counted.
  const std::size_t partial = bytes.size() - 5;
  ASSERT_TRUE(rec::NextFrame(bytes.data(), partial, pos, false, f, stats));
  EXPECT_FALSE(rec::NextFrame(bytes.data(), partial, pos, false, f, stats));
  EXPECT_EQ(stats.truncated, 0u);
  ASSERT_TRUE(rec::NextFrame(bytes.data(), bytes.size(), pos, false, f, stats));
  EXPECT_EQ(f.t_us, 2u);
}

TEST(RecordingFormat, RandomGarbageNeverYieldsFramesOrCrashes) {
  // 64 KB of pseudo-random bytes (xorshift): the chance of a false frame passing CRC-32 is ~2^-32 per sync.
  std::vector<std::uint8_t> junk(65536);
  std::uint32_t x = 2463534242u;
  for (auto& b : junk) {
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    b = static_cast<std::uint8_t>(x);
  }
  rec::ScanStats stats;
  const auto back = ScanAll(junk, stats);
  EXPECT_TRUE(back.empty());
  EXPECT_EQ(stats.bytes_skipped, junk.size());
}
