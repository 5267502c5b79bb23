#include "host_sim/tools/panel_server.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "host_sim/panel_protocol.hpp"

namespace tn::host::tools::panel {
namespace {

namespace proto = tn::host::panel;

std::string Lower(std::string s) {
  for (char& ch : s) ch = static_cast<char>(ch >= 'A' && ch <= 'Z' ? ch - 'A' + 'a' : ch);
  return s;
}

/// Value of header `name` (case-insensitive) in a request head, or "".
std::string Header(const std::string& head, const char* name) {
  const std::string lower = Lower(head);
  const std::string key = std::string("\r\n") + name + ":";
  const std::size_t at = lower.find(key);
  if (at == std::string::npos) return "";
  std::size_t b = at + key.size();
  const std::size_t e = head.find("\r\n", b);
  while (b < e && (head[b] == ' ' || head[b] == '\t')) ++b;
  std::size_t end = e;
  while (end > b && (head[end - 1] == ' ' || head[end - 1] == '\t')) --end;
  return head.substr(b, end - b);
}

std::string Response(const char* status, const char* type, const std::string& body) {
  std::string r = std::string("HTTP/1.1 ") + status + "\r\nContent-Type: " + type +
                  "\r\nCache-Control: no-store\r\nConnection: close\r\nContent-Length: " +
                  std::to_string(body.size()) + "\r\n\r\n";
  return r + body;
}

bool SetNonBlocking(int fd) {
  const int flags = ::fcntl(fd, F_GETFL, 0);
  return flags >= 0 && ::fcntl(fd, F_SETFL, flags | O_NONBLOCK) == 0;
}

}  // namespace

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
      ::listen(listen_fd_, 8) != 0 || !SetNonBlocking(listen_fd_)) {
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

std::size_t PanelServer::WebSocketClients() const {
  return static_cast<std::size_t>(
      std::count_if(conns_.begin(), conns_.end(), [](const Conn& c) { return c.websocket && !c.closing; }));
}

void PanelServer::Poll(int timeout_ms) {
  if (listen_fd_ < 0) return;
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
    if (conns_.size() >= kMaxConnections || !SetNonBlocking(fd)) {
      ::close(fd);
      continue;
    }
    Conn c;
    c.fd = fd;
    conns_.push_back(std::move(c));
  }
}

void PanelServer::Read(Conn& c) {
  char buf[4096];
  for (;;) {
    const ssize_t got = ::recv(c.fd, buf, sizeof buf, 0);
    if (got > 0) {
      c.in.append(buf, static_cast<std::size_t>(got));
      if (!c.websocket && c.in.size() > kMaxRequestBytes) {
        c.in.clear();
        Queue(c, Response("431 Request Header Fields Too Large", "text/plain", "request too large\n"));
        c.closing = true;
        break;
      }
      if (c.websocket && c.in.size() > 4 * kMaxClientFrameBytes) break;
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
  const std::size_t end = c.in.find("\r\n\r\n");
  if (end == std::string::npos) return;
  const std::string head = c.in.substr(0, end + 2);
  c.in.erase(0, end + 4);
  const std::size_t sp1 = head.find(' ');
  const std::size_t sp2 = sp1 == std::string::npos ? std::string::npos : head.find(' ', sp1 + 1);
  if (sp2 == std::string::npos) {
    Queue(c, Response("400 Bad Request", "text/plain", "bad request line\n"));
    c.closing = true;
    return;
  }
  const std::string method = head.substr(0, sp1);
  std::string path = head.substr(sp1 + 1, sp2 - sp1 - 1);
  const std::size_t q = path.find('?');
  if (q != std::string::npos) path.resize(q);
  c.closing = true;
  if (method != "GET") {
    Queue(c, Response("405 Method Not Allowed", "text/plain", "only GET\n"));
  } else if (path == "/" || path == "/index.html") {
    Queue(c, Response("200 OK", "text/html; charset=utf-8", page_));
  } else if (path == "/state") {
    Queue(c, Response("200 OK", "application/json", last_.empty() ? "{}" : last_));
  } else if (path == "/ws") {
    const std::string key = Header(head, "sec-websocket-key");
    if (Lower(Header(head, "upgrade")) != "websocket" || key.empty()) {
      Queue(c, Response("400 Bad Request", "text/plain", "WebSocket upgrade expected\n"));
      return;
    }
    Queue(c, "HTTP/1.1 101 Switching Protocols\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
             "Sec-WebSocket-Accept: " + proto::WebSocketAccept(key) + "\r\n\r\n");
    c.websocket = true;
    c.closing = false;
    if (!last_.empty()) Queue(c, proto::WebSocketFrame(1, last_));
    HandleFrames(c);
  } else {
    Queue(c, Response("404 Not Found", "text/plain", "not found\n"));
  }
}

void PanelServer::HandleFrames(Conn& c) {
  std::size_t pos = 0;
  while (pos < c.in.size() && !c.closing) {
    proto::ClientFrame f;
    std::size_t used = 0;
    const proto::FrameParse r = proto::ParseClientFrame(reinterpret_cast<const std::uint8_t*>(c.in.data()) + pos,
                                                        c.in.size() - pos, kMaxClientFrameBytes, f, used);
    if (r == proto::FrameParse::kNeedMore) break;
    if (r == proto::FrameParse::kBad) {
      Queue(c, proto::WebSocketFrame(8, std::string("\x03\xEA", 2)));  // 1002 protocol error
      c.closing = true;
      break;
    }
    pos += used;
    if (f.opcode == 8) {  // close: echo and finish
      Queue(c, proto::WebSocketFrame(8, f.payload.substr(0, 2)));
      c.closing = true;
    } else if (f.opcode == 9) {
      Queue(c, proto::WebSocketFrame(10, f.payload));
    }  // text/binary/pong from the page: ignored
  }
  c.in.erase(0, pos);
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
