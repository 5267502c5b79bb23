// `tnav panel` end to end without a browser (docs/panel.md): bad arguments and files are refused with a clear
// error; the running server answers HTTP and the RFC 6455 handshake (the accept key of section 1.3), sends
// the solution as text frames, and survives bad requests and bad client frames (each closed, the server
// keeps serving).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

#include "tests/host_sim/tool_run.hpp"

namespace {

const std::string kTnav = std::string(TETRANAV_BIN_DIR) + "/tnav";

tn::test::ToolResult Tnav(const std::string& args) { return tn::test::RunCommand(kTnav + " " + args); }

TEST(TnavPanel, BadArguments) {
  EXPECT_EQ(Tnav("panel --help").exit_code, 0);
  const std::pair<std::string, std::string> cases[] = {
      {"", "give exactly one of --replay FILE and --serial DEV"},
      {"--replay a.tnr --serial /dev/null", "give exactly one"},
      {"--replay a.tnr --port 70000", "bad --port"},
      {"--replay a.tnr --speed -1", "bad --speed"},
      {"--replay a.tnr --rate-hz 0", "bad --rate-hz"},
      {"--serial /dev/null --rate-hz 15", "bad --rate-hz value for --serial"},
      {"--serial /dev/null --baud 12345", "bad --baud"},
      {"--replay", "unknown or incomplete option '--replay'"},
  };
  for (const auto& c : cases) {
    // --port 0 (any free port) unless the case sets the port itself (an option given twice is its own error).
    const bool has_port = c.first.find("--port") != std::string::npos;
    const auto r = Tnav("panel " + c.first + (has_port ? "" : " --port 0"));
    EXPECT_EQ(r.exit_code, 2) << c.first;
    EXPECT_NE(r.err.find("tnav panel: error: " + c.second), std::string::npos) << c.first << ": " << r.err;
  }
}

TEST(TnavPanel, BadFiles) {
  const std::string junk = tn::test::TempPath("junk.tnr");
  std::FILE* f = std::fopen(junk.c_str(), "w");
  std::fputs("not a recording at all", f);
  std::fclose(f);
  auto r = Tnav("panel --replay " + junk + " --port 0");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("tnav panel: error: cannot replay " + junk), std::string::npos) << r.err;
  r = Tnav("panel --replay " + tn::test::TempPath("missing.tnr") + " --port 0");
  EXPECT_EQ(r.exit_code, 1);
  r = Tnav("panel --serial /nonexistent/ttyUSB9 --port 0");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("cannot open /nonexistent/ttyUSB9"), std::string::npos) << r.err;
}

/// `tnav panel --replay` running in the background on a free port.
class PanelServer : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string rec = tn::test::TempPath("drive.tnr");
    ASSERT_EQ(tn::test::RunShell(kTnav + " log synth " + rec + " --duration-s 20 >/dev/null 2>&1").exit_code, 0);
    int out[2];
    ASSERT_EQ(::pipe(out), 0);
    pid_ = ::fork();
    ASSERT_GE(pid_, 0);
    if (pid_ == 0) {
      ::dup2(out[1], 1);
      ::close(out[0]);
      ::execl(kTnav.c_str(), "tnav", "panel", "--replay", rec.c_str(), "--speed", "4", "--port", "0",
              static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::close(out[1]);
    std::string line;
    char ch = 0;
    while (::read(out[0], &ch, 1) == 1 && ch != '\n') line += ch;
    ::close(out[0]);
    const std::size_t at = line.find("127.0.0.1:");
    ASSERT_NE(at, std::string::npos) << line;
    port_ = std::stoi(line.substr(at + 10));
  }
  void TearDown() override {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      int st = 0;
      ::waitpid(pid_, &st, 0);
      EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << "tnav panel did not stop cleanly on SIGTERM";
    }
  }
  int Connect() const {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port_));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    EXPECT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    return fd;
  }
  /// Sends `request`, reads until the server closes or `want` bytes arrived (2 s at most).
  std::string Exchange(int fd, const std::string& request, std::size_t want = SIZE_MAX) const {
    if (!request.empty()) {
      EXPECT_EQ(::send(fd, request.data(), request.size(), MSG_NOSIGNAL), static_cast<ssize_t>(request.size()));
    }
    std::string got;
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(2);
    while (got.size() < want && std::chrono::steady_clock::now() < until) {
      pollfd p{fd, POLLIN, 0};
      if (::poll(&p, 1, 100) <= 0) continue;
      char buf[4096];
      const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
      if (n <= 0) break;
      got.append(buf, static_cast<std::size_t>(n));
    }
    return got;
  }
  std::string Get(const std::string& request) const {
    const int fd = Connect();
    const std::string r = Exchange(fd, request);
    ::close(fd);
    return r;
  }
  pid_t pid_ = -1;
  int port_ = 0;
};

TEST_F(PanelServer, HttpAndWebSocket) {
  EXPECT_EQ(Get("GET / HTTP/1.1\r\nHost: x\r\n\r\n").substr(0, 15), "HTTP/1.1 200 OK");
  EXPECT_NE(Get("GET / HTTP/1.1\r\n\r\n").find("<canvas id=\"adi\""), std::string::npos);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const std::string state = Get("GET /state HTTP/1.1\r\n\r\n");
  EXPECT_NE(state.find("application/json"), std::string::npos);
  EXPECT_NE(state.find("\"source\":\"replay\""), std::string::npos) << state;
  EXPECT_EQ(Get("GET /nope HTTP/1.1\r\n\r\n").substr(0, 12), "HTTP/1.1 404");

  // RFC 6455 section 1.3's key and accept value; then text frames with the solution.
  const int fd = Connect();
  const std::string hs = Exchange(fd,
                                  "GET /ws HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                                  "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n",
                                  600);
  EXPECT_EQ(hs.substr(0, 34), "HTTP/1.1 101 Switching Protocols\r\n");
  EXPECT_NE(hs.find("Sec-WebSocket-Accept: s3pPLMBiTxaQ9kYGzzhZRbK+xOo=\r\n"), std::string::npos) << hs;
  const std::size_t body = hs.find("\r\n\r\n") + 4;
  ASSERT_GT(hs.size(), body + 4);
  EXPECT_EQ(static_cast<unsigned char>(hs[body]), 0x81u);  // FIN + text
  EXPECT_EQ(static_cast<unsigned char>(hs[body + 1]), 126u);  // 16-bit length: ~700-byte JSON
  EXPECT_EQ(hs.substr(body + 4, 19), "{\"source\":\"replay\",");
  // A masked close frame (code 1000): the server answers with a close frame and hangs up.
  const std::string close_frame("\x88\x82\x01\x02\x03\x04\x02\xEA", 8);
  const std::string rest = Exchange(fd, close_frame);
  EXPECT_NE(rest.find(std::string("\x88\x02\x03\xE8", 4)), std::string::npos);
  ::close(fd);
}

TEST_F(PanelServer, BadRequestsAreClosedAndTheServerKeepsServing) {
  EXPECT_EQ(Get("POST / HTTP/1.1\r\n\r\n").substr(0, 12), "HTTP/1.1 405");
  EXPECT_EQ(Get("garbage\r\n\r\n").substr(0, 12), "HTTP/1.1 400");
  EXPECT_EQ(Get("GET / HTTP/1.1\r\nX: " + std::string(9000, 'a') + "\r\n\r\n").substr(0, 12), "HTTP/1.1 431");
  EXPECT_EQ(Get("GET /ws HTTP/1.1\r\n\r\n").substr(0, 12), "HTTP/1.1 400");  // no upgrade headers
  // An unmasked client frame after the handshake: close frame 1002 (protocol error).
  const int fd = Connect();
  Exchange(fd,
           "GET /ws HTTP/1.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: "
           "dGhlIHNhbXBsZSBub25jZQ==\r\n\r\n",
           200);
  const std::string reply = Exchange(fd, std::string("\x81\x05Hello", 7));
  EXPECT_NE(reply.find(std::string("\x88\x02\x03\xEA", 4)), std::string::npos);
  ::close(fd);
  // A client that connects and says nothing does not hold the others up.
  const int idle = Connect();
  EXPECT_EQ(Get("GET / HTTP/1.1\r\n\r\n").substr(0, 15), "HTTP/1.1 200 OK");
  ::close(idle);
}

}  // namespace
