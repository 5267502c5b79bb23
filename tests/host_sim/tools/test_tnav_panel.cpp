// `tnav panel` end to end without a browser (docs/panel.md): bad arguments and files are refused with a clear
// error (an ordinary file as --serial is never written, a FIFO as --replay never blocks); the running server
// answers HTTP and the RFC 6455 handshake (the accept key of section 1.3), sends the solution as text frames,
// and survives bad requests and bad client frames (each closed, the server keeps serving). The security model
// (docs/panel.md "Security model"): a Host other than 127.0.0.1/localhost with the port (DNS rebinding) is
// 421, another page's Origin 403, /ws and /state need the printed token, RFC 6455's protocol errors close
// with 1002/1009, and unfinished requests neither hold every slot nor stay past the request timeout.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "tests/host_sim/tool_run.hpp"

namespace {

const std::string kTnav = std::string(TETRANAV_BIN_DIR) + "/tnav";

tn::test::ToolResult Tnav(const std::string& args) { return tn::test::RunCommand(kTnav + " " + args); }

/// `tnav ARGS` sent SIGTERM after `term_s` seconds if it still runs, and SIGKILL 1 s later.
tn::test::ToolResult TnavBounded(const std::string& args, int term_s) {
  return tn::test::RunCommand("{ " + kTnav + " " + args + " & p=$!; (sleep " + std::to_string(term_s) +
                              "; kill $p; sleep 1; kill -9 $p) >/dev/null 2>&1 & w=$!; wait $p; e=$?; "
                              "kill $w 2>/dev/null; exit $e; }");
}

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
      {"--replay a.tnr --request-timeout-s 0", "bad --request-timeout-s"},
  };
  for (const auto& c : cases) {
    // --port 0 (any free port) unless the case sets the port itself (an option given twice is its own error).
    const bool has_port = c.first.find("--port") != std::string::npos;
    const auto r = Tnav("panel " + c.first + (has_port ? "" : " --port 0"));
    EXPECT_EQ(r.exit_code, 2) << c.first;
    EXPECT_NE(r.err.find("tnav panel: error: " + c.second), std::string::npos) << c.first << ": " << r.err;
  }
  // A token given in the environment goes into URLs as it is: short or with other characters, it is refused.
  for (const char* token : {"short", "0123456789abcdef&x=1", "0123456789abcdef 0123"}) {
    const auto r = tn::test::RunCommand("TNAV_PANEL_TOKEN='" + std::string(token) + "' " + kTnav +
                                        " panel --replay a.tnr --port 0");
    EXPECT_EQ(r.exit_code, 2) << token;
    EXPECT_NE(r.err.find("tnav panel: error: bad TNAV_PANEL_TOKEN"), std::string::npos)
        << token << ": " << r.err;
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

// --settings (the unit's stored settings, as tetranav-sim --settings) goes with --replay only; a file that
// cannot hold them (a directory, one of another size) is refused with exit 1 and left as it was.
TEST(TnavPanel, SettingsNeedAReplayAndAUsableFile) {
  auto r = Tnav("panel --serial /dev/null --settings x.bin --port 0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("tnav panel: error: --settings needs --replay"), std::string::npos) << r.err;
  const std::string rec = tn::test::TempPath("settings_drive.tnr");
  ASSERT_EQ(tn::test::RunShell(kTnav + " log synth " + rec + " --duration-s 2 >/dev/null 2>&1").exit_code, 0);
  const std::string small = tn::test::TempPath("small_settings.bin");
  std::FILE* f = std::fopen(small.c_str(), "w");
  std::fputs("100 bytes are not two 4 KB slots", f);
  std::fclose(f);
  r = TnavBounded("panel --replay " + rec + " --settings " + small + " --port 0", 3);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("tnav panel: error: --settings: "), std::string::npos) << r.err;
  EXPECT_EQ(tn::test::ReadWholeFile(small), "100 bytes are not two 4 KB slots");
  r = TnavBounded("panel --replay " + rec + " --settings " + tn::test::ProcessTempDir() + " --port 0", 3);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("is a directory"), std::string::npos) << r.err;
}

// The panel types console commands into --serial: an ordinary file (here a recording's copy) or a device that
// is not a terminal is refused and left as it was. `timeout` bounds the run should the file be taken.
TEST(TnavPanel, SerialRefusesWhatIsNotATerminal) {
  const std::string rec = tn::test::TempPath("keep.tnr");
  ASSERT_EQ(tn::test::RunShell(kTnav + " log synth " + rec + " --duration-s 2 >/dev/null 2>&1").exit_code, 0);
  const std::string before = tn::test::ReadWholeFile(rec);
  ASSERT_GT(before.size(), 64u);
  auto r = TnavBounded("panel --serial " + rec + " --port 0 --rate-hz 10", 1);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("tnav panel: error: cannot open " + rec + ": not a terminal"), std::string::npos)
      << r.err;
  EXPECT_EQ(tn::test::ReadWholeFile(rec), before) << "the file given as --serial was written";
  r = TnavBounded("panel --serial /dev/null --port 0", 1);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("not a terminal"), std::string::npos) << r.err;
}

// A FIFO as --replay: refused at once without waiting for a writer (it used to block in open(2), deaf to
// SIGINT and SIGTERM). The run is bounded: SIGTERM after 3 s, SIGKILL 1 s later.
TEST(TnavPanel, ReplayRefusesAFifo) {
  const std::string fifo = tn::test::TempPath("replay.fifo");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = TnavBounded("panel --replay " + fifo + " --port 0", 3);
  const double took_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("tnav panel: error: cannot replay " + fifo + ": '" + fifo +
                       "' is a FIFO, not a regular file"),
            std::string::npos)
      << r.err;
  EXPECT_LT(took_s, 2.5);
}

/// `tnav panel --replay` running in the background on a free port; token_ is the one of the printed URL.
class PanelServer : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string rec = tn::test::TempPath("drive.tnr");
    ASSERT_EQ(tn::test::RunShell(kTnav + " log synth " + rec + " --duration-s 20 >/dev/null 2>&1").exit_code,
              0);
    std::vector<std::string> args = {"tnav", "panel", "--replay", rec, "--speed", "4", "--port", "0"};
    args.insert(args.end(), extra_args_.begin(), extra_args_.end());
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(&a[0]);
    argv.push_back(nullptr);
    int out[2];
    ASSERT_EQ(::pipe(out), 0);
    pid_ = ::fork();
    ASSERT_GE(pid_, 0);
    if (pid_ == 0) {
      ::dup2(out[1], 1);
      ::close(out[0]);
      ::execv(kTnav.c_str(), argv.data());
      ::_exit(127);
    }
    ::close(out[1]);
    char ch = 0;
    while (::read(out[0], &ch, 1) == 1 && ch != '\n') line_ += ch;
    ::close(out[0]);
    const std::size_t at = line_.find("http://127.0.0.1:");
    ASSERT_NE(at, std::string::npos) << line_;
    port_ = std::stoi(line_.substr(at + 17));
    const std::size_t tok = line_.find("/?token=");
    if (tok != std::string::npos) token_ = line_.substr(tok + 8, line_.find(' ', tok) - tok - 8);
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
  /// Sends `request`, reads until the server closes or `want` bytes arrived (`wait_ms` at most).
  std::string Exchange(int fd, const std::string& request, std::size_t want = SIZE_MAX,
                       int wait_ms = 2000) const {
    if (!request.empty()) {
      EXPECT_EQ(::send(fd, request.data(), request.size(), MSG_NOSIGNAL),
                static_cast<ssize_t>(request.size()));
    }
    std::string got;
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(wait_ms);
    while (got.size() < want && std::chrono::steady_clock::now() < until) {
      pollfd p{fd, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0) continue;
      char buf[4096];
      const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
      if (n <= 0) break;
      got.append(buf, static_cast<std::size_t>(n));
    }
    return got;
  }
  std::string Get(const std::string& request, std::size_t want = SIZE_MAX) const {
    const int fd = Connect();
    const std::string r = Exchange(fd, request, want);
    ::close(fd);
    return r;
  }
  /// "Host: 127.0.0.1:PORT\r\n", what a browser at the printed URL sends.
  std::string Host() const { return "Host: 127.0.0.1:" + std::to_string(port_) + "\r\n"; }
  /// A GET of `target` with the browser's Host and `headers`.
  std::string Request(const std::string& target, const std::string& headers = "") const {
    return "GET " + target + " HTTP/1.1\r\n" + Host() + headers + "\r\n";
  }
  /// The RFC 6455 section 1.3 handshake for `target` with `headers` (Host included there).
  static std::string Upgrade(const std::string& target, const std::string& headers) {
    return "GET " + target + " HTTP/1.1\r\n" + headers +
           "Upgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
           "Sec-WebSocket-Version: 13\r\n\r\n";
  }
  std::string WsTarget() const { return "/ws?token=" + token_; }
  /// A connection after a good handshake (its 101 and first frame read).
  int OpenWebSocket() const {
    const int fd = Connect();
    const std::string hs = Exchange(fd, Upgrade(WsTarget(), Host()), 400);
    EXPECT_EQ(hs.substr(0, 12), "HTTP/1.1 101") << hs;
    return fd;
  }
  std::vector<std::string> extra_args_;
  std::string line_, token_;
  pid_t pid_ = -1;
  int port_ = 0;
};

/// The close frame (FIN + opcode 8, status `code`) a server sends (RFC 6455 sections 5.5.1, 7.4.1).
std::string CloseFrame(int code) {
  const char f[4] = {static_cast<char>(0x88), 2, static_cast<char>(code >> 8),
                     static_cast<char>(code & 0xFF)};
  return std::string(f, 4);
}
/// A masked client frame: first byte `b0` (FIN, RSV, opcode), payload `payload` (mask 01 02 03 04).
std::string ClientFrame(unsigned b0, const std::string& payload) {
  std::string f(1, static_cast<char>(b0));
  const std::size_t n = payload.size();
  if (n < 126) {
    f += static_cast<char>(0x80 | n);
  } else {
    f += static_cast<char>(0x80 | 126);
    f += static_cast<char>(n >> 8);
    f += static_cast<char>(n & 0xFF);
  }
  const char mask[4] = {1, 2, 3, 4};
  f.append(mask, 4);
  for (std::size_t i = 0; i < n; ++i) f += static_cast<char>(payload[i] ^ mask[i % 4]);
  return f;
}

TEST_F(PanelServer, HttpAndWebSocket) {
  EXPECT_EQ(Get(Request("/")).substr(0, 15), "HTTP/1.1 200 OK");
  EXPECT_NE(Get(Request("/")).find("<canvas id=\"adi\""), std::string::npos);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const std::string state = Get(Request("/state?token=" + token_));
  EXPECT_NE(state.find("application/json"), std::string::npos);
  EXPECT_NE(state.find("\"source\":\"replay\""), std::string::npos) << state;
  EXPECT_EQ(Get(Request("/nope")).substr(0, 12), "HTTP/1.1 404");

  // RFC 6455 section 1.3's key and accept value; then text frames with the solution.
  const int fd = Connect();
  const std::string hs = Exchange(fd, Upgrade(WsTarget(), Host()), 600);
  EXPECT_EQ(hs.substr(0, 34), "HTTP/1.1 101 Switching Protocols\r\n");
  EXPECT_NE(hs.find("Sec-WebSocket-Accept: s3pPLMBiTxaQ9kYGzzhZRbK+xOo=\r\n"), std::string::npos) << hs;
  const std::size_t body = hs.find("\r\n\r\n") + 4;
  ASSERT_GT(hs.size(), body + 4);
  EXPECT_EQ(static_cast<unsigned char>(hs[body]), 0x81u);     // FIN + text
  EXPECT_EQ(static_cast<unsigned char>(hs[body + 1]), 126u);  // 16-bit length: ~700-byte JSON
  EXPECT_EQ(hs.substr(body + 4, 19), "{\"source\":\"replay\",");
  // A masked ping is answered with a pong carrying its payload (sections 5.5.2, 5.5.3).
  const std::string pong = Exchange(fd, ClientFrame(0x89, "abc"), SIZE_MAX, 300);
  EXPECT_NE(pong.find(std::string("\x8A\x03", 2) + "abc"), std::string::npos);
  // A masked close frame (code 1000): the server answers with a close frame and hangs up.
  const std::string rest = Exchange(fd, ClientFrame(0x88, std::string("\x03\xE8", 2)));
  EXPECT_NE(rest.find(CloseFrame(1000)), std::string::npos);
  ::close(fd);
}

TEST_F(PanelServer, BadRequestsAreClosedAndTheServerKeepsServing) {
  EXPECT_EQ(Get("POST / HTTP/1.1\r\n" + Host() + "\r\n").substr(0, 12), "HTTP/1.1 405");
  EXPECT_EQ(Get("garbage\r\n\r\n").substr(0, 12), "HTTP/1.1 400");
  EXPECT_EQ(Get(Request("/", "X: " + std::string(9000, 'a') + "\r\n")).substr(0, 12), "HTTP/1.1 431");
  EXPECT_EQ(Get(Request(WsTarget())).substr(0, 12), "HTTP/1.1 400");  // no upgrade headers
  // An unmasked client frame after the handshake: close frame 1002 (protocol error).
  const int fd = OpenWebSocket();
  const std::string reply = Exchange(fd, std::string("\x81\x05Hello", 7));
  EXPECT_NE(reply.find(CloseFrame(1002)), std::string::npos);
  ::close(fd);
  // A client that connects and says nothing does not hold the others up.
  const int idle = Connect();
  EXPECT_EQ(Get(Request("/")).substr(0, 15), "HTTP/1.1 200 OK");
  ::close(idle);
}

// DNS rebinding: a page of evil.example whose name now resolves to 127.0.0.1 sends its own name as Host.
// Only 127.0.0.1:PORT and localhost:PORT are answered (421 Misdirected Request, RFC 9110 section 15.5.20).
TEST_F(PanelServer, HostOtherThanTheServersIsRefused) {
  const std::string port = std::to_string(port_);
  const std::string other_port = std::to_string(port_ == 65535 ? 1 : port_ + 1);
  for (const std::string& host : std::vector<std::string>{
           "evil.example:" + port, "evil.example", "127.0.0.1", "127.0.0.1:" + other_port,
           "localhost.evil.example:" + port, "127.0.0.2:" + port}) {
    EXPECT_EQ(Get("GET / HTTP/1.1\r\nHost: " + host + "\r\n\r\n").substr(0, 12), "HTTP/1.1 421") << host;
    const std::string ws = Get(Upgrade(WsTarget(), "Host: " + host + "\r\n"));
    EXPECT_EQ(ws.substr(0, 12), "HTTP/1.1 421") << host;
    EXPECT_EQ(ws.find("lat_deg"), std::string::npos) << host;
    EXPECT_EQ(Get("GET /state?token=" + token_ + " HTTP/1.1\r\nHost: " + host + "\r\n\r\n").substr(0, 12),
              "HTTP/1.1 421")
        << host;
  }
  EXPECT_EQ(Get("GET / HTTP/1.1\r\n\r\n").substr(0, 12), "HTTP/1.1 400");  // HTTP/1.1 without Host
  EXPECT_EQ(Get("GET / HTTP/1.1\r\nHost: localhost:" + port + "\r\n\r\n").substr(0, 12), "HTTP/1.1 200");
  EXPECT_EQ(Get(Upgrade(WsTarget(), "Host: LocalHost:" + port + "\r\n"), 12).substr(0, 12), "HTTP/1.1 101");
}

// Another web page the user has open (its Origin is its own) may not read the feed: 403, and no frame.
TEST_F(PanelServer, OriginOtherThanThePanelsIsRefused) {
  const std::string port = std::to_string(port_);
  const std::string other_port = std::to_string(port_ == 65535 ? 1 : port_ + 1);
  for (const std::string& origin :
       std::vector<std::string>{"http://evil.example", "null", "https://127.0.0.1:" + port,
                                "http://127.0.0.1:" + other_port, "http://127.0.0.1", "file://"}) {
    const std::string ws = Get(Upgrade(WsTarget(), Host() + "Origin: " + origin + "\r\n"));
    EXPECT_EQ(ws.substr(0, 12), "HTTP/1.1 403") << origin;
    EXPECT_EQ(ws.find("lat_deg"), std::string::npos) << origin << ": " << ws;
    EXPECT_EQ(Get(Request("/state?token=" + token_, "Origin: " + origin + "\r\n")).substr(0, 12),
              "HTTP/1.1 403")
        << origin;
  }
  for (const std::string& origin :
       std::vector<std::string>{"http://127.0.0.1:" + port, "http://localhost:" + port}) {
    const std::string hs = Get(Upgrade(WsTarget(), Host() + "Origin: " + origin + "\r\n"), 12);
    EXPECT_EQ(hs.substr(0, 12), "HTTP/1.1 101") << origin;
  }
}

// The printed URL carries a random token (32 hex digits); the feed and /state need it, the page does not.
TEST_F(PanelServer, TokenIsRequired) {
  ASSERT_EQ(token_.size(), 32u) << line_;
  EXPECT_EQ(token_.find_first_not_of("0123456789abcdef"), std::string::npos) << token_;
  std::string wrong = token_;
  wrong[5] = wrong[5] == '0' ? '1' : '0';
  for (const std::string& target :
       std::vector<std::string>{"/ws", "/ws?token=", "/ws?token=" + wrong, "/ws?token=" + token_ + "0",
                                "/ws?x=" + token_, "/ws?token=" + token_ + "&token=" + wrong}) {
    const std::string ws = Get(Upgrade(target, Host()));
    EXPECT_EQ(ws.substr(0, 12), "HTTP/1.1 403") << target;
    EXPECT_EQ(ws.find("lat_deg"), std::string::npos) << target;
    const std::string state_target = "/state" + target.substr(3);
    EXPECT_EQ(Get(Request(state_target)).substr(0, 12), "HTTP/1.1 403") << state_target;
  }
  EXPECT_EQ(Get(Upgrade("/ws?x=1&token=" + token_, Host()), 12).substr(0, 12), "HTTP/1.1 101");
  EXPECT_EQ(Get(Request("/")).substr(0, 12), "HTTP/1.1 200");
}

// RFC 6455 section 5: reserved opcodes, reserved bits, control frames over 125 bytes or fragmented, and a
// continuation without a message are protocol errors (close 1002); a frame above the 4 KB limit is 1009.
TEST_F(PanelServer, WebSocketProtocolErrorsClose) {
  const std::pair<std::string, int> cases[] = {
      {ClientFrame(0x83, "x"), 1002},                     // reserved data opcode 0x3
      {ClientFrame(0x87, ""), 1002},                      // 0x7
      {ClientFrame(0x8B, ""), 1002},                      // reserved control opcode 0xB
      {ClientFrame(0x8F, "x"), 1002},                     // 0xF
      {ClientFrame(0xC1, "x"), 1002},                     // RSV1 without an extension
      {ClientFrame(0x89, std::string(126, 'p')), 1002},   // ping over 125 bytes
      {ClientFrame(0x09, "p"), 1002},                     // fragmented ping (FIN clear)
      {ClientFrame(0x80, "x"), 1002},                     // continuation without a message
      {ClientFrame(0x88, "x"), 1002},                     // close with a 1-byte body
      {ClientFrame(0x81, std::string(5000, 't')), 1009},  // text above 4 KB
  };
  for (const auto& c : cases) {
    const int fd = OpenWebSocket();
    const std::string reply = Exchange(fd, c.first);  // until the server hangs up (2 s at most)
    const std::size_t at = reply.find(CloseFrame(c.second));
    EXPECT_NE(at, std::string::npos) << "case " << (&c - cases) << " want " << c.second;
    if (at != std::string::npos) {
      EXPECT_EQ(reply.size(), at + 4) << "the connection ends after the close frame, case " << (&c - cases);
    }
    ::close(fd);
  }
  // Still serving, and a fragmented text message with a ping between its frames is fine (section 5.4).
  const int fd = OpenWebSocket();
  const std::string reply = Exchange(
      fd, ClientFrame(0x01, "he") + ClientFrame(0x89, "hi") + ClientFrame(0x80, "llo"), SIZE_MAX, 300);
  EXPECT_NE(reply.find(std::string("\x8A\x02hi", 4)), std::string::npos);
  EXPECT_EQ(reply.find(std::string("\x88\x02", 2)), std::string::npos);
  ::close(fd);
}

/// The server with a 1 s request timeout.
class PanelServerShortTimeout : public PanelServer {
 protected:
  PanelServerShortTimeout() { extra_args_ = {"--request-timeout-s", "1"}; }
};

// Twenty clients that start a request and never finish it (more than the 16 slots): a new client still gets
// the page at once (the oldest unfinished request gives up its slot), and the ones left are closed once the
// 1 s timeout has passed (408). All on 127.0.0.1, every wait bounded.
TEST_F(PanelServerShortTimeout, UnfinishedRequestsDoNotHoldTheSlots) {
  std::vector<int> idle;
  const std::string partial = "GET / HTTP/1.1\r\n" + Host();
  for (int i = 0; i < 20; ++i) {
    idle.push_back(Connect());
    EXPECT_EQ(::send(idle.back(), partial.data(), partial.size(), MSG_NOSIGNAL),
              static_cast<ssize_t>(partial.size()));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // all accepted and holding their slots
  const auto t0 = std::chrono::steady_clock::now();
  const int fresh = Connect();
  const std::string page = Exchange(fresh, Request("/"), SIZE_MAX, 900);
  const double took_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ::close(fresh);
  EXPECT_EQ(page.substr(0, 15), "HTTP/1.1 200 OK") << "a new client got no page while 20 requests hang";
  EXPECT_NE(page.find("</html>"), std::string::npos);
  EXPECT_LT(took_s, 0.9);
  // The newest unfinished one: closed by the server once its second is up (408, then end of stream).
  const std::string timed_out = Exchange(idle.back(), "", SIZE_MAX, 3000);
  EXPECT_EQ(timed_out.substr(0, 12), "HTTP/1.1 408") << timed_out;
  for (const int fd : idle) ::close(fd);
}

TEST_F(PanelServer, SigintStopsTheServer) {
  ASSERT_EQ(::kill(pid_, SIGINT), 0);
  int st = 0;
  pid_t done = 0;
  for (int i = 0; i < 40 && done == 0; ++i) {  // 2 s at most
    done = ::waitpid(pid_, &st, WNOHANG);
    if (done == 0) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (done == 0) ::kill(pid_, SIGKILL);
  ::waitpid(pid_, &st, 0);
  pid_ = -1;
  EXPECT_NE(done, 0) << "tnav panel still running 2 s after SIGINT";
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0);
}

}  // namespace
