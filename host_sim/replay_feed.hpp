// Host replay of a recorded sensor stream (docs/formats.md, "Replay"): a SensorFeed that serves the frames of
// a Recording by simulated time, so tetranav-sim runs the whole application (same task table and NavSystem
// hooks as the board) on the recording, deterministically and as fast as the host allows.
#pragma once

#include <cstdint>
#include <cstdio>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "firmware/app/nav/nav_system.hpp"
#include "firmware/app/nav/recording_feed.hpp"
#include "firmware/app/nav/sensor_feed.hpp"
#include "host_sim/recording_io.hpp"

namespace tn::host {

/// The time limits of a replay: the simulation steps from 0 to the last frame in 1 ms ticks, so a recording
/// whose time runs implausibly far (a damaged or invented time stamp: a last frame 1,000 days out) would
/// replay for days. Refused: a last frame beyond kMaxReplaySpanUs, or a stretch of more than kMaxReplayGapUs
/// without any frame (the unit writes 200 inertial frames a second). tetranav-sim --replay refuses such a
/// recording, tnav log info warns about it.
inline constexpr std::uint64_t kMaxReplaySpanUs = 30ull * 86400ull * 1000000ull;  // 30 days
inline constexpr std::uint64_t kMaxReplayGapUs = 3600ull * 1000000ull;            // 1 hour
class ReplayTimeCheck {
 public:
  /// One frame's time, in file order.
  void Add(std::uint64_t t_us);
  /// Empty, or why a replay refuses the recording ("last frame at 86400000.000 s (1000.0 days) ...").
  std::string Problem() const;

 private:
  bool have_ = false;
  std::uint64_t horizon_us_ = 0, gap_us_ = 0, gap_end_us_ = 0;
};

/// Frames in file order, for the replay (a RecordingReader over a file, or a Recording in memory).
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// Next frame; false at the end (or on a read error: error() not empty).
  virtual bool Next(drivers::recording::Frame& f) = 0;
  virtual std::string error() const { return {}; }
};

/// Streams a recording to the navigation tasks: memory is bounded by design, independent of the recording's
/// length (docs/formats.md, "Replay"). Open() makes one streaming pass over the file first (counts, the last
/// time, how far the streams interleave, segments), then the replay reads the file a second time, only as far
/// as simulated time needs: up to `now + lookahead`, where the lookahead is the largest distance by which a
/// frame follows younger frames of other streams in the file (a GPS sentence written after 140 ms of 200 Hz
/// frames). Each stream waits in a queue of at most kMaxQueued frames (the oldest is dropped beyond that,
/// counted in dropped()); so at most 8 x kMaxQueued frames (7.9 MB) plus the 64 KiB read buffer are held.
class ReplayFeed final : public app::nav::RecordingFeed {
 public:
  static constexpr std::size_t kMaxQueued = 4096;
  /// Largest accepted lookahead [us]: streams further apart than this in the file are not a unit's recording.
  static constexpr std::uint64_t kMaxLookaheadUs = 10000000;

  /// Opens a recording file for replay. Returns false with `error` when it cannot be read, its header is bad,
  /// it holds more than one recording (a further file header, or a sensor's time going back: `cat a.tnr
  /// b.tnr` or a restarted capture; the message says where), or it cannot drive the navigation (see Load).
  bool Open(const std::string& path, std::string& error);
  /// Replays an in-memory recording (tests). Returns false with `error` when the recording cannot drive the
  /// navigation: no accelerometer-array frames, an array of other than 4 sensors, no gyro frames, a
  /// non-positive cube side, or more than one segment.
  bool Load(const Recording& rec, std::string& error);

  app::nav::FeedConfig Config() const override { return config_; }

  /// Time of the last frame [us]: where a replay without --duration-s ends.
  std::uint64_t EndUs() const { return end_us_; }
  /// Frames not yet served (all types but events).
  std::size_t Remaining() const;
  /// Damaged frames the tolerant reader skipped in the first pass (file replays).
  std::uint32_t SkippedFrames() const { return skipped_; }
  /// Frames dropped because their queue was full (a stream nobody reads, or streams further apart than the
  /// queues hold).
  std::size_t dropped() const { return dropped_; }
  /// A read error met during the replay (the file changed or failed after the first pass), else empty.
  std::string error() const { return source_ ? source_->error() : std::string(); }
  std::uint64_t lookahead_us() const { return lookahead_us_; }

 private:
  struct Stream {
    std::deque<drivers::recording::Frame> frames;
    std::size_t served = 0;
  };
  bool Start(FrameSource& first_pass, std::unique_ptr<FrameSource> replay,
             const drivers::recording::FileHeader& h, std::string& error);
  void Pull(std::uint64_t now_us);
  Stream* StreamOf(drivers::recording::FrameType t);
  // app::nav::RecordingFeed (the frame-to-sample code shared with the QEMU replay image): the oldest queued
  // frame of `type` with t_us <= now_us, after pulling the file up to now + lookahead; Consume pops it.
  const drivers::recording::Frame* Due(drivers::recording::FrameType type, std::uint64_t now_us) override;
  void Consume(drivers::recording::FrameType type) override;

  app::nav::FeedConfig config_{};
  Stream streams_[app::nav::kFeedStreamCount];
  std::unique_ptr<FrameSource> source_;
  bool source_done_ = false;
  std::uint64_t horizon_us_ = 0;  // largest t_us read from the source so far
  std::uint64_t lookahead_us_ = 0;
  std::uint64_t end_us_ = 0;
  std::size_t total_ = 0, read_ = 0, dropped_ = 0;
  std::uint32_t skipped_ = 0;
};

/// Opens a recording file for replay into `feed` (ReplayFeed::Open): the start of every replay (tetranav-sim
/// --replay, tnav panel --replay). `damaged_frames` counts the frames the tolerant reader skipped (CRC,
/// length, truncation, unknown type). False with `error` when the file cannot be read or cannot drive the
/// navigation.
bool LoadReplayFile(const std::string& path, ReplayFeed& feed, std::string& error, unsigned& damaged_frames);

/// The CSV written by `tetranav-sim --replay FILE --out NAV.csv` (one row per --csv-period; docs/formats.md).
void WriteNavCsvHeader(std::FILE* f, bool with_air = false);
void WriteNavCsvRow(std::FILE* f, double t_s, const app::nav::NavState& s, bool with_air = false);
/// "counts: align_samples=... gps_fixes=..." (app::nav::WriteNavCounts, without the newline).
std::string NavCounts(const app::nav::NavState& s);
/// "where it was: t_s=... lat_deg=... lon_deg=... alt_m=... heading_deg=... ..." (one line, no newline).
std::string WhereItWas(double t_s, const app::nav::NavState& s);

}  // namespace tn::host
