#include "host_sim/replay_feed.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>

#include "firmware/app/nav/nav_csv.hpp"
#include "math/numeric.hpp"
#include "math/units.hpp"

namespace tn::host {
namespace {
double Deg(double rad) { return math::DegFromRad(rad); }
}  // namespace

namespace {
class FileSource final : public FrameSource {
 public:
  // A regular file only: the replay reads it twice, and a FIFO would block (or be read once).
  bool Open(const std::string& path, std::string& error) { return reader_.Open(path, error, true); }
  bool Next(drivers::recording::Frame& f) override { return reader_.Next(f) == RecordingReader::kFrame; }
  std::string error() const override { return reader_.error(); }
  RecordingReader& reader() { return reader_; }

 private:
  RecordingReader reader_;
};

class MemorySource final : public FrameSource {
 public:
  explicit MemorySource(const std::vector<drivers::recording::Frame>& frames) : frames_(frames) {}
  bool Next(drivers::recording::Frame& f) override {
    if (next_ >= frames_.size()) return false;
    f = frames_[next_++];
    return true;
  }

 private:
  const std::vector<drivers::recording::Frame>& frames_;
  std::size_t next_ = 0;
};

std::string Seconds(std::uint64_t t_us) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6f s", static_cast<double>(t_us) * 1e-6);
  return b;
}
}  // namespace

void ReplayTimeCheck::Add(std::uint64_t t_us) {
  if (have_ && t_us > horizon_us_ && t_us - horizon_us_ > gap_us_) {
    gap_us_ = t_us - horizon_us_;
    gap_end_us_ = t_us;
  }
  horizon_us_ = have_ ? std::max(horizon_us_, t_us) : t_us;
  have_ = true;
}

std::string ReplayTimeCheck::Problem() const {
  char b[200];
  if (horizon_us_ > kMaxReplaySpanUs) {
    std::snprintf(b, sizeof b, "last frame at %.3f s (%.1f days): beyond the %.0f days a replay runs",
                  static_cast<double>(horizon_us_) * 1e-6, static_cast<double>(horizon_us_) * 1e-6 / 86400.0,
                  static_cast<double>(kMaxReplaySpanUs) * 1e-6 / 86400.0);
    return b;
  }
  if (gap_us_ > kMaxReplayGapUs) {
    std::snprintf(b, sizeof b,
                  "no frame for %.3f s before %.3f s (a replay allows at most %.0f s without frames)",
                  static_cast<double>(gap_us_) * 1e-6, static_cast<double>(gap_end_us_) * 1e-6,
                  static_cast<double>(kMaxReplayGapUs) * 1e-6);
    return b;
  }
  return {};
}

bool ReplayFeed::Open(const std::string& path, std::string& error) {
  FileSource first;
  if (!first.Open(path, error)) return false;
  auto replay = std::make_unique<FileSource>();
  if (!replay->Open(path, error)) return false;
  const drivers::recording::FileHeader h = first.reader().header();
  // The first pass counts segments with the reader's own statistics (further headers included).
  struct Counting final : FrameSource {
    explicit Counting(FileSource& s) : src(s) {}
    bool Next(drivers::recording::Frame& f) override {
      if (!src.Next(f)) return false;
      const drivers::recording::ScanStats& st = src.reader().stats();
      if (st.segments > 1 && where.empty()) {
        where = "byte " + std::to_string(src.reader().frame_offset()) +
                (st.headers > 0 ? ": a second file header (concatenated recordings)"
                                : ": " + std::string(drivers::recording::TypeName(f.type)) +
                                      " time goes back to " + Seconds(f.t_us) + " (a restarted recording)");
      }
      return true;
    }
    std::string error() const override { return src.error(); }
    FileSource& src;
    std::string where;
  } counting(first);
  const bool ok = Start(counting, std::move(replay), h, error);
  const drivers::recording::ScanStats& st = first.reader().stats();
  if (st.segments > 1) {
    error = "file holds " + std::to_string(st.segments) + " recordings, the first boundary at " +
            counting.where + "; replay them one at a time (tnav log info lists the boundaries)";
    return false;
  }
  if (!ok) return false;
  skipped_ = st.crc_errors + st.bad_length + st.truncated + st.unknown_type;
  return true;
}

bool ReplayFeed::Load(const Recording& rec, std::string& error) {
  MemorySource first(rec.frames);
  return Start(first, std::make_unique<MemorySource>(rec.frames), rec.header, error);
}

bool ReplayFeed::Start(FrameSource& first_pass, std::unique_ptr<FrameSource> replay,
                       const drivers::recording::FileHeader& h, std::string& error) {
  for (Stream& s : streams_) s = Stream{};
  source_.reset();
  source_done_ = false;
  horizon_us_ = lookahead_us_ = end_us_ = 0;
  total_ = read_ = dropped_ = 0;
  skipped_ = 0;
  std::size_t n_array = 0, n_gyro = 0;
  bool bad_array = false;
  std::uint64_t last_by_type[10] = {};
  bool seen[10] = {};
  std::uint64_t stream_back_at = 0;
  bool stream_back = false;
  ReplayTimeCheck times;
  drivers::recording::Frame f;
  while (first_pass.Next(f)) {
    const auto type = static_cast<std::uint8_t>(f.type);
    if (f.type == drivers::recording::FrameType::kEvent) continue;
    ++total_;
    times.Add(f.t_us);
    if (f.type == drivers::recording::FrameType::kAccelArray) {
      ++n_array;
      if (f.value_count != 12) bad_array = true;
    }
    if (f.type == drivers::recording::FrameType::kGyro) ++n_gyro;
    if (seen[type] && f.t_us < last_by_type[type] && !stream_back) {
      stream_back = true;
      stream_back_at = f.t_us;
    }
    seen[type] = true;
    last_by_type[type] = f.t_us;
    if (horizon_us_ > f.t_us) lookahead_us_ = std::max(lookahead_us_, horizon_us_ - f.t_us);
    horizon_us_ = std::max(horizon_us_, f.t_us);
    end_us_ = std::max(end_us_, f.t_us);
  }
  if (!first_pass.error().empty()) {
    error = first_pass.error();
    return false;
  }
  horizon_us_ = 0;
  if (n_array == 0) {
    error = "recording has no accelerometer-array frames";
    return false;
  }
  if (n_gyro == 0) {
    error = "recording has no rate-gyro frames";
    return false;
  }
  if (bad_array) {
    error = "accelerometer array must have 4 sensors (the decoder is AccelArrayDecoder<float, 4>)";
    return false;
  }
  const float side = h.array_cube_side_m;
  if (!(side > 0.0f) || !std::isfinite(side)) {
    error = "recording header has no array cube side";
    return false;
  }
  if (stream_back) {
    error = "more than one recording: a sensor's time goes back to " + Seconds(stream_back_at);
    return false;
  }
  if (const std::string why = times.Problem(); !why.empty()) {
    error = "implausible time span: " + why;
    return false;
  }
  if (lookahead_us_ > kMaxLookaheadUs) {
    error = "frames come up to " + Seconds(lookahead_us_) +
            " after younger frames of other sensors (at most " + Seconds(kMaxLookaheadUs) +
            "): not in the order the unit writes";
    return false;
  }
  config_.array_cube_side_m = side;
  config_.start_unix_s = h.start_unix_s;
  source_ = std::move(replay);
  return true;
}

ReplayFeed::Stream* ReplayFeed::StreamOf(drivers::recording::FrameType t) {
  const int i = app::nav::FeedStreamIndex(t);
  return i < 0 ? nullptr : &streams_[i];
}

void ReplayFeed::Pull(std::uint64_t now_us) {
  if (!source_) return;
  const std::uint64_t until = now_us + lookahead_us_;
  drivers::recording::Frame f;
  while (!source_done_ && horizon_us_ <= until) {
    if (!source_->Next(f)) {
      source_done_ = true;
      break;
    }
    horizon_us_ = std::max(horizon_us_, f.t_us);
    Stream* s = StreamOf(f.type);
    if (s == nullptr) continue;
    ++read_;
    if (s->frames.size() >= kMaxQueued) {
      s->frames.pop_front();
      ++dropped_;
    }
    s->frames.push_back(f);
  }
}

const drivers::recording::Frame* ReplayFeed::Due(drivers::recording::FrameType type, std::uint64_t now_us) {
  Stream* s = StreamOf(type);
  if (s == nullptr) return nullptr;
  Pull(now_us);
  if (s->frames.empty() || s->frames.front().t_us > now_us) return nullptr;
  return &s->frames.front();
}

void ReplayFeed::Consume(drivers::recording::FrameType type) {
  Stream* s = StreamOf(type);
  if (s == nullptr || s->frames.empty()) return;
  s->frames.pop_front();
  ++s->served;
}

std::size_t ReplayFeed::Remaining() const {
  std::size_t queued = 0;
  for (const Stream& s : streams_) queued += s.frames.size();
  return queued + (total_ - std::min(total_, read_));
}

bool LoadReplayFile(const std::string& path, ReplayFeed& feed, std::string& error, unsigned& damaged_frames) {
  damaged_frames = 0;
  if (!feed.Open(path, error)) return false;
  damaged_frames = feed.SkippedFrames();
  return true;
}

void WriteNavCsvHeader(std::FILE* f, bool with_air) { std::fputs(app::nav::NavCsvHeader(with_air), f); }

void WriteNavCsvRow(std::FILE* f, double t_s, const app::nav::NavState& s, bool with_air) {
  app::FixedTextOut<2048> row;  // under 1,100 characters with every measurement kind and the wind
  app::nav::WriteNavCsvRow(row, t_s, s, with_air);
  std::fputs(row.c_str(), f);
}

std::string NavCounts(const app::nav::NavState& s) {
  app::FixedTextOut<2048> line;  // under 1,000 characters with every measurement kind
  app::nav::WriteNavCounts(line, s);
  return line.c_str();
}

std::string WhereItWas(double t_s, const app::nav::NavState& s) {
  char b[320];
  std::snprintf(b, sizeof b,
                "where it was: t_s=%.3f aligned=%d lat_deg=%.7f lon_deg=%.7f alt_m=%.2f heading_deg=%.2f "
                "true_heading_deg=%.2f speed_mps=%.2f gps_fix=%u gps_corrections=%u tas_mps=%.2f "
                "pressure_alt_m=%.1f",
                t_s, s.aligned ? 1 : 0, Deg(s.lat_rad), Deg(s.lon_rad), static_cast<double>(s.alt_hae_m),
                math::Wrap360Deg(app::nav::DegreesOf(s.yaw_rad)),
                s.heading_valid ? math::Wrap360Deg(app::nav::DegreesOf(s.true_heading_rad)) : -1.0,
                std::hypot(static_cast<double>(s.vel_ned_mps[0]), static_cast<double>(s.vel_ned_mps[1])),
                static_cast<unsigned>(s.gps_mode), static_cast<unsigned>(s.gps_corrections),
                static_cast<double>(s.tas_mps), static_cast<double>(s.pressure_alt_m));
  return b;
}

}  // namespace tn::host
