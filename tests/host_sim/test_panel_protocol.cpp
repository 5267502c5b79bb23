// The pure parts of `tnav panel` (host_sim/panel_protocol.hpp): SHA-1 against FIPS 180-2's examples, base64
// against RFC 4648's vectors, the handshake and frames against RFC 6455's worked examples; the console-line
// parser against the real application's POS/ATT/AIR/CAL/STATUS output during a replay, compared with the
// solution tetranav-sim writes for the same instants; bad lines change nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "host_sim/panel_protocol.hpp"
#include "tests/host_sim/tool_run.hpp"

namespace {

namespace panel = tn::host::panel;

std::string Hex(const std::uint8_t* d, std::size_t n) {
  static const char* k = "0123456789abcdef";
  std::string s;
  for (std::size_t i = 0; i < n; ++i) {
    s += k[d[i] >> 4];
    s += k[d[i] & 15];
  }
  return s;
}
std::string Sha1Hex(const std::string& m) {
  std::uint8_t d[20];
  panel::Sha1(m.data(), m.size(), d);
  return Hex(d, 20);
}
std::string B64(const std::string& m) {
  return panel::Base64(reinterpret_cast<const std::uint8_t*>(m.data()), m.size());
}

TEST(PanelSha1, Fips180Examples) {
  EXPECT_EQ(Sha1Hex(""), "da39a3ee5e6b4b0d3255bfef95601890afd80709");
  EXPECT_EQ(Sha1Hex("abc"), "a9993e364706816aba3e25717850c26c9cd0d89d");
  EXPECT_EQ(Sha1Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "84983e441c3bd26ebaae4aa1f95129e5e54670f1");
  EXPECT_EQ(Sha1Hex(std::string(1000000, 'a')), "34aa973cd4c4daa4f61eeb2bdbad27316534016f");
}

TEST(PanelBase64, Rfc4648Vectors) {
  EXPECT_EQ(B64(""), "");
  EXPECT_EQ(B64("f"), "Zg==");
  EXPECT_EQ(B64("fo"), "Zm8=");
  EXPECT_EQ(B64("foo"), "Zm9v");
  EXPECT_EQ(B64("foob"), "Zm9vYg==");
  EXPECT_EQ(B64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(B64("foobar"), "Zm9vYmFy");
}

TEST(PanelWebSocket, Rfc6455HandshakeExample) {
  // RFC 6455 section 1.3.
  EXPECT_EQ(panel::WebSocketAccept("dGhlIHNhbXBsZSBub25jZQ=="), "s3pPLMBiTxaQ9kYGzzhZRbK+xOo=");
}

TEST(PanelWebSocket, Rfc6455FrameExamples) {
  // Section 5.7: a single-frame unmasked text message "Hello".
  EXPECT_EQ(panel::WebSocketFrame(1, "Hello"), std::string("\x81\x05Hello", 7));
  // 256 bytes: 16-bit length (the example "0x82 0x7E 0x0100" is binary; ours is text).
  const std::string f = panel::WebSocketFrame(1, std::string(256, 'x'));
  ASSERT_EQ(f.size(), 4u + 256u);
  EXPECT_EQ(f.substr(0, 4), std::string("\x81\x7E\x01\x00", 4));
  const std::string big = panel::WebSocketFrame(1, std::string(70000, 'y'));
  EXPECT_EQ(big.substr(0, 10), std::string("\x81\x7F\x00\x00\x00\x00\x00\x01\x11\x70", 10));

  // Section 5.7: a single-frame masked text message "Hello".
  const std::uint8_t masked[] = {0x81, 0x85, 0x37, 0xfa, 0x21, 0x3d, 0x7f, 0x9f, 0x4d, 0x51, 0x58};
  panel::ClientFrame frame;
  std::size_t used = 0;
  ASSERT_EQ(panel::ParseClientFrame(masked, sizeof masked, 4096, frame, used), panel::FrameParse::kFrame);
  EXPECT_EQ(frame.opcode, 1);
  EXPECT_TRUE(frame.fin);
  EXPECT_EQ(frame.payload, "Hello");
  EXPECT_EQ(used, sizeof masked);
  for (std::size_t n = 0; n < sizeof masked; ++n) {
    EXPECT_EQ(panel::ParseClientFrame(masked, n, 4096, frame, used), panel::FrameParse::kNeedMore) << n;
  }
  // Unmasked client frame, reserved bits, too long: refused.
  const std::uint8_t unmasked[] = {0x81, 0x05, 'H', 'e', 'l', 'l', 'o'};
  EXPECT_EQ(panel::ParseClientFrame(unmasked, sizeof unmasked, 4096, frame, used), panel::FrameParse::kBad);
  std::uint8_t rsv[sizeof masked];
  std::copy(masked, masked + sizeof masked, rsv);
  rsv[0] |= 0x40;
  EXPECT_EQ(panel::ParseClientFrame(rsv, sizeof rsv, 4096, frame, used), panel::FrameParse::kBad);
  EXPECT_EQ(panel::ParseClientFrame(masked, sizeof masked, 4, frame, used), panel::FrameParse::kTooBig);
  const std::uint8_t huge[] = {0x81, 0xFF, 0x7F, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0, 0, 0, 0};
  EXPECT_EQ(panel::ParseClientFrame(huge, sizeof huge, 4096, frame, used), panel::FrameParse::kTooBig);
  // Section 5.2: the 64-bit length's most significant bit must be 0.
  const std::uint8_t msb[] = {0x81, 0xFF, 0x80, 0, 0, 0, 0, 0, 0, 5, 0, 0, 0, 0};
  EXPECT_EQ(panel::ParseClientFrame(msb, sizeof msb, 4096, frame, used), panel::FrameParse::kBad);
}

// Section 5.2's opcode table: 0x0-0x2 data, 0x8-0xA control; 0x3-0x7 and 0xB-0xF are reserved. Section 5.5:
// control frames carry at most 125 bytes and are not fragmented. All refused from the first two bytes.
TEST(PanelWebSocket, ReservedOpcodesAndBadControlFrames) {
  panel::ClientFrame frame;
  std::size_t used = 0;
  for (int op = 0; op < 16; ++op) {
    const std::uint8_t f[] = {static_cast<std::uint8_t>(0x80 | op), 0x80, 0, 0, 0, 0};
    const bool reserved = (op >= 0x3 && op <= 0x7) || op >= 0xB;
    EXPECT_EQ(panel::ParseClientFrame(f, sizeof f, 4096, frame, used),
              reserved ? panel::FrameParse::kBad : panel::FrameParse::kFrame)
        << op;
    EXPECT_EQ(panel::ParseClientFrame(f, 2, 4096, frame, used),
              reserved ? panel::FrameParse::kBad : panel::FrameParse::kNeedMore)
        << op;
  }
  for (const int op : {0x8, 0x9, 0xA}) {
    const std::uint8_t long126[] = {static_cast<std::uint8_t>(0x80 | op), 0x80 | 126};
    EXPECT_EQ(panel::ParseClientFrame(long126, 2, 4096, frame, used), panel::FrameParse::kBad) << op;
    const std::uint8_t unfinished[] = {static_cast<std::uint8_t>(op), 0x80};
    EXPECT_EQ(panel::ParseClientFrame(unfinished, 2, 4096, frame, used), panel::FrameParse::kBad) << op;
    std::string ok(1, static_cast<char>(0x80 | op));
    ok += static_cast<char>(0x80 | 125);
    ok += std::string(4 + 125, '\0');
    EXPECT_EQ(panel::ParseClientFrame(reinterpret_cast<const std::uint8_t*>(ok.data()), ok.size(), 4096,
                                      frame, used),
              panel::FrameParse::kFrame)
        << op;
  }
}

/// A masked client frame (mask 0: payload as is) with first byte `b0`.
std::string Masked(unsigned b0, const std::string& payload) {
  std::string f(1, static_cast<char>(b0));
  f += static_cast<char>(0x80 | payload.size());  // short payloads only
  f += std::string(4, '\0');
  return f + payload;
}

std::string Consume(panel::WebSocketSession& ws, const std::string& in, std::size_t* used = nullptr) {
  std::string out;
  const std::size_t n = ws.Consume(reinterpret_cast<const std::uint8_t*>(in.data()), in.size(), out);
  if (used != nullptr) *used = n;
  return out;
}

TEST(PanelWebSocket, SessionAnswersAndClosesAsRfc6455Says) {
  // Ping -> pong with the same payload (5.5.3); pong and text ignored; close 1000 echoed (5.5.1).
  panel::WebSocketSession ws(4096);
  std::size_t used = 0;
  EXPECT_EQ(Consume(ws, Masked(0x89, "abc") + Masked(0x8A, "x") + Masked(0x81, "hi") + Masked(0x89, "")),
            std::string("\x8A\x03", 2) + "abc" + std::string("\x8A\x00", 2));
  EXPECT_FALSE(ws.closed());
  EXPECT_EQ(Consume(ws, Masked(0x88, std::string("\x03\xE8", 2) + "bye"), &used),
            std::string("\x88\x02\x03\xE8", 4));
  EXPECT_TRUE(ws.closed());
  // Half a frame waits; nothing is consumed.
  panel::WebSocketSession part(4096);
  EXPECT_EQ(Consume(part, Masked(0x89, "abc").substr(0, 7), &used), "");
  EXPECT_EQ(used, 0u);
  // Fragmentation (5.4): a ping between the fragments of a message is fine; a continuation without a message,
  // or a new message inside one, is a protocol error (1002 = 0x03EA).
  panel::WebSocketSession frag(4096);
  EXPECT_EQ(Consume(frag, Masked(0x01, "he") + Masked(0x89, "p") + Masked(0x00, "l") + Masked(0x80, "lo")),
            std::string("\x8A\x01p", 3));
  EXPECT_FALSE(frag.closed());
  const std::string k1002("\x88\x02\x03\xEA", 4);
  const std::string bad[] = {
      Masked(0x80, "x"),                      // continuation, no message open
      Masked(0x01, "a") + Masked(0x81, "b"),  // new text inside a fragmented one
      Masked(0x88, "x"),                      // close with a 1-byte body
      Masked(0x88, "\x03\xE7"),               // close code 999
      Masked(0x88, "\x03\xED"),               // 1005: may not be sent (7.4.1)
      Masked(0x83, ""),                       // reserved opcode
      std::string("\x81\x01x", 3),            // unmasked
  };
  for (const std::string& in : bad) {
    panel::WebSocketSession s(4096);
    EXPECT_EQ(Consume(s, in + Masked(0x89, "after"), &used), k1002) << &in - bad;
    EXPECT_TRUE(s.closed());
    EXPECT_EQ(used, in.size() + 11) << "everything after the error is discarded";
    EXPECT_EQ(Consume(s, Masked(0x89, "x")), "") << "nothing more once closed";
  }
  panel::WebSocketSession big(16);
  EXPECT_EQ(Consume(big, Masked(0x81, std::string(17, 'x'))), std::string("\x88\x02\x03\xF1", 4));  // 1009
}

// ---- HTTP and the access rules ------------------------------------------------------------------------

panel::HttpParse Parse(const std::string& head, panel::HttpRequest& req) {
  std::size_t used = 0;
  return panel::ParseHttpRequest(head.data(), head.size(), 8192, req, used);
}

TEST(PanelHttp, ParsesRequestHeads) {
  panel::HttpRequest req;
  std::size_t used = 0;
  const std::string head =
      "GET /ws?token=abc&x=1 HTTP/1.1\r\nhOsT:  127.0.0.1:8080 \r\nOrigin: http://localhost:8080\r\n"
      "Connection: keep-alive\r\nConnection: Upgrade\r\nUpgrade: websocket\r\n"
      "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\nNEXT";
  ASSERT_EQ(panel::ParseHttpRequest(head.data(), head.size(), 8192, req, used), panel::HttpParse::kRequest);
  EXPECT_EQ(used, head.size() - 4);
  EXPECT_EQ(req.method, "GET");
  EXPECT_EQ(req.path, "/ws");
  EXPECT_EQ(req.query, "token=abc&x=1");
  EXPECT_EQ(req.host, "127.0.0.1:8080");
  EXPECT_TRUE(req.has_host && req.has_origin);
  EXPECT_EQ(req.origin, "http://localhost:8080");
  EXPECT_EQ(req.connection, "keep-alive,Upgrade");
  EXPECT_EQ(req.ws_key, "dGhlIHNhbXBsZSBub25jZQ==");
  for (std::size_t n = 0; n + 4 < head.size() - 4; n += 7) {
    EXPECT_EQ(panel::ParseHttpRequest(head.data(), n, 8192, req, used), panel::HttpParse::kNeedMore) << n;
  }
  const std::string many(9000, 'a');
  EXPECT_EQ(panel::ParseHttpRequest(many.data(), many.size(), 8192, req, used), panel::HttpParse::kTooLarge);
  const char* bad[] = {
      "garbage\r\n\r\n",
      "GET  / HTTP/1.1\r\n\r\n",
      "GET http://evil.example/ HTTP/1.1\r\n\r\n",  // absolute form: not for this server
      "GET / HTTP/2.0\r\n\r\n",
      "GET / HTTP/1.1 x\r\n\r\n",
      "G(T / HTTP/1.1\r\n\r\n",
      "GET / HTTP/1.1\r\nno colon\r\n\r\n",
      "GET / HTTP/1.1\r\n: empty name\r\n\r\n",
      "GET / HTTP/1.1\r\nHost: a\r\n folded\r\n\r\n",
      "GET / HTTP/1.1\r\nHost: a\r\nHost: b\r\n\r\n",
      "GET / HTTP/1.1\r\nOrigin: a\r\norigin: b\r\n\r\n",
      "GET / HTTP/1.1\r\nX: a\001b\r\n\r\n",
      "GET / HTTP/1.1\r\nX: a\nY: b\r\n\r\n",  // a bare LF or CR
      "GET / HTTP/1.1\r\nX: a\rY: b\r\n\r\n",
  };
  for (const char* b : bad) EXPECT_EQ(Parse(b, req), panel::HttpParse::kBad) << b;
}

TEST(PanelHttp, AccessRules) {
  panel::ServerView view;
  view.port = 8080;
  view.token = "0123456789abcdef0123456789abcdef";
  view.page = "<html>page</html>";
  view.state = "{\"lat_deg\":52.5}";
  const std::string ws_headers =
      "Upgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
      "Sec-WebSocket-Version: 13\r\n";
  const std::string good = "?token=" + view.token;
  struct Case {
    std::string target, headers;
    int status;
  };
  const Case cases[] = {
      {"/", "Host: 127.0.0.1:8080\r\n", 200},
      {"/index.html", "Host: localhost:8080\r\n", 200},
      {"/", "Host: LOCALHOST:8080\r\nOrigin: http://127.0.0.1:8080\r\n", 200},
      {"/", "", 400},                             // no Host (RFC 9112 section 3.2)
      {"/", "Host: evil.example:8080\r\n", 421},  // DNS rebinding
      {"/", "Host: 127.0.0.1\r\n", 421},          // port 80 implied, not ours
      {"/", "Host: 127.0.0.1:8081\r\n", 421},
      {"/", "Host: 127.0.0.1:8080\r\nOrigin: http://evil.example\r\n", 403},
      {"/", "Host: 127.0.0.1:8080\r\nOrigin: null\r\n", 403},
      {"/", "Host: 127.0.0.1:8080\r\nOrigin: http://127.0.0.1:8080.evil.example\r\n", 403},
      {"/state" + good, "Host: 127.0.0.1:8080\r\n", 200},
      {"/state", "Host: 127.0.0.1:8080\r\n", 403},
      {"/state?token=0123456789abcdef0123456789abcdee", "Host: 127.0.0.1:8080\r\n", 403},
      {"/ws" + good, "Host: 127.0.0.1:8080\r\n" + ws_headers, 101},
      {"/ws" + good, "Host: localhost:8080\r\nOrigin: http://localhost:8080\r\n" + ws_headers, 101},
      {"/ws" + good, "Host: 127.0.0.1:8080\r\nOrigin: http://evil.example\r\n" + ws_headers, 403},
      {"/ws", "Host: 127.0.0.1:8080\r\n" + ws_headers, 403},
      {"/ws?token=", "Host: 127.0.0.1:8080\r\n" + ws_headers, 403},
      {"/ws" + good, "Host: 127.0.0.1:8080\r\n", 400},  // not an upgrade
      {"/ws" + good,
       "Host: 127.0.0.1:8080\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
       "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 8\r\n",
       426},  // RFC 6455 section 4.4
      {"/nope", "Host: 127.0.0.1:8080\r\n", 404},
  };
  for (const Case& c : cases) {
    panel::HttpRequest req;
    ASSERT_EQ(Parse("GET " + c.target + " HTTP/1.1\r\n" + c.headers + "\r\n", req),
              panel::HttpParse::kRequest)
        << c.target;
    const panel::HttpAnswer a = panel::Answer(req, view);
    EXPECT_EQ(a.status, c.status) << c.target << " " << c.headers;
    EXPECT_EQ(a.bytes.substr(0, 12), "HTTP/1.1 " + std::to_string(c.status)) << c.target;
    EXPECT_EQ(a.websocket, c.status == 101);
    EXPECT_EQ(a.bytes.find("52.5") != std::string::npos, c.status == 200 && c.target.rfind("/state", 0) == 0)
        << "only an allowed /state carries the position: " << c.target << " " << c.headers;
  }
  panel::HttpRequest post;
  ASSERT_EQ(Parse("POST / HTTP/1.1\r\nHost: 127.0.0.1:8080\r\n\r\n", post), panel::HttpParse::kRequest);
  EXPECT_EQ(panel::Answer(post, view).status, 405);
  panel::HttpRequest old;
  ASSERT_EQ(Parse("GET /ws" + good + " HTTP/1.0\r\nHost: 127.0.0.1:8080\r\n" + ws_headers + "\r\n", old),
            panel::HttpParse::kRequest);
  EXPECT_EQ(panel::Answer(old, view).status, 400);  // RFC 6455 section 4.1: HTTP/1.1 or higher
  // The 426 names the version the server speaks (section 4.4).
  panel::HttpRequest v8;
  ASSERT_EQ(Parse("GET /ws" + good +
                      " HTTP/1.1\r\nHost: 127.0.0.1:8080\r\nUpgrade: websocket\r\n"
                      "Connection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n\r\n",
                  v8),
            panel::HttpParse::kRequest);
  EXPECT_NE(panel::Answer(v8, view).bytes.find("\r\nSec-WebSocket-Version: 13\r\n"), std::string::npos);
  EXPECT_TRUE(panel::SameSecret("abc", "abc"));
  EXPECT_FALSE(panel::SameSecret("abc", "abd"));
  EXPECT_FALSE(panel::SameSecret("abc", "abcd"));
  EXPECT_FALSE(panel::SameSecret("", "a"));
}

TEST(PanelState, FromNavStateConvertsUnits) {
  tn::app::nav::NavState s;
  s.aligned = s.position_valid = s.heading_valid = s.air_valid = s.airspeed_valid = true;
  s.t_us = 12345678;
  s.lat_rad = 0.5f;
  s.lon_rad = -1.0f;
  s.roll_rad = 0.1f;
  s.pitch_rad = -0.2f;
  s.yaw_rad = -1.5707963f;  // west
  s.true_heading_rad = -0.7853982f;
  s.tas_mps = 30.0f;
  s.gps_fixes = 1;
  s.gps_corrections = 0;
  const panel::PanelState p = panel::FromNavState(s);
  EXPECT_DOUBLE_EQ(p.t_s, 12.345678);
  EXPECT_NEAR(p.lat_deg, 0.5 * 180.0 / M_PI, 1e-5);
  EXPECT_NEAR(p.lon_deg, -180.0 / M_PI, 1e-5);
  EXPECT_NEAR(p.roll_deg, 0.1 * 180.0 / M_PI, 1e-5);
  EXPECT_NEAR(p.pitch_deg, -0.2 * 180.0 / M_PI, 1e-5);
  EXPECT_NEAR(p.yaw_deg, 270.0, 1e-4);
  EXPECT_NEAR(p.true_heading_deg, 315.0, 1e-4);
  EXPECT_TRUE(std::isnan(p.innovation_m));  // no correction yet
  // Not aligned: no attitude, no position (the page shows "--").
  s.aligned = false;
  const panel::PanelState q = panel::FromNavState(s);
  EXPECT_TRUE(std::isnan(q.roll_deg));
  EXPECT_TRUE(std::isnan(q.lat_deg));
  const std::string json = panel::ToJson(q, "replay");
  EXPECT_NE(json.find("\"roll_deg\":null"), std::string::npos);
  EXPECT_NE(json.find("\"t_s\":12.346"), std::string::npos);
}

TEST(PanelConsole, BadLinesChangeNothing) {
  panel::PanelState s;
  ASSERT_TRUE(panel::ParseConsoleLine(
      "POS aligned 1 lat_deg 52.516300 lon_deg 13.377700 alt_m 74.00 vn_mps 0.00 ve_mps 0.00 vd_mps 0.00",
      s));
  const std::string before = panel::ToJson(s, "serial");
  const char* bad[] = {
      "POS aligned 1 lat_deg nan lon_deg 13.4 alt_m 1 vn_mps 0 ve_mps 0 vd_mps 0",
      "POS aligned 1 lat_deg 95 lon_deg 13.4 alt_m 1 vn_mps 0 ve_mps 0 vd_mps 0",
      "POS aligned 1 lat_deg 52.5",  // truncated
      "POS aligned 2 lat_deg 52.5 lon_deg 13.4 alt_m 1 vn_mps 0 ve_mps 0 vd_mps 0",
      "ATT aligned 1 roll_deg 500 pitch_deg 0 yaw_deg 10",
      "ATT aligned 1 roll_deg 1e999 pitch_deg 0 yaw_deg 10",
      "GPS fix 3.5 sats 8",
      "GPS fix 7 sats 8",
      "AIR valid 1 tas_mps -3 cas_mps 2",
      "CAL record 1 valid_mask 64",
      "uptime_us -5",
      "ERROR unknown command 'PSO'",
      "garbage",
      "",
  };
  for (const char* line : bad) {
    EXPECT_FALSE(panel::ParseConsoleLine(line, s)) << line;
    EXPECT_EQ(panel::ToJson(s, "serial"), before) << line;
  }
  EXPECT_FALSE(panel::ParseConsoleLine((std::string("POS aligned 1 ") + std::string(600, 'x')).c_str(), s));
  EXPECT_FALSE(panel::ParseConsoleLine(nullptr, s));
  EXPECT_EQ(panel::ToJson(s, "serial"), before);
}

// AIR's wind line (firmware/app/nav/air_fusion.cpp WriteWind): the figures of a wind of 3 m/s towards the
// north and 2 m/s towards the west: speed sqrt(13) = 3.61 m/s, from atan2(2, -3) = 146.3 deg (the
// south-east).
constexpr const char* kWindLine =
    "AIR wind_n_mps 3.00 wind_e_mps -2.00 wind_speed_mps 3.61 wind_from_deg 146.3 wind_std_mps 0.20 0.21 "
    "airspeed_scale 1.0400 scale_std 0.0060 held 0";

TEST(PanelConsole, WindLineIsReadStrictly) {
  panel::PanelState s;
  EXPECT_EQ(panel::ReadConsoleLine(kWindLine, s), panel::ConsoleLine::kApplied);
  EXPECT_TRUE(s.wind_valid);
  EXPECT_FALSE(s.wind_held);
  EXPECT_DOUBLE_EQ(s.wind_n_mps, 3.0);
  EXPECT_DOUBLE_EQ(s.wind_e_mps, -2.0);
  EXPECT_DOUBLE_EQ(s.wind_speed_mps, 3.61);
  EXPECT_DOUBLE_EQ(s.wind_from_deg, 146.3);
  const std::string json = panel::ToJson(s, "serial");
  EXPECT_NE(json.find("\"wind_from_deg\":146.30"), std::string::npos) << json;
  EXPECT_NE(json.find("\"wind_speed_mps\":3.610"), std::string::npos) << json;
  const std::string good = kWindLine;
  const std::string bad[] = {
      "AIR wind_n_mps 3.00 wind_e_mps -2.00 wind_speed_mps 9.99 wind_from_deg 146.3 wind_std_mps 0.20 0.21 "
      "airspeed_scale 1.0400 scale_std 0.0060 held 0",  // speed is not |(n, e)|
      "AIR wind_n_mps 3.00 wind_e_mps -2.00 wind_speed_mps 3.61 wind_from_deg 400 wind_std_mps 0.20 0.21 "
      "airspeed_scale 1.0400 scale_std 0.0060 held 0",  // direction out of range
      "AIR wind_n_mps 3.00 wind_e_mps -2.00 wind_speed_mps 3.61 wind_from_deg 146.3 wind_std_mps 0.20 "
      "airspeed_scale 1.0400 scale_std 0.0060 held 0",  // one sigma missing
      good.substr(0, good.size() - 2),                  // truncated
      good.substr(0, good.size() - 1) + "2",            // held 2
      "AIR wind_e_mps -2.00 wind_n_mps 3.00 wind_speed_mps 3.61 wind_from_deg 146.3 wind_std_mps 0.20 0.21 "
      "airspeed_scale 1.0400 scale_std 0.0060 held 0",  // keys out of place
      "AIR wind_n_mps nan wind_e_mps -2.00 wind_speed_mps 3.61 wind_from_deg 146.3 wind_std_mps 0.20 0.21 "
      "airspeed_scale 1.0400 scale_std 0.0060 held 0",
      "AIR wind_n_mps",
  };
  const std::string before = panel::ToJson(s, "serial");
  for (const std::string& line : bad) {
    EXPECT_EQ(panel::ReadConsoleLine(line.c_str(), s), panel::ConsoleLine::kMalformed) << line;
    EXPECT_EQ(panel::ToJson(s, "serial"), before) << line;
  }
  // Lines that are no record of the panel's are neither applied nor malformed.
  for (const char* other : {"CAL store no record stored, identity calibration", "READY", "", "AIRSPEED 3",
                            "ERROR unknown command 'PSO'"}) {
    EXPECT_EQ(panel::ReadConsoleLine(other, s), panel::ConsoleLine::kOther) << other;
  }
  EXPECT_EQ(panel::ReadConsoleLine("CAL record 1 valid_mask 64", s), panel::ConsoleLine::kMalformed);
  // A newer firmware's extra pair is skipped.
  EXPECT_EQ(panel::ReadConsoleLine((good + " gust_mps 1.2").c_str(), s), panel::ConsoleLine::kApplied);
}

TEST(PanelState, FromNavStateGivesTheWindFromWhereItBlows) {
  tn::app::nav::NavState s;
  s.aligned = true;
  s.wind_ned_mps[0] = 3.0f;  // air mass velocity: 3 m/s towards the north, 2 m/s towards the west
  s.wind_ned_mps[1] = -2.0f;
  EXPECT_FALSE(panel::FromNavState(s).wind_valid);  // airspeed update off: no wind
  s.air_fusion = true;
  const panel::PanelState p = panel::FromNavState(s);
  EXPECT_TRUE(p.wind_valid);
  EXPECT_NEAR(p.wind_speed_mps, std::sqrt(13.0), 1e-6);
  EXPECT_NEAR(p.wind_from_deg, std::atan2(2.0, -3.0) * 180.0 / M_PI, 1e-4);  // 146.31: from the south-east
}

// ---- against the real console --------------------------------------------------------------------------

const std::string kTnav = std::string(TETRANAV_BIN_DIR) + "/tnav";
const std::string kSim = std::string(TETRANAV_BIN_DIR) + "/tetranav-sim";

std::vector<std::map<std::string, double>> ParseCsv(const std::string& text) {
  std::vector<std::map<std::string, double>> rows;
  std::istringstream in(text);
  std::string line, n;
  std::vector<std::string> names;
  if (!std::getline(in, line)) return rows;
  std::istringstream h(line);
  while (std::getline(h, n, ',')) names.push_back(n);
  while (std::getline(in, line)) {
    std::istringstream l(line);
    std::string v;
    std::map<std::string, double> row;
    for (std::size_t i = 0; std::getline(l, v, ',') && i < names.size(); ++i)
      row[names[i]] = std::atof(v.c_str());
    rows.push_back(row);
  }
  return rows;
}

class PanelConsoleReplay : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    rec_ = tn::test::TempPath("drive.tnr");
    ok_ = tn::test::RunShell(kTnav + " log synth " + rec_ + " --duration-s 50 --seed 9 >/dev/null 2>&1")
              .exit_code == 0;
    const std::string csv = tn::test::TempPath("nav.csv");
    ok_ = ok_ &&
          tn::test::RunShell(kSim + " --replay " + rec_ + " --duration-s 46 --csv-period-s 0.005 --out " +
                             csv + " </dev/null >/dev/null 2>&1")
                  .exit_code == 0;
    rows_ = ParseCsv(tn::test::ReadWholeFile(csv));
  }
  /// The console's answer to `command` typed at t = 45 s of the replay, parsed line by line into `s`.
  static int Ask(const std::string& command, panel::PanelState& s) {
    const tn::test::ToolResult r = tn::test::RunShell("printf '" + command + "\\n' | " + kSim + " --replay " +
                                                      rec_ + " --line-gap-s 45 --duration-s 46 2>/dev/null");
    EXPECT_EQ(r.exit_code, 0);
    std::istringstream in(r.out);
    std::string line;
    int parsed = 0;
    while (std::getline(in, line)) parsed += panel::ParseConsoleLine(line.c_str(), s) ? 1 : 0;
    return parsed;
  }
  /// True if some solution row within the 45.00..45.04 s window (the console task answers within two of its
  /// 20 ms periods) has `col` within `tol` of `value`.
  static bool NearSolution(const char* col, double value, double tol, double modulo = 0.0) {
    for (const auto& r : rows_) {
      const double t = r.at("t_s");
      if (t < 44.999 || t > 45.041) continue;
      double d = r.at(col) - value;
      if (modulo > 0.0) d = std::remainder(d, modulo);
      if (std::fabs(d) <= tol) return true;
    }
    return false;
  }
  static std::string rec_;
  static bool ok_;
  static std::vector<std::map<std::string, double>> rows_;
};
std::string PanelConsoleReplay::rec_;
bool PanelConsoleReplay::ok_ = false;
std::vector<std::map<std::string, double>> PanelConsoleReplay::rows_;

TEST_F(PanelConsoleReplay, PosAndGpsLinesMatchTheSolution) {
  ASSERT_TRUE(ok_ && !rows_.empty()) << "synth/replay failed (build tnav and tetranav-sim first)";
  panel::PanelState s;
  ASSERT_EQ(Ask("POS", s), 2);  // POS and GPS lines
  ASSERT_TRUE(s.aligned && s.position_valid);
  EXPECT_TRUE(NearSolution("lat_deg", s.lat_deg, 1.5e-6)) << s.lat_deg;  // 6 decimals printed
  EXPECT_TRUE(NearSolution("lon_deg", s.lon_deg, 1.5e-6)) << s.lon_deg;
  EXPECT_TRUE(NearSolution("alt_m", s.alt_m, 0.02)) << s.alt_m;
  EXPECT_TRUE(NearSolution("vn_mps", s.vn_mps, 0.02)) << s.vn_mps;
  EXPECT_TRUE(NearSolution("ve_mps", s.ve_mps, 0.02)) << s.ve_mps;
  EXPECT_EQ(s.gps_fix, 3u);
  EXPECT_TRUE(NearSolution("gps_corrections", s.gps_corrections, 0.5)) << s.gps_corrections;
  EXPECT_TRUE(NearSolution("pos_innovation_m", s.innovation_m, 0.01)) << s.innovation_m;
}

TEST_F(PanelConsoleReplay, AttAndMagLinesMatchTheSolution) {
  ASSERT_TRUE(ok_ && !rows_.empty());
  panel::PanelState s;
  ASSERT_EQ(Ask("ATT", s), 2);  // ATT and MAG; RATE and DRIFT are not for the panel
  EXPECT_TRUE(NearSolution("roll_deg", s.roll_deg, 0.011)) << s.roll_deg;
  EXPECT_TRUE(NearSolution("pitch_deg", s.pitch_deg, 0.011)) << s.pitch_deg;
  EXPECT_TRUE(NearSolution("yaw_deg", s.yaw_deg, 0.011, 360.0)) << s.yaw_deg;
  ASSERT_TRUE(s.heading_valid);
  EXPECT_TRUE(NearSolution("true_heading_deg", s.true_heading_deg, 0.011)) << s.true_heading_deg;
}

TEST_F(PanelConsoleReplay, AirLineMatchesTheSolution) {
  ASSERT_TRUE(ok_ && !rows_.empty());
  panel::PanelState s;
  ASSERT_EQ(Ask("AIR", s), 1);
  ASSERT_TRUE(s.air_valid);
  EXPECT_TRUE(NearSolution("pressure_alt_m", s.pressure_alt_m, 0.06)) << s.pressure_alt_m;
  EXPECT_TRUE(NearSolution("vs_mps", s.vs_mps, 0.006)) << s.vs_mps;
  EXPECT_TRUE(NearSolution("tas_mps", s.tas_mps, 0.006)) << s.tas_mps;
  EXPECT_TRUE(NearSolution("oat_c", s.oat_c, 0.06)) << s.oat_c;
}

TEST_F(PanelConsoleReplay, CalAndStatusLines) {
  ASSERT_TRUE(ok_);
  panel::PanelState s;
  EXPECT_EQ(Ask("CAL SHOW", s), 1);
  EXPECT_EQ(s.cal_valid_mask, 0);  // nothing stored in the simulator's RAM slots
  EXPECT_EQ(Ask("STATUS", s), 1);
  EXPECT_NEAR(s.t_s, 45.0, 0.05);  // uptime when STATUS ran
  EXPECT_TRUE(s.cpu_load_pct >= 0.0 && s.cpu_load_pct <= 100.0);
}

}  // namespace
