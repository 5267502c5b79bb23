// tetranav-sim's telemetry port (--telemetry FILE|PTY|udp:127.0.0.1:PORT): the board's telemetry UART as a
// host byte sink. It models the serial line: at most baud/10 bytes per simulated second are accepted (8N1),
// so the unit's queue and drop counters behave as on the board. Never blocks: a pseudo-terminal nobody reads
// (full), a pty whose reader went away, or a UDP port nobody listens on only make Write accept fewer bytes or
// lose them, as a real line would.
#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

#include "drivers/bus/interfaces.hpp"
#include "host_sim/host_io.hpp"

namespace tn::host {

class TelemetryPort final : public drivers::Uart {
 public:
  enum class Kind : std::uint8_t { kFile, kPty, kUdp };

  /// Opens `spec`: "PTY" (a new pseudo-terminal; its slave path in path()), "udp:127.0.0.1:PORT" (datagrams
  /// to a loopback address; other hosts are refused), or a file name: an OutputFile (host_sim/host_io.hpp),
  /// so a regular file appears when Finish() succeeds and a terminal, FIFO or device is written through.
  /// nullptr with `error`.
  static std::unique_ptr<TelemetryPort> Open(const std::string& spec, const drivers::Clock& clock,
                                             std::uint32_t baud, std::string& error);
  ~TelemetryPort() override;
  TelemetryPort(const TelemetryPort&) = delete;
  TelemetryPort& operator=(const TelemetryPort&) = delete;

  Kind kind() const { return kind_; }
  /// The pty's slave device (kPty), the file name or the UDP address.
  const std::string& path() const { return path_; }
  /// kPty: waits (wall time) until a reader has the slave open; false after `seconds`.
  bool WaitForReader(double seconds) const;
  std::uint64_t written() const { return written_; }
  std::uint64_t refused() const { return refused_; }  ///< bytes the OS did not take (pty full, no reader)
  /// True for a file port whose writes failed (a full disk, /dev/full): the bytes were refused, so the unit's
  /// queue fills and STATUS counts them as dropped.
  bool write_failed() const { return write_errno_ != 0; }
  /// The end of the run: a file port's output is committed (a regular file renamed into place) and the port
  /// takes no more bytes. False with `error` when a write failed ("cannot write telemetry to '/dev/full': No
  /// space left on device"; a regular file is then not replaced) or the commit did; other kinds: true.
  bool Finish(std::string& error);

 private:
  TelemetryPort(Kind kind, int fd, const drivers::Clock& clock, std::uint32_t baud);
  std::size_t DoWrite(const std::uint8_t* data, std::size_t len) override;
  std::size_t DoRead(std::uint8_t*, std::size_t) override { return 0; }
  drivers::Status DoSetBaud(std::uint32_t baud) override;

  Kind kind_;
  int fd_ = -1;
  std::unique_ptr<OutputFile>
      file_;             // kFile; fd_ is its descriptor, written unbuffered so errors show at once
  int write_errno_ = 0;  // kFile: the first write error
  std::string path_;
  unsigned char addr_[16] = {};  // sockaddr_in for kUdp
  const drivers::Clock& clock_;
  std::uint32_t baud_;
  double credit_bytes_ = 0;
  std::uint64_t last_us_ = 0;
  std::uint64_t written_ = 0, refused_ = 0;
  // kUdp: bytes of one simulated instant go out as one datagram (one telemetry task run).
  void FlushDatagram();
  unsigned char dgram_[1024] = {};
  std::size_t dgram_len_ = 0;
  std::uint64_t dgram_us_ = 0;
};

}  // namespace tn::host
