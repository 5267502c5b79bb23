// A SensorFeed that serves recorded frames (drivers/recording/format.hpp) by time: the frame-to-sample logic
// shared by the host replay (host_sim/replay_feed.*: the whole recording in memory, tetranav-sim --replay)
// and the QEMU replay image (firmware/boards/stm32f405/replay_main.cpp: the file streamed from the host
// through semihosting into StreamedRecordingFeed's bounded queues). Both serve exactly the same samples for
// the same calls, so the host and the target run the navigation on the same inputs (docs/formats.md,
// "Replay").
#pragma once

#include <cstddef>
#include <cstdint>

#include "drivers/recording/format.hpp"
#include "firmware/app/nav/sensor_feed.hpp"
#include "firmware/app/status.hpp"

namespace tn::app::nav {

/// Frame types that carry sensor data (kEvent markers are not served).
inline constexpr std::size_t kFeedStreamCount = 8;
/// Index 0..7 of a sensor frame type in per-type tables, or -1 for kEvent / unknown types.
int FeedStreamIndex(::tn::drivers::recording::FrameType type);

class RecordingFeed : public SensorFeed {
 public:
  bool ReadInertial(std::uint64_t now_us, InertialFrame& out) override;
  bool ReadMag(std::uint64_t now_us, MagFrame& out) override;
  std::size_t ReadNmea(std::uint64_t now_us, char* line, std::size_t cap, std::uint64_t& t_us) override;
  bool ReadAir(std::uint64_t now_us, AirFrame& out) override;
  bool ReadHumidity(std::uint64_t now_us, HumidityFrame& out) override;
  bool ReadImuTemp(std::uint64_t now_us, float& temp_c) override;

 protected:
  /// The oldest frame of `type` not yet consumed whose t_us <= now_us, or null.
  virtual const ::tn::drivers::recording::Frame* Due(::tn::drivers::recording::FrameType type,
                                                     std::uint64_t now_us) = 0;
  /// Consumes the frame Due() returned last for `type`.
  virtual void Consume(::tn::drivers::recording::FrameType type) = 0;

 private:
  /// Due + Consume: the next due frame of `type` (copied), false when none.
  const ::tn::drivers::recording::Frame* Take(::tn::drivers::recording::FrameType type, std::uint64_t now_us);
  /// Consumes every frame of `type` with t_us <= t_us and returns the last of them (a gyro/triad sample
  /// matched to an array sample), false when none.
  bool Match(::tn::drivers::recording::FrameType type, std::uint64_t t_us,
             ::tn::drivers::recording::Frame& out);
  ::tn::drivers::recording::Frame taken_{};
};

/// Where StreamedRecordingFeed gets the recording's bytes (a semihosting file on the QEMU image, memory in
/// host tests). Read returns up to `cap` bytes, 0 at the end of the data.
class ByteSource {
 public:
  virtual ~ByteSource() = default;
  virtual std::size_t Read(std::uint8_t* out, std::size_t cap) = 0;
};

/// What a streamed replay met (besides the scanner's ScanStats).
struct StreamStats {
  std::uint32_t served = 0;   ///< frames read from the source into the queues
  std::uint32_t dropped = 0;  ///< frames dropped because their type's queue was full (the reader fell behind)
  std::uint32_t events = 0;   ///< kEvent frames (skipped)
};

/// Streams a recording from a ByteSource: a 1 KB block buffer, the tolerant scanner
/// (::tn::drivers::recording::NextFrame) and one bounded queue per frame type. Due(type, now) first reads
/// every frame with t_us <= now_us into the queues (one look-ahead frame is kept), so memory does not depend
/// on the recording's length. No heap.
class StreamedRecordingFeed final : public RecordingFeed {
 public:
  static constexpr std::size_t kBlockBytes = 1024;
  static constexpr std::size_t kQueueDepth = 8;  ///< per sensor type (200 Hz: 40 ms of backlog)
  static constexpr std::size_t kNmeaDepth = 16;  ///< NMEA sentences (a GPS cycle has 3..8)

  /// Reads and checks the header. Errors: kDataLoss (bad or missing header, or a recording that cannot drive
  /// the navigation: no 4-sensor array, no gyros, no cube side), `error` says which.
  Status Open(ByteSource& src, const char*& error);

  FeedConfig Config() const override { return config_; }
  const ::tn::drivers::recording::FileHeader& header() const { return header_; }
  const ::tn::drivers::recording::ScanStats& scan_stats() const { return scan_; }
  const StreamStats& stream_stats() const { return stats_; }
  /// True once every frame of the source has been read into the queues (the replay's end is then
  /// LastFrameUs(): the last frame is due).
  bool Exhausted() const { return eof_ && !has_pending_; }
  /// Time of the newest frame read so far [us] (the end of the recording once the source is exhausted).
  std::uint64_t LastFrameUs() const { return last_us_; }

 protected:
  const ::tn::drivers::recording::Frame* Due(::tn::drivers::recording::FrameType type,
                                             std::uint64_t now_us) override;
  void Consume(::tn::drivers::recording::FrameType type) override;

 private:
  struct Queue {
    std::size_t head = 0, count = 0;
  };
  /// A queued frame without the unused parts of ::tn::drivers::recording::Frame (numeric: at most 4 x 3
  /// values kept, which is all the 4-sensor array the feed serves has; text: the sentence).
  struct NumericSlot {
    std::uint64_t t_us = 0;
    std::uint8_t value_count = 0;
    float values[12] = {};
  };
  struct TextSlot {
    std::uint64_t t_us = 0;
    std::uint8_t text_len = 0;
    char text[::tn::drivers::recording::kMaxPayload] = {};
  };
  /// Decodes the next frame from the source into `pending_`; false at the end of the data.
  bool Fetch();
  /// Queues frames until the look-ahead frame is later than now_us.
  void Fill(std::uint64_t now_us);
  std::size_t Depth(int stream) const;
  void Store(int stream, std::size_t i, const ::tn::drivers::recording::Frame& f);
  /// Expands slot `i` of `stream` into current_.
  const ::tn::drivers::recording::Frame& Load(int stream, std::size_t i);

  ByteSource* src_ = nullptr;
  std::uint8_t block_[kBlockBytes] = {};
  std::size_t len_ = 0, pos_ = 0;
  bool eof_ = false;
  bool has_pending_ = false;
  ::tn::drivers::recording::Frame pending_{};
  ::tn::drivers::recording::FileHeader header_{};
  ::tn::drivers::recording::ScanStats scan_{};
  StreamStats stats_{};
  FeedConfig config_{};
  std::uint64_t last_us_ = 0;
  Queue queue_[kFeedStreamCount] = {};
  NumericSlot numeric_[kFeedStreamCount - 1][kQueueDepth] = {};
  TextSlot nmea_[kNmeaDepth] = {};
  ::tn::drivers::recording::Frame current_{};
};

}  // namespace tn::app::nav
