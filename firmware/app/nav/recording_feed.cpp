#include "firmware/app/nav/recording_feed.hpp"

#include <cmath>
#include <cstring>

namespace tn::app::nav {

using drivers::recording::Frame;
using drivers::recording::FrameType;

int FeedStreamIndex(FrameType type) {
  switch (type) {
    case FrameType::kAccelArray:
      return 0;
    case FrameType::kGyro:
      return 1;
    case FrameType::kAccelTriad:
      return 2;
    case FrameType::kMag:
      return 3;
    case FrameType::kAir:
      return 4;
    case FrameType::kHumidity:
      return 5;
    case FrameType::kImuTemp:
      return 6;
    case FrameType::kGpsNmea:
      return 7;
    case FrameType::kEvent:
      return -1;
  }
  return -1;
}

// ---- RecordingFeed: frames -> samples
// ------------------------------------------------------------------------

const Frame* RecordingFeed::Take(FrameType type, std::uint64_t now_us) {
  const Frame* f = Due(type, now_us);
  if (f == nullptr) return nullptr;
  taken_ = *f;
  Consume(type);
  return &taken_;
}

bool RecordingFeed::Match(FrameType type, std::uint64_t t_us, Frame& out) {
  bool found = false;
  while (const Frame* f = Due(type, t_us)) {
    out = *f;
    Consume(type);
    found = true;
  }
  return found;
}

bool RecordingFeed::ReadInertial(std::uint64_t now_us, InertialFrame& out) {
  const Frame* a = Take(FrameType::kAccelArray, now_us);
  // An array frame of other than 4 sensors cannot feed AccelArrayDecoder<float, 4>: skip it (the host replay
  // rejects such a recording at load, the streamed one cannot see it before it arrives).
  while (a != nullptr && a->value_count != 12) a = Take(FrameType::kAccelArray, now_us);
  if (a == nullptr) return false;
  out = InertialFrame{};
  out.t_us = a->t_us;
  out.has_array = true;
  for (int i = 0; i < 4; ++i) {
    for (int k = 0; k < 3; ++k) out.array_mps2[i][k] = a->values[3 * i + k];
  }
  // The gyro and triad sample of the same instant (the latest at or before the array sample).
  Frame m;
  if (Match(FrameType::kGyro, out.t_us, m)) {
    out.has_gyro = true;
    for (int k = 0; k < 3; ++k) out.gyro_radps[k] = m.values[k];
  }
  if (Match(FrameType::kAccelTriad, out.t_us, m)) {
    out.has_triad = true;
    for (int k = 0; k < 3; ++k) out.triad_mps2[k] = m.values[k];
  }
  return true;
}

bool RecordingFeed::ReadMag(std::uint64_t now_us, MagFrame& out) {
  const Frame* f = Take(FrameType::kMag, now_us);
  if (f == nullptr) return false;
  out.t_us = f->t_us;
  for (int k = 0; k < 3; ++k) out.mag_sensor_nt[k] = f->values[k];
  return true;
}

std::size_t RecordingFeed::ReadNmea(std::uint64_t now_us, char* line, std::size_t cap, std::uint64_t& t_us) {
  if (cap == 0) return 0;
  const Frame* f = Take(FrameType::kGpsNmea, now_us);
  if (f == nullptr) return 0;
  const std::size_t n = f->text_len < cap ? f->text_len : cap;
  std::memcpy(line, f->text, n);
  t_us = f->t_us;
  return n;
}

bool RecordingFeed::ReadAir(std::uint64_t now_us, AirFrame& out) {
  const Frame* f = Take(FrameType::kAir, now_us);
  if (f == nullptr) return false;
  out.t_us = f->t_us;
  out.static_pa = f->values[0];
  out.diff_pa = f->values[1];
  out.static_temp_c = f->values[2];
  return true;
}

bool RecordingFeed::ReadHumidity(std::uint64_t now_us, HumidityFrame& out) {
  const Frame* f = Take(FrameType::kHumidity, now_us);
  if (f == nullptr) return false;
  out.t_us = f->t_us;
  out.air_temp_c = f->values[0];
  out.rh_pct = f->values[1];
  return true;
}

bool RecordingFeed::ReadImuTemp(std::uint64_t now_us, float& temp_c) {
  const Frame* f = Take(FrameType::kImuTemp, now_us);
  if (f == nullptr) return false;
  temp_c = f->values[0];
  return true;
}

// ---- StreamedRecordingFeed
// ------------------------------------------------------------------------------------

Status StreamedRecordingFeed::Open(ByteSource& src, const char*& error) {
  src_ = &src;
  len_ = pos_ = 0;
  eof_ = has_pending_ = false;
  scan_ = drivers::recording::ScanStats{};
  stats_ = StreamStats{};
  last_us_ = 0;
  for (Queue& q : queue_) q = Queue{};
  // The header: exactly kHeaderSize bytes at the start.
  while (len_ < drivers::recording::kHeaderSize) {
    const std::size_t n = src.Read(block_ + len_, drivers::recording::kHeaderSize - len_);
    if (n == 0) break;
    len_ += n;
  }
  const drivers::recording::HeaderError he = drivers::recording::DecodeHeader(block_, len_, header_);
  if (he != drivers::recording::HeaderError::kOk) {
    error = drivers::recording::ToString(he);
    return Status::kDataLoss;
  }
  len_ = pos_ = 0;
  if (header_.array_sensor_count != 4 || (header_.sensor_set & drivers::recording::kSensorAccelArray) == 0) {
    error = "accelerometer array must have 4 sensors (the decoder is AccelArrayDecoder<float, 4>)";
    return Status::kDataLoss;
  }
  if ((header_.sensor_set & drivers::recording::kSensorGyro) == 0) {
    error = "recording has no rate-gyro frames";
    return Status::kDataLoss;
  }
  if (!(header_.array_cube_side_m > 0.0f) || !std::isfinite(header_.array_cube_side_m)) {
    error = "recording header has no array cube side";
    return Status::kDataLoss;
  }
  config_.array_cube_side_m = header_.array_cube_side_m;
  config_.start_unix_s = header_.start_unix_s;
  return Status::kOk;
}

bool StreamedRecordingFeed::Fetch() {
  if (src_ == nullptr) return false;
  for (;;) {
    if (drivers::recording::NextFrame(block_, len_, pos_, eof_, pending_, scan_)) return true;
    if (eof_) return false;
    // Keep the unread tail (a partial frame), refill behind it.
    const std::size_t keep = len_ - pos_;
    std::memmove(block_, block_ + pos_, keep);
    len_ = keep;
    pos_ = 0;
    const std::size_t n = src_->Read(block_ + len_, kBlockBytes - len_);
    if (n == 0) eof_ = true;
    len_ += n;
  }
}

std::size_t StreamedRecordingFeed::Depth(int stream) const {
  return stream == kFeedStreamCount - 1 ? kNmeaDepth : kQueueDepth;
}

void StreamedRecordingFeed::Store(int stream, std::size_t i, const Frame& f) {
  if (stream == kFeedStreamCount - 1) {
    TextSlot& t = nmea_[i];
    t.t_us = f.t_us;
    t.text_len = f.text_len;
    std::memcpy(t.text, f.text, f.text_len);
    return;
  }
  NumericSlot& n = numeric_[stream][i];
  n.t_us = f.t_us;
  // An array of other than 4 sensors keeps its count (the feed skips it) but not its values.
  n.value_count = f.value_count;
  const std::size_t keep = f.value_count < 12 ? f.value_count : 12;
  for (std::size_t k = 0; k < keep; ++k) n.values[k] = f.values[k];
}

const Frame& StreamedRecordingFeed::Load(int stream, std::size_t i) {
  if (stream == kFeedStreamCount - 1) {
    const TextSlot& t = nmea_[i];
    current_.type = FrameType::kGpsNmea;
    current_.t_us = t.t_us;
    current_.value_count = 0;
    current_.text_len = t.text_len;
    std::memcpy(current_.text, t.text, t.text_len);
    return current_;
  }
  static constexpr FrameType kTypes[kFeedStreamCount - 1] = {
      FrameType::kAccelArray, FrameType::kGyro,     FrameType::kAccelTriad, FrameType::kMag,
      FrameType::kAir,        FrameType::kHumidity, FrameType::kImuTemp};
  const NumericSlot& n = numeric_[stream][i];
  current_.type = kTypes[stream];
  current_.t_us = n.t_us;
  current_.text_len = 0;
  current_.value_count = n.value_count;
  const std::size_t keep = n.value_count < 12 ? n.value_count : 12;
  for (std::size_t k = 0; k < keep; ++k) current_.values[k] = n.values[k];
  return current_;
}

void StreamedRecordingFeed::Fill(std::uint64_t now_us) {
  for (;;) {
    if (!has_pending_) {
      if (!Fetch()) return;
      has_pending_ = true;
      if (pending_.t_us > last_us_) last_us_ = pending_.t_us;
    }
    if (pending_.t_us > now_us) return;  // the look-ahead frame is not due yet
    has_pending_ = false;
    const int s = FeedStreamIndex(pending_.type);
    if (s < 0) {
      ++stats_.events;
      continue;
    }
    Queue& q = queue_[s];
    const std::size_t depth = Depth(s);
    if (q.count == depth) {  // the application fell behind: drop the oldest frame of this type
      q.head = (q.head + 1) % depth;
      --q.count;
      ++stats_.dropped;
    }
    Store(s, (q.head + q.count) % depth, pending_);
    ++q.count;
    ++stats_.served;
  }
}

const Frame* StreamedRecordingFeed::Due(FrameType type, std::uint64_t now_us) {
  const int s = FeedStreamIndex(type);
  if (s < 0) return nullptr;
  Fill(now_us);
  const Queue& q = queue_[s];
  if (q.count == 0) return nullptr;
  const std::uint64_t t_us = s == kFeedStreamCount - 1 ? nmea_[q.head].t_us : numeric_[s][q.head].t_us;
  return t_us <= now_us ? &Load(s, q.head) : nullptr;
}

void StreamedRecordingFeed::Consume(FrameType type) {
  const int s = FeedStreamIndex(type);
  if (s < 0 || queue_[s].count == 0) return;
  queue_[s].head = (queue_[s].head + 1) % Depth(s);
  --queue_[s].count;
}

}  // namespace tn::app::nav
