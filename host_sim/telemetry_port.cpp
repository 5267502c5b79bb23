#include "host_sim/telemetry_port.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <thread>

namespace tn::host {
namespace {

constexpr double kFifoBytes = 16.0;  // the USART's holding register + a little: credit never piles up

bool ParseUdp(const std::string& spec, sockaddr_in& sa, std::string& error) {
  const std::string rest = spec.substr(4);
  const std::size_t colon = rest.rfind(':');
  if (colon == std::string::npos) {
    error = "udp needs udp:127.0.0.1:PORT";
    return false;
  }
  const std::string host = rest.substr(0, colon), port = rest.substr(colon + 1);
  char* end = nullptr;
  const long p = std::strtol(port.c_str(), &end, 10);
  if (port.empty() || *end != '\0' || p < 1 || p > 65535) {
    error = "bad UDP port '" + port + "'";
    return false;
  }
  std::memset(&sa, 0, sizeof sa);
  sa.sin_family = AF_INET;
  sa.sin_port = htons(static_cast<std::uint16_t>(p));
  if (inet_pton(AF_INET, host.c_str(), &sa.sin_addr) != 1) {
    error = "bad IPv4 address '" + host + "'";
    return false;
  }
  if ((ntohl(sa.sin_addr.s_addr) >> 24) != 127) {
    error = "only loopback addresses (127.x.x.x) are allowed, not " + host;
    return false;
  }
  return true;
}

}  // namespace

TelemetryPort::TelemetryPort(Kind kind, int fd, const drivers::Clock& clock, std::uint32_t baud)
    : kind_(kind), fd_(fd), clock_(clock), baud_(baud), last_us_(clock.NowUs()) {}

void TelemetryPort::FlushDatagram() {
  if (dgram_len_ == 0) return;
  sockaddr_in sa{};
  std::memcpy(&sa, addr_, sizeof sa);
  // A datagram nobody receives is lost on the way (as on a radio link): the bytes left the unit.
  static_cast<void>(::sendto(fd_, dgram_, dgram_len_, 0, reinterpret_cast<const sockaddr*>(&sa), sizeof sa));
  dgram_len_ = 0;
}

TelemetryPort::~TelemetryPort() {
  if (kind_ == Kind::kUdp) FlushDatagram();
  if (file_ == nullptr && fd_ >= 0) ::close(fd_);  // a file port's descriptor belongs to its OutputFile
}

std::unique_ptr<TelemetryPort> TelemetryPort::Open(const std::string& spec, const drivers::Clock& clock,
                                                   std::uint32_t baud, std::string& error) {
  if (baud == 0) {
    error = "baud rate 0";
    return nullptr;
  }
  if (spec == "PTY") {
    const int fd = ::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (fd < 0 || ::grantpt(fd) != 0 || ::unlockpt(fd) != 0 || ::ptsname(fd) == nullptr) {
      error = std::string("cannot create a pseudo-terminal: ") + std::strerror(errno);
      if (fd >= 0) ::close(fd);
      return nullptr;
    }
    std::unique_ptr<TelemetryPort> p(new TelemetryPort(Kind::kPty, fd, clock, baud));
    p->path_ = ::ptsname(fd);
    // Raw slave side: no CR/LF translation or echo, so a client reads exactly the bytes sent.
    termios t{};
    const int slave = ::open(p->path_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (slave >= 0) {
      if (::tcgetattr(slave, &t) == 0) {
        ::cfmakeraw(&t);
        static_cast<void>(::tcsetattr(slave, TCSANOW, &t));
      }
      ::close(slave);
    }
    return p;
  }
  if (spec.rfind("udp:", 0) == 0) {
    sockaddr_in sa{};
    if (!ParseUdp(spec, sa, error)) return nullptr;
    const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK, 0);
    if (fd < 0) {
      error = std::string("cannot open a UDP socket: ") + std::strerror(errno);
      return nullptr;
    }
    std::unique_ptr<TelemetryPort> p(new TelemetryPort(Kind::kUdp, fd, clock, baud));
    static_assert(sizeof(p->addr_) >= sizeof(sockaddr_in), "address storage");
    std::memcpy(p->addr_, &sa, sizeof sa);
    p->path_ = spec.substr(4);
    return p;
  }
  if (spec.empty()) {
    error = "empty --telemetry target";
    return nullptr;
  }
  auto file = std::make_unique<OutputFile>();
  if (!file->Open(spec, error, true)) return nullptr;
  std::unique_ptr<TelemetryPort> p(new TelemetryPort(Kind::kFile, ::fileno(file->get()), clock, baud));
  p->file_ = std::move(file);
  p->path_ = spec;
  return p;
}

bool TelemetryPort::Finish(std::string& error) {
  if (kind_ != Kind::kFile || file_ == nullptr) return true;
  bool ok = false;
  if (write_errno_ != 0) {
    error = "cannot write telemetry to '" + path_ + "': " + std::strerror(write_errno_);
  } else {
    ok = file_->Commit(error);
  }
  file_.reset();  // a failed file is abandoned: an existing file of that name stays as it was
  fd_ = -1;
  return ok;
}

bool TelemetryPort::WaitForReader(double seconds) const {
  if (kind_ != Kind::kPty) return true;
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  for (;;) {
    pollfd pfd{fd_, POLLOUT, 0};
    // Linux reports POLLHUP on the master while no process has the slave open.
    if (::poll(&pfd, 1, 0) >= 0 && (pfd.revents & POLLHUP) == 0) return true;
    if (std::chrono::steady_clock::now() >= until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

drivers::Status TelemetryPort::DoSetBaud(std::uint32_t baud) {
  baud_ = baud;
  return drivers::Status::kOk;
}

std::size_t TelemetryPort::DoWrite(const std::uint8_t* data, std::size_t len) {
  // The line: baud/10 bytes per simulated second, credit capped at a small FIFO.
  const std::uint64_t now = clock_.NowUs();
  credit_bytes_ += static_cast<double>(now - last_us_) * 1e-6 * static_cast<double>(baud_) / 10.0;
  last_us_ = now;
  if (credit_bytes_ > kFifoBytes + static_cast<double>(baud_) / 10.0 * 0.02) {
    credit_bytes_ =
        kFifoBytes + static_cast<double>(baud_) / 10.0 * 0.02;  // at most one 50 Hz period's worth
  }
  std::size_t n = len;
  if (static_cast<double>(n) > credit_bytes_) n = static_cast<std::size_t>(credit_bytes_);
  if (n == 0) return 0;
  std::size_t taken = 0;
  switch (kind_) {
    case Kind::kFile: {
      // Unbuffered, so a full disk is seen now: the bytes are refused (the unit's queue backs up and drops,
      // as on a blocked line) and the run ends with an error (Finish).
      const ssize_t w = fd_ >= 0 ? ::write(fd_, data, n) : -1;
      taken = w > 0 ? static_cast<std::size_t>(w) : 0;
      if (w < 0 && write_errno_ == 0 && errno != EINTR && errno != EAGAIN) write_errno_ = errno;
      if (taken < n) refused_ += n - taken;
      break;
    }
    case Kind::kPty: {
      const ssize_t w = ::write(fd_, data, n);
      // EAGAIN: nobody reads and the pty is full; EIO: the reader went away. Either way the line is "busy".
      taken = w > 0 ? static_cast<std::size_t>(w) : 0;
      if (taken < n) refused_ += n - taken;
      break;
    }
    case Kind::kUdp:
      if (dgram_len_ > 0 && (now != dgram_us_ || dgram_len_ + n > sizeof dgram_)) FlushDatagram();
      if (n > sizeof dgram_) n = sizeof dgram_;
      std::memcpy(dgram_ + dgram_len_, data, n);
      dgram_len_ += n;
      dgram_us_ = now;
      taken = n;
      break;
  }
  credit_bytes_ -= static_cast<double>(taken);
  written_ += taken;
  return taken;
}

}  // namespace tn::host
