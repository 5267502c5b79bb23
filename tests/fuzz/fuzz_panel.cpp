// libFuzzer target for the parsers behind `tnav panel` (host_sim/panel_protocol.hpp): the HTTP request-head
// parser with the access rules (Host, Origin, token), and the WebSocket client-frame reader with its session
// (ping, close, fragmentation, RFC 6455 protocol errors). Built and run by tests/fuzz/run_fuzz_panel.sh
// (ctest host_sim.panel_fuzz) with -fsanitize=fuzzer,address,undefined. Besides memory safety it checks the
// contracts: what is consumed lies within the input; an answer is the status it says, the position only goes
// out to a request that passed every check, and a 101 only to one that also carried the token; the session
// answers a byte stream the same whether it arrives whole or in pieces (TCP may cut it anywhere), and sends
// only well-formed server frames.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "host_sim/panel_protocol.hpp"

namespace {

namespace panel = tn::host::panel;

void Check(bool ok) {
  if (!ok) __builtin_trap();
}

constexpr std::size_t kMaxHead = 2048;
constexpr std::size_t kMaxPayload = 256;
const char kToken[] = "0123456789abcdef0123456789abcdef";
const char kPosition[] = "\"lat_deg\":52.5163";

/// Every byte of `out` belongs to an unmasked server frame with FIN, opcode 8 (close) or 10 (pong), and a
/// payload of at most 125 bytes; a close frame is last.
void CheckServerFrames(const std::string& out) {
  std::size_t pos = 0;
  while (pos < out.size()) {
    Check(out.size() - pos >= 2);
    const auto b0 = static_cast<std::uint8_t>(out[pos]);
    const auto b1 = static_cast<std::uint8_t>(out[pos + 1]);
    Check(b0 == 0x88 || b0 == 0x8A);
    Check(b1 <= 125);
    Check(out.size() - pos - 2 >= b1);
    if (b0 == 0x88) {
      Check(b1 == 0 || b1 == 2);
      Check(pos + 2 + b1 == out.size());
    }
    pos += 2 + b1;
  }
}

/// Feeds `data` to a session in pieces whose sizes come from `cuts`, keeping what it did not consume.
std::string FeedInPieces(const std::uint8_t* data, std::size_t len, const std::uint8_t* cuts,
                         std::size_t ncuts, bool& closed) {
  panel::WebSocketSession ws(kMaxPayload);
  std::string pending, out;
  std::size_t pos = 0, k = 0;
  while (pos < len) {
    const std::size_t piece = ncuts == 0 ? len : 1 + cuts[k++ % ncuts] % 64;
    const std::size_t take = piece < len - pos ? piece : len - pos;
    pending.append(reinterpret_cast<const char*>(data + pos), take);
    pos += take;
    const std::size_t used =
        ws.Consume(reinterpret_cast<const std::uint8_t*>(pending.data()), pending.size(), out);
    Check(used <= pending.size());
    pending.erase(0, used);
  }
  closed = ws.closed();
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  // The first byte says where the input is cut into TCP-sized pieces (below); the rest is the stream.
  const std::size_t ncuts = data[0] % 8;
  if (size < 1 + ncuts) return 0;
  const std::uint8_t* cuts = data + 1;
  const std::uint8_t* stream = data + 1 + ncuts;
  const std::size_t len = size - 1 - ncuts;

  // Frames alone: one frame, then the session whole and in pieces.
  panel::ClientFrame frame;
  std::size_t used = 0;
  const panel::FrameParse fr = panel::ParseClientFrame(stream, len, kMaxPayload, frame, used);
  if (fr == panel::FrameParse::kFrame) {
    Check(used <= len && used >= 6);
    Check(frame.payload.size() <= kMaxPayload);
    Check(frame.opcode <= 2 || (frame.opcode >= 8 && frame.opcode <= 10));
    Check(frame.opcode < 8 || (frame.fin && frame.payload.size() <= 125));
  }
  bool closed_whole = false, closed_pieces = false;
  const std::string whole = FeedInPieces(stream, len, nullptr, 0, closed_whole);
  const std::string pieces = FeedInPieces(stream, len, cuts, ncuts, closed_pieces);
  Check(whole == pieces);
  Check(closed_whole == closed_pieces);
  CheckServerFrames(whole);
  if (fr == panel::FrameParse::kBad || fr == panel::FrameParse::kTooBig) Check(closed_whole);

  // The same bytes as a request head, answered by a server on port 8080 with a known token.
  panel::HttpRequest req;
  const panel::HttpParse hr =
      panel::ParseHttpRequest(reinterpret_cast<const char*>(stream), len, kMaxHead, req, used);
  if (hr == panel::HttpParse::kTooLarge) Check(len >= kMaxHead);
  if (hr != panel::HttpParse::kRequest) return 0;
  Check(used >= 4 && used <= len && used <= kMaxHead);
  Check(std::memcmp(stream + used - 4, "\r\n\r\n", 4) == 0);
  Check(!req.path.empty() && req.path[0] == '/');
  panel::ServerView view;
  view.port = 8080;
  view.token = kToken;
  view.page = "<html></html>";
  view.state = std::string("{") + kPosition + "}";
  const panel::HttpAnswer a = panel::Answer(req, view);
  const std::string status = std::to_string(a.status);
  Check(a.bytes.compare(0, 9 + status.size(), "HTTP/1.1 " + status) == 0);
  Check(a.websocket == (a.status == 101));
  std::string host = req.host;
  for (char& c : host) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  const bool host_ok = req.has_host && (host == "127.0.0.1:8080" || host == "localhost:8080");
  const bool token_ok = req.query.find(std::string("token=") + kToken) != std::string::npos;
  if (!host_ok) Check(a.status == 400 || a.status == 421);
  if (a.bytes.find(kPosition) != std::string::npos || a.status == 101) {
    Check(host_ok && token_ok && req.method == "GET");
    std::string origin = req.origin;  // scheme and host compare case-insensitively (RFC 6454)
    for (char& c : origin) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
    Check(!req.has_origin || origin == "http://127.0.0.1:8080" || origin == "http://localhost:8080");
  }
  return 0;
}
