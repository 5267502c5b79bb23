#include "host_sim/replay_feed.hpp"

#include "firmware/app/nav/nav_csv.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace tn::host {
namespace {
double Deg(float rad) { return app::nav::DegreesOf(rad); }
double Heading360(float rad) { return app::nav::Heading360Deg(rad); }
}  // namespace

bool ReplayFeed::Load(const Recording& rec, std::string& error) {
  *this = ReplayFeed{};
  for (const recording::Frame& f : rec.frames) {
    const int s = app::nav::FeedStreamIndex(f.type);
    if (s >= 0) streams_[s].frames.push_back(f);
    end_us_ = std::max(end_us_, f.t_us);
  }
  const Stream& array = streams_[app::nav::FeedStreamIndex(recording::FrameType::kAccelArray)];
  if (array.frames.empty()) {
    error = "recording has no accelerometer-array frames";
    return false;
  }
  if (streams_[app::nav::FeedStreamIndex(recording::FrameType::kGyro)].frames.empty()) {
    error = "recording has no rate-gyro frames";
    return false;
  }
  for (const recording::Frame& f : array.frames) {
    if (f.value_count != 12) {
      error = "accelerometer array must have 4 sensors (the decoder is AccelArrayDecoder<float, 4>)";
      return false;
    }
  }
  const float side = rec.header.array_cube_side_m;
  if (!(side > 0.0f) || !std::isfinite(side)) {
    error = "recording header has no array cube side";
    return false;
  }
  // Frames are in time order after a clean write; a tolerant read may keep reversals: sort each stream.
  for (Stream& s : streams_) {
    std::stable_sort(s.frames.begin(), s.frames.end(),
                     [](const recording::Frame& a, const recording::Frame& b) { return a.t_us < b.t_us; });
  }
  config_.array_cube_side_m = side;
  config_.start_unix_s = rec.header.start_unix_s;
  return true;
}

std::size_t ReplayFeed::Remaining() const {
  std::size_t n = 0;
  for (const Stream& s : streams_) n += s.frames.size() - s.next;
  return n;
}

const recording::Frame* ReplayFeed::Due(recording::FrameType type, std::uint64_t now_us) {
  const int i = app::nav::FeedStreamIndex(type);
  if (i < 0) return nullptr;
  const Stream& s = streams_[i];
  if (s.next >= s.frames.size() || s.frames[s.next].t_us > now_us) return nullptr;
  return &s.frames[s.next];
}

void ReplayFeed::Consume(recording::FrameType type) {
  const int i = app::nav::FeedStreamIndex(type);
  if (i >= 0 && streams_[i].next < streams_[i].frames.size()) ++streams_[i].next;
}

bool LoadReplayFile(const std::string& path, ReplayFeed& feed, std::string& error, unsigned& damaged_frames) {
  Recording rec;
  damaged_frames = 0;
  if (!ReadRecordingFile(path, rec, error) || !feed.Load(rec, error)) return false;
  damaged_frames = rec.stats.crc_errors + rec.stats.bad_length + rec.stats.truncated + rec.stats.unknown_type;
  return true;
}

void WriteNavCsvHeader(std::FILE* f) { std::fputs(app::nav::NavCsvHeader(), f); }

void WriteNavCsvRow(std::FILE* f, double t_s, const app::nav::NavState& s) {
  app::FixedTextOut<512> row;
  app::nav::WriteNavCsvRow(row, t_s, s);
  std::fputs(row.c_str(), f);
}

std::string NavCounts(const app::nav::NavState& s) {
  app::FixedTextOut<512> line;
  app::nav::WriteNavCounts(line, s);
  return line.c_str();
}

std::string WhereItWas(double t_s, const app::nav::NavState& s) {
  char b[320];
  std::snprintf(b, sizeof b,
                "where it was: t_s=%.3f aligned=%d lat_deg=%.7f lon_deg=%.7f alt_m=%.2f heading_deg=%.2f "
                "true_heading_deg=%.2f speed_mps=%.2f gps_fix=%u gps_corrections=%u tas_mps=%.2f "
                "pressure_alt_m=%.1f",
                t_s, s.aligned ? 1 : 0, Deg(s.lat_rad), Deg(s.lon_rad), static_cast<double>(s.alt_m),
                Heading360(s.yaw_rad), s.heading_valid ? Heading360(s.true_heading_rad) : -1.0,
                std::hypot(static_cast<double>(s.vel_ned_mps[0]), static_cast<double>(s.vel_ned_mps[1])),
                static_cast<unsigned>(s.gps_mode), static_cast<unsigned>(s.gps_corrections),
                static_cast<double>(s.tas_mps), static_cast<double>(s.pressure_alt_m));
  return b;
}

}  // namespace tn::host
