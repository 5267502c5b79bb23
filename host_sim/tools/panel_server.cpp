#include "host_sim/tools/panel_server.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/random.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "host_sim/panel_protocol.hpp"

namespace tn::host::tools::panel {
namespace {

namespace proto = tn::host::panel;

bool SetNonBlocking(int fd) {
  const int flags = ::fcntl(fd, F_GETFL, 0);
  return flags >= 0 && ::fcntl(fd, F_SETFL, flags | O_NONBLOCK) == 0;
}

}  // namespace

bool MakeToken(std::string& token, std::string& error) {
  std::uint8_t bytes[16];
  std::size_t got = 0;
  while (got < sizeof bytes) {
    const ssize_t n = ::getrandom(bytes + got, sizeof bytes - got, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      error = std::string("cannot make the panel's token: getrandom: ") + std::strerror(errno);
      return false;
    }
    got += static_cast<std::size_t>(n);
  }
  static const char kHex[] = "0123456789abcdef";
  token.clear();
  for (const std::uint8_t b : bytes) {
    token += kHex[b >> 4];
    token += kHex[b & 15];
  }
  return true;
}

PanelServer::~PanelServer() {
  for (Conn& c : conns_) ::close(c.fd);
  if (listen_fd_ >= 0) ::close(listen_fd_);
}

bool PanelServer::Listen(std::uint16_t port, std::string& error) {
  listen_fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
  if (listen_fd_ < 0) {
    error = std::string("socket: ") + std::strerror(errno);
    return false;
  }
  const int one = 1;
  ::setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(port);
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
      ::listen(listen_fd_, 32) != 0 || !SetNonBlocking(listen_fd_)) {
    error = "cannot listen on 127.0.0.1:" + std::to_string(port) + ": " + std::strerror(errno);
    ::close(listen_fd_);
    listen_fd_ = -1;
    return false;
  }
  socklen_t len = sizeof addr;
  ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&addr), &len);
  port_ = ntohs(addr.sin_port);
  return true;
}

std::string PanelServer::Url() const {
  return "http://127.0.0.1:" + std::to_string(port_) + "/?token=" + params_.token;
}

std::size_t PanelServer::WebSocketClients() const {
  return static_cast<std::size_t>(
      std::count_if(conns_.begin(), conns_.end(), [](const Conn& c) { return c.websocket && !c.closing; }));
}

void PanelServer::Poll(int timeout_ms) {
  if (listen_fd_ < 0) return;
  Expire();
  std::vector<pollfd> fds;
  fds.push_back(pollfd{listen_fd_, POLLIN, 0});
  for (const Conn& c : conns_) {
    fds.push_back(pollfd{c.fd, static_cast<short>(POLLIN | (c.out.empty() ? 0 : POLLOUT)), 0});
  }
  if (::poll(fds.data(), fds.size(), timeout_ms) <= 0) return;
  const std::size_t n = conns_.size();  // Accept() below appends; only poll the ones polled
  for (std::size_t i = 0; i < n; ++i) {
    const short re = fds[i + 1].revents;
    if ((re & (POLLIN | POLLHUP | POLLERR)) != 0) Read(conns_[i]);
    if ((re & POLLOUT) != 0 && conns_[i].fd >= 0) Write(conns_[i]);
  }
  if ((fds[0].revents & POLLIN) != 0) Accept();
  conns_.erase(std::remove_if(conns_.begin(), conns_.end(), [](const Conn& c) { return c.fd < 0; }),
               conns_.end());
}

void PanelServer::Accept() {
  for (;;) {
    const int fd = ::accept(listen_fd_, nullptr, nullptr);
    if (fd < 0) return;
    if (!SetNonBlocking(fd)) {
      ::close(fd);
      continue;
    }
    if (conns_.size() >= kMaxConnections) {
      // Full: the oldest connection still in its HTTP exchange gives its slot to the new one, so clients that
      // open connections and say nothing cannot lock the page out. WebSocket clients passed the token and
      // stay.
      auto oldest = conns_.end();
      for (auto it = conns_.begin(); it != conns_.end(); ++it) {
        if (!it->websocket && (oldest == conns_.end() || it->accepted < oldest->accepted)) oldest = it;
      }
      if (oldest == conns_.end()) {
        ::close(fd);
        continue;
      }
      ::close(oldest->fd);
      conns_.erase(oldest);
    }
    Conn c;
    c.fd = fd;
    c.accepted = Clock::now();
    conns_.push_back(std::move(c));
  }
}

void PanelServer::Expire() {
  const Clock::time_point limit = Clock::now() - std::chrono::milliseconds(params_.request_timeout_ms);
  for (Conn& c : conns_) {
    if (c.websocket || c.fd < 0 || c.accepted > limit) continue;
    if (!c.closing) {  // the head never arrived: say so, then the connection is closed below
      const std::string r = proto::PlainResponse("408 Request Timeout", "request not finished in time\n");
      (void)::send(c.fd, r.data(), r.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
    }
    ::close(c.fd);
    c.fd = -1;
  }
  conns_.erase(std::remove_if(conns_.begin(), conns_.end(), [](const Conn& c) { return c.fd < 0; }),
               conns_.end());
}

void PanelServer::Read(Conn& c) {
  char buf[4096];
  for (int round = 0; round < 64; ++round) {  // bounded: a client sending without pause cannot hold the loop
    const ssize_t got = ::recv(c.fd, buf, sizeof buf, 0);
    if (got > 0) {
      if (!c.closing) c.in.append(buf, static_cast<std::size_t>(got));  // after the answer: dropped
      // Enough to decide (HandleRequest answers 431 to a head this long; a frame is at most 4 KB).
      if (c.in.size() > (c.websocket ? 4 * kMaxClientFrameBytes : kMaxRequestBytes)) break;
      continue;
    }
    if (got < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) break;
    ::close(c.fd);  // EOF or error
    c.fd = -1;
    return;
  }
  if (c.websocket) {
    HandleFrames(c);
  } else if (!c.closing) {
    HandleRequest(c);
  }
  if (c.fd >= 0 && !c.out.empty()) Write(c);
}

void PanelServer::HandleRequest(Conn& c) {
  proto::HttpRequest req;
  std::size_t used = 0;
  const proto::HttpParse r = proto::ParseHttpRequest(c.in.data(), c.in.size(), kMaxRequestBytes, req, used);
  if (r == proto::HttpParse::kNeedMore) return;
  c.closing = true;
  if (r == proto::HttpParse::kTooLarge) {
    Queue(c, proto::PlainResponse("431 Request Header Fields Too Large", "request too large\n"));
    return;
  }
  if (r == proto::HttpParse::kBad) {
    Queue(c, proto::PlainResponse("400 Bad Request", "bad request\n"));
    return;
  }
  c.in.erase(0, used);
  proto::ServerView view;
  view.port = port_;
  view.token = params_.token;
  view.page = page_;
  if (!last_.empty()) view.state = last_;
  const proto::HttpAnswer a = proto::Answer(req, view);
  Queue(c, a.bytes);
  if (!a.websocket) return;
  c.websocket = true;
  c.closing = false;
  if (!last_.empty()) Queue(c, proto::WebSocketFrame(1, last_));
  HandleFrames(c);
}

void PanelServer::HandleFrames(Conn& c) {
  std::string out;
  const std::size_t used = c.ws.Consume(reinterpret_cast<const std::uint8_t*>(c.in.data()), c.in.size(), out);
  c.in.erase(0, used);
  if (!out.empty()) Queue(c, out);
  if (c.ws.closed()) c.closing = true;
}

void PanelServer::Queue(Conn& c, const std::string& bytes) {
  if (c.out.size() + bytes.size() > kMaxOutputBytes) {
    ++dropped_;
    return;
  }
  c.out += bytes;
}

void PanelServer::Write(Conn& c) {
  while (!c.out.empty()) {
    const ssize_t n = ::send(c.fd, c.out.data(), c.out.size(), MSG_NOSIGNAL);
    if (n > 0) {
      c.out.erase(0, static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) return;
    ::close(c.fd);
    c.fd = -1;
    return;
  }
  if (c.closing) {
    ::shutdown(c.fd, SHUT_WR);
    ::close(c.fd);
    c.fd = -1;
  }
}

void PanelServer::Broadcast(const std::string& json) {
  last_ = json;
  const std::string frame = proto::WebSocketFrame(1, json);
  for (Conn& c : conns_) {
    if (!c.websocket || c.closing || c.fd < 0) continue;
    Queue(c, frame);
    Write(c);
  }
  conns_.erase(std::remove_if(conns_.begin(), conns_.end(), [](const Conn& c) { return c.fd < 0; }),
               conns_.end());
}

}  // namespace tn::host::tools::panel
