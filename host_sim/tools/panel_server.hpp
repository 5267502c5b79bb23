// The small HTTP/1.1 + WebSocket (RFC 6455) server behind `tnav panel` (docs/panel.md): POSIX sockets on
// 127.0.0.1 only, one thread, poll(2). GET / serves the page, GET /state the latest message as JSON, GET /ws
// upgrades to a WebSocket that receives every Broadcast() as one text frame. Everything is bounded: at most
// kMaxConnections, requests up to 8 KB, client frames up to 4 KB, and per-client output up to 1 MB (a client
// that does not read loses messages, counted in Dropped(); the server never blocks on it).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace tn::host::tools::panel {

class PanelServer {
 public:
  static constexpr std::size_t kMaxConnections = 16;
  static constexpr std::size_t kMaxRequestBytes = 8192;
  static constexpr std::size_t kMaxClientFrameBytes = 4096;
  static constexpr std::size_t kMaxOutputBytes = 1 << 20;

  explicit PanelServer(const char* page_html) : page_(page_html) {}
  ~PanelServer();
  PanelServer(const PanelServer&) = delete;
  PanelServer& operator=(const PanelServer&) = delete;

  /// Binds 127.0.0.1:port (0: any free port) and listens. False with `error` (e.g. the port is in use).
  bool Listen(std::uint16_t port, std::string& error);
  std::uint16_t Port() const { return port_; }

  /// Accepts, reads and writes whatever is ready, waiting at most timeout_ms.
  void Poll(int timeout_ms);
  /// Queues `json` to every WebSocket client and keeps it for GET /state and for clients that connect later.
  void Broadcast(const std::string& json);

  std::size_t WebSocketClients() const;
  std::uint64_t Dropped() const { return dropped_; }

 private:
  struct Conn {
    int fd = -1;
    bool websocket = false;
    bool closing = false;  ///< close once `out` is written
    std::string in, out;
  };
  void Accept();
  void Read(Conn& c);
  void HandleRequest(Conn& c);
  void HandleFrames(Conn& c);
  void Write(Conn& c);
  void Queue(Conn& c, const std::string& bytes);

  const char* page_;
  int listen_fd_ = -1;
  std::uint16_t port_ = 0;
  std::vector<Conn> conns_;
  std::string last_;
  std::uint64_t dropped_ = 0;
};

/// The page (HTML, CSS and JavaScript in one document; host_sim/tools/panel_page.cpp).
extern const char* const kPanelPage;

}  // namespace tn::host::tools::panel
