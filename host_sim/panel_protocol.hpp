// The pure parts of the browser instrument panel (`tnav panel`, docs/panel.md): the state one feed message
// carries, read from the navigation solution (FromNavState) or from a unit's console lines
// (ParseConsoleLine), its JSON form, and the RFC 6455 pieces the server needs (SHA-1 of FIPS 180-4, base64 of
// RFC 4648, the handshake accept key, server frames, the client-frame reader) and the HTTP request parser
// with the panel's access rules (Host, Origin, token). No sockets, no clock: host_sim/tools/panel_server.*
// does the I/O, tests/fuzz/fuzz_panel.cpp fuzzes the parsers.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>

#include "firmware/app/nav/nav_system.hpp"

namespace tn::host::panel {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// What the page shows. NaN marks a value the source did not give (sent as JSON null, shown as "--").
struct PanelState {
  double t_s = 0.0;  ///< solution time (replay) or unit uptime (serial) [s]
  bool aligned = false, position_valid = false, heading_valid = false, air_valid = false,
       airspeed_valid = false, mag_reliable = false;
  double lat_deg = kNaN, lon_deg = kNaN, alt_m = kNaN;
  double vn_mps = kNaN, ve_mps = kNaN, vd_mps = kNaN;
  double roll_deg = kNaN, pitch_deg = kNaN, yaw_deg = kNaN;  ///< yaw in [0, 360)
  double true_heading_deg = kNaN;                            ///< compass, [0, 360)
  double tas_mps = kNaN, cas_mps = kNaN, baro_alt_m = kNaN, pressure_alt_m = kNaN, vs_mps = kNaN,
         oat_c = kNaN;
  unsigned gps_fix = 0, gps_sats = 0;
  double gps_hdop = kNaN;
  std::uint32_t gps_fixes = 0, gps_rejected = 0, gps_corrections = 0;
  double innovation_m = kNaN;  ///< horizontal innovation of the last GPS correction [m]
  double gps_lat_deg = kNaN, gps_lon_deg = kNaN;
  double pos_sigma_m = kNaN, vel_sigma_mps = kNaN;  ///< filter 1-sigma, horizontal (NaN: not published)
  std::uint32_t mag_flags = 0;
  int cal_valid_mask = -1;  ///< bits of calibration::Slot (accel0..3, gyro, mag); -1 unknown
  double cpu_load_pct = kNaN;
  // Wind: the estimator's air states while the airspeed update is on (AIR FUSION) and the unit is aligned.
  bool wind_valid = false, wind_held = false;   ///< held: GNSS lost, the wind is kept for dead reckoning
  double wind_n_mps = kNaN, wind_e_mps = kNaN;  ///< air mass velocity north, east (it blows towards) [m/s]
  double wind_speed_mps = kNaN;                 ///< |wind| [m/s]
  double wind_from_deg = kNaN;  ///< true direction the wind blows FROM (as MWV and aviation), [0, 360)
  std::uint32_t bad_lines = 0;  ///< serial: console records that failed to parse and changed nothing
};

/// The one place the panel reads the navigation solution (NavState may gain fields: add them here).
PanelState FromNavState(const app::nav::NavState& s);

/// {"t_s":..., ...} on one line; `source` is "replay" or "serial". NaN -> null.
std::string ToJson(const PanelState& s, const char* source);

/// What one console line was to the panel.
enum class ConsoleLine {
  kApplied,    ///< a record the panel reads, parsed: `s` updated
  kOther,      ///< not a record the panel reads (a banner, another command's answer, an empty line)
  kMalformed,  ///< a record's tag (POS, GPS, ATT, MAG, AIR, CAL record, uptime_us) with a malformed body
};
/// Updates `s` from one console line of the unit (POS, GPS, ATT, MAG, AIR and AIR's wind line, CAL record,
/// STATUS's uptime line; firmware/app/commands/). Leaves `s` unchanged unless kApplied: for any other line,
/// a malformed one, a non-finite / out-of-range value or, in the wind line, a speed that is not the length
/// of its north/east components (to their printed 0.01 m/s).
ConsoleLine ReadConsoleLine(const char* line, PanelState& s);
/// ReadConsoleLine(line, s) == ConsoleLine::kApplied.
bool ParseConsoleLine(const char* line, PanelState& s);

/// SHA-1 (FIPS 180-4) of `len` bytes.
void Sha1(const void* data, std::size_t len, std::uint8_t digest[20]);
/// Base64 (RFC 4648, with padding).
std::string Base64(const std::uint8_t* data, std::size_t len);
/// Sec-WebSocket-Accept for a Sec-WebSocket-Key (RFC 6455 section 4.2.2).
std::string WebSocketAccept(const std::string& key);
/// One unmasked server frame (FIN set) with `opcode` (1 text, 8 close, 10 pong) around `payload`.
std::string WebSocketFrame(int opcode, const std::string& payload);

/// A client frame parsed from the front of a buffer.
struct ClientFrame {
  int opcode = 0;
  bool fin = false;
  std::string payload;  ///< unmasked
};
enum class FrameParse { kFrame, kNeedMore, kBad, kTooBig };
/// Parses one masked client frame from data[0..len): kFrame sets `frame` and `used`; kNeedMore when the frame
/// is incomplete; kBad for what RFC 6455 section 5 calls a protocol error (an unmasked frame, reserved bits
/// without an extension, a reserved opcode 0x3-0x7 or 0xB-0xF, a control frame that is fragmented or carries
/// more than 125 bytes); kTooBig for a payload above `max_payload` bytes. The header is checked before the
/// payload arrives, so a bad frame is refused after its first bytes.
FrameParse ParseClientFrame(const std::uint8_t* data, std::size_t len, std::size_t max_payload,
                            ClientFrame& frame, std::size_t& used);

/// Close status codes the server sends (RFC 6455 section 7.4.1).
inline constexpr int kCloseProtocolError = 1002;
inline constexpr int kCloseTooBig = 1009;

/// The server side of one WebSocket after the handshake: reads the client's frames, answers ping with pong
/// and close with close, and closes with 1002 on a protocol error (a bad frame, a continuation without a
/// message, a new message inside a fragmented one, a close frame with a 1-byte body or an invalid code) or
/// 1009 on a frame above `max_payload`. Text and binary messages from the page are read and ignored.
class WebSocketSession {
 public:
  explicit WebSocketSession(std::size_t max_payload) : max_payload_(max_payload) {}
  /// Handles every complete frame at the front of data[0..len) and appends the server's frames to `out`.
  /// Returns the bytes consumed; nothing more is read once closed().
  std::size_t Consume(const std::uint8_t* data, std::size_t len, std::string& out);
  /// True once the server has queued its close frame: the connection ends when `out` is written.
  bool closed() const { return closed_; }

 private:
  void Close(int code, std::string& out);
  std::size_t max_payload_;
  bool in_message_ = false;  ///< a fragmented text/binary message is open
  bool closed_ = false;
};

// ---- HTTP/1.1 requests and the panel's access rules -------------------------------------------------------

/// The parts of one request head (RFC 9112) the panel uses. Header values are trimmed of blanks.
struct HttpRequest {
  std::string method, path, query;  ///< request target split at its first '?'
  std::string version;              ///< "HTTP/1.1"
  std::string host, origin, upgrade, connection, ws_key, ws_version;
  bool has_host = false, has_origin = false;
};
enum class HttpParse { kRequest, kNeedMore, kTooLarge, kBad };
/// Parses the request head at the front of data[0..len) (CRLF line ends, up to the empty line). kRequest sets
/// `req` and `used` (the head's bytes); kNeedMore while no empty line has arrived within `max_bytes`;
/// kTooLarge when `max_bytes` arrived without one; kBad for a malformed request line (not "METHOD /target
/// HTTP/1.x"), a header line without a name or ':', a folded header line, a control character, or a Host,
/// Origin or Sec-WebSocket-Key header given twice.
HttpParse ParseHttpRequest(const char* data, std::size_t len, std::size_t max_bytes, HttpRequest& req,
                           std::size_t& used);

/// What the server needs to answer a request.
struct ServerView {
  std::uint16_t port = 0;    ///< the bound port of 127.0.0.1
  std::string token;         ///< this start's token (the URL's ?token=)
  const char* page = "";     ///< GET / and /index.html
  std::string state = "{}";  ///< GET /state: the latest message
};
/// The response to one request: `bytes` is the whole response; `websocket` when it is the 101 handshake and
/// the connection now carries frames, otherwise the connection closes once `bytes` is written.
struct HttpAnswer {
  std::string bytes;
  bool websocket = false;
  int status = 0;  ///< the HTTP status sent
};
/// The panel's rules (docs/panel.md "Security model"), in this order: a missing Host is 400 and a Host other
/// than 127.0.0.1:PORT or localhost:PORT (DNS rebinding) is 421; an Origin other than the panel's own
/// (http://127.0.0.1:PORT, http://localhost:PORT) is 403 (another web page); a method other than GET is 405;
/// / and /index.html serve the page; /state and /ws need `?token=` equal to the server's (403 otherwise); /ws
/// needs the RFC 6455 handshake headers (400; a version other than 13 is 426); anything else is 404.
HttpAnswer Answer(const HttpRequest& req, const ServerView& view);

/// A plain-text response that closes the connection ("HTTP/1.1 <status>" + body).
std::string PlainResponse(const char* status, const std::string& body);

/// True if `a` equals `b`, in a time that does not depend on where they differ (token comparison).
bool SameSecret(const std::string& a, const std::string& b);

}  // namespace tn::host::panel
