// Host-side reading, writing and CSV conversion of tetranav recordings (drivers/recording/format.hpp).
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "drivers/recording/format.hpp"
#include "host_sim/host_io.hpp"

namespace tn::host {

struct Recording {
  drivers::recording::FileHeader header;
  std::vector<drivers::recording::Frame> frames;
  drivers::recording::ScanStats stats;  ///< what the tolerant reader skipped
};

/// Streaming reader of a binary recording: one 64 KiB buffer, so memory does not depend on the file's length.
/// Open() reads and checks the header, repairing one or two flipped bits (drivers::recording::RepairHeader);
/// Next() returns the valid frames in file order, skipping and counting damage (stats()).
class RecordingReader {
 public:
  enum Status { kFrame, kEnd, kError };
  RecordingReader() = default;
  RecordingReader(const RecordingReader&) = delete;
  RecordingReader& operator=(const RecordingReader&) = delete;
  ~RecordingReader() { CloseInput(f_); }

  /// Opens `path` ("-": stdin). False with `error`: unreadable, a directory or device, empty, a bad header.
  /// `regular_only`: only a regular file (OpenRegularInput: a FIFO is refused without blocking).
  bool Open(const std::string& path, std::string& error, bool regular_only = false);
  /// kFrame with the next valid frame, kEnd, or kError (read error; error()).
  Status Next(drivers::recording::Frame& f);
  const drivers::recording::FileHeader& header() const { return header_; }
  const drivers::recording::ScanStats& stats() const { return stats_; }
  const std::string& error() const { return error_; }
  /// Bits RepairHeader corrected in the file header (0: it was intact).
  int header_bits_repaired() const { return repaired_bits_; }
  /// Byte offset in the file of the frame Next() returned last.
  std::uint64_t frame_offset() const { return frame_offset_; }

 private:
  bool Fill();
  std::FILE* f_ = nullptr;
  std::string path_, error_;
  std::vector<std::uint8_t> buf_;
  std::size_t len_ = 0, pos_ = 0;
  std::uint64_t base_ = 0;  // file offset of buf_[0]
  bool eof_ = false;
  drivers::recording::FileHeader header_;
  drivers::recording::ScanStats stats_;
  int repaired_bits_ = 0;
  std::uint64_t frame_offset_ = 0;
};

/// Checks a header at the start of `data`, repairing up to two flipped bits (in `data`) when its CRC fails.
/// Returns kOk (with `repaired_bits` 0, 1 or 2) or the error of the unrepaired header.
drivers::recording::HeaderError DecodeOrRepairHeader(std::uint8_t* data, std::size_t len,
                                                     drivers::recording::FileHeader& h, int& repaired_bits);

/// Streaming writer: header then frames, through an OutputFile (the file appears only when complete).
class RecordingWriter {
 public:
  bool Open(const std::string& path, const drivers::recording::FileHeader& h, std::string& error);
  bool Write(const drivers::recording::Frame& f, std::string& error);
  bool Commit(std::string& error);
  std::size_t frames() const { return frames_; }

 private:
  OutputFile out_;
  std::size_t frames_ = 0;
};

/// CSV form, one piece at a time: the '#' metadata lines and the column-name line for a header, and one row.
std::string CsvHead(const drivers::recording::FileHeader& h);
std::string CsvRow(const drivers::recording::Frame& f, unsigned array_sensor_count);

/// Streaming CSV parser: feed it every line (without the newline) in order. Line() returns false with
/// `error` ("line N: ...") at the first bad line; true otherwise, with `*have_frame` telling whether the line
/// was a frame row (then in `f`). The header is complete once the column-name line has been read.
class CsvRecordingParser {
 public:
  bool Line(const std::string& line, drivers::recording::Frame& f, bool* have_frame, std::string& error);
  bool have_names() const { return have_names_; }
  const drivers::recording::FileHeader& header() const { return header_; }
  long line_no() const { return line_no_; }

 private:
  drivers::recording::FileHeader header_;
  std::vector<std::string> names_, cells_;
  bool have_names_ = false;
  long line_no_ = 0;
};

/// Reads a whole binary recording into memory (tests and small files; the tools stream with
/// RecordingReader). Returns false with `error` set when the file cannot be read or its header is
/// bad; damaged frames do not fail the read, they are skipped and counted in `rec.stats`.
bool ReadRecordingFile(const std::string& path, Recording& rec, std::string& error);
/// Parses an in-memory binary recording (same contract as ReadRecordingFile).
bool ParseRecording(const std::vector<std::uint8_t>& bytes, Recording& rec, std::string& error);
/// Serialises a recording (header then frames). Frames that fail to encode are reported in `error`.
bool SerializeRecording(const Recording& rec, std::vector<std::uint8_t>& out, std::string& error);
bool WriteRecordingFile(const std::string& path, const Recording& rec, std::string& error);

/// CSV form: '#' metadata lines carrying the header, a column-name line with units, one row per frame.
/// Columns: t_s,sensor,a1x_mps2..aNz_mps2 (N = array
/// sensors),g1_radps,g2_radps,g3_radps,ax_mps2,ay_mps2,az_mps2,
/// mx_nt,my_nt,mz_nt,static_pa,diff_pa,static_temp_c,air_temp_c,rh_pct,imu_temp_c,text
std::string RecordingToCsv(const Recording& rec);
/// Parses the CSV form back. Returns false with `error` naming the line for malformed input.
bool CsvToRecording(const std::string& csv, Recording& rec, std::string& error);

}  // namespace tn::host
