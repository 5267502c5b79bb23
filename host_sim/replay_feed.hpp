// Host replay of a recorded sensor stream (docs/formats.md, "Replay"): a SensorFeed that serves the frames of
// a Recording by simulated time, so tetranav-sim runs the whole application (same task table and NavSystem
// hooks as the board) on the recording, deterministically and as fast as the host allows.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "firmware/app/nav/nav_system.hpp"
#include "firmware/app/nav/recording_feed.hpp"
#include "firmware/app/nav/sensor_feed.hpp"
#include "host_sim/recording_io.hpp"

namespace tn::host {

class ReplayFeed final : public app::nav::RecordingFeed {
 public:
  /// Splits the recording's frames by type (they stay in time order). Returns false with `error` when the
  /// recording cannot drive the navigation: no accelerometer-array frames, an array of other than 4 sensors,
  /// no gyro frames, or a non-positive cube side. The frames are served by app::nav::RecordingFeed, the same
  /// frame-to-sample code as the QEMU replay image's streamed feed.
  bool Load(const Recording& rec, std::string& error);

  app::nav::FeedConfig Config() const override { return config_; }

  /// Time of the last frame [us]: where a replay without --duration-s ends.
  std::uint64_t EndUs() const { return end_us_; }
  /// Frames not yet served (all types).
  std::size_t Remaining() const;

 private:
  struct Stream {
    std::vector<recording::Frame> frames;
    std::size_t next = 0;
  };
  const recording::Frame* Due(recording::FrameType type, std::uint64_t now_us) override;
  void Consume(recording::FrameType type) override;

  app::nav::FeedConfig config_{};
  Stream streams_[app::nav::kFeedStreamCount];
  std::uint64_t end_us_ = 0;
};

/// Reads a recording file (tolerant reader) and loads it into `feed`: the start of every replay
/// (tetranav-sim --replay, tnav panel --replay). `damaged_frames` counts the frames the reader skipped (CRC,
/// length, truncation, unknown type). False with `error` when the file cannot be read or cannot drive the
/// navigation (ReplayFeed::Load).
bool LoadReplayFile(const std::string& path, ReplayFeed& feed, std::string& error, unsigned& damaged_frames);

/// The CSV written by `tetranav-sim --replay FILE --out NAV.csv` (one row per --csv-period; docs/formats.md).
void WriteNavCsvHeader(std::FILE* f);
void WriteNavCsvRow(std::FILE* f, double t_s, const app::nav::NavState& s);
/// "counts: align_samples=... gps_fixes=..." (app::nav::WriteNavCounts, without the newline).
std::string NavCounts(const app::nav::NavState& s);
/// "where it was: t_s=... lat_deg=... lon_deg=... alt_m=... heading_deg=... ..." (one line, no newline).
std::string WhereItWas(double t_s, const app::nav::NavState& s);

}  // namespace tn::host
