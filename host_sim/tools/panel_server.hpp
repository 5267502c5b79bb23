// The small HTTP/1.1 + WebSocket (RFC 6455) server behind `tnav panel` (docs/panel.md): POSIX sockets on
// 127.0.0.1 only, one thread, poll(2). GET / serves the page, GET /state?token=T the latest message as JSON,
// GET /ws?token=T upgrades to a WebSocket that receives every Broadcast() as one text frame. What a request
// may ask is decided by tn::host::panel::Answer (Host, Origin, token: docs/panel.md "Security model"); this
// class only moves bytes. Everything is bounded: at most kMaxConnections, requests up to 8 KB, client frames
// up to 4 KB, per-client output up to 1 MB (a client that does not read loses messages, counted in Dropped();
// the server never blocks on it), and an HTTP exchange (request read, answer written) within Params's
// timeout.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "host_sim/panel_protocol.hpp"

namespace tn::host::tools::panel {

class PanelServer {
 public:
  static constexpr std::size_t kMaxConnections = 16;
  static constexpr std::size_t kMaxRequestBytes = 8192;
  static constexpr std::size_t kMaxClientFrameBytes = 4096;
  static constexpr std::size_t kMaxOutputBytes = 1 << 20;

  struct Params {
    std::string token;              ///< required as ?token= by /state and /ws (MakeToken())
    int request_timeout_ms = 5000;  ///< an HTTP exchange not finished by then is closed (408) [ms]
  };

  PanelServer(const char* page_html, Params params) : page_(page_html), params_(std::move(params)) {}
  ~PanelServer();
  PanelServer(const PanelServer&) = delete;
  PanelServer& operator=(const PanelServer&) = delete;

  /// Binds 127.0.0.1:port (0: any free port) and listens. False with `error` (e.g. the port is in use).
  bool Listen(std::uint16_t port, std::string& error);
  std::uint16_t Port() const { return port_; }
  /// The address to open: http://127.0.0.1:PORT/?token=T.
  std::string Url() const;

  /// Accepts, reads and writes whatever is ready, waiting at most timeout_ms; closes timed-out requests.
  void Poll(int timeout_ms);
  /// Queues `json` to every WebSocket client and keeps it for GET /state and for clients that connect later.
  void Broadcast(const std::string& json);

  std::size_t WebSocketClients() const;
  std::uint64_t Dropped() const { return dropped_; }

 private:
  using Clock = std::chrono::steady_clock;
  struct Conn {
    int fd = -1;
    Clock::time_point accepted;
    bool websocket = false;
    bool closing = false;  ///< close once `out` is written
    std::string in, out;
    tn::host::panel::WebSocketSession ws{kMaxClientFrameBytes};
  };
  void Accept();
  void Read(Conn& c);
  void HandleRequest(Conn& c);
  void HandleFrames(Conn& c);
  void Write(Conn& c);
  void Queue(Conn& c, const std::string& bytes);
  void Expire();

  const char* page_;
  Params params_;
  int listen_fd_ = -1;
  std::uint16_t port_ = 0;
  std::vector<Conn> conns_;
  std::string last_;
  std::uint64_t dropped_ = 0;
};

/// A new random token (32 hex digits from getrandom(2)); false with `error` when the kernel gives none.
bool MakeToken(std::string& token, std::string& error);

/// The page (HTML, CSS and JavaScript in one document; host_sim/tools/panel_page.cpp).
extern const char* const kPanelPage;

}  // namespace tn::host::tools::panel
