// The pure parts of the browser instrument panel (`tnav panel`, docs/panel.md): the state one feed message
// carries, read from the navigation solution (FromNavState) or from a unit's console lines
// (ParseConsoleLine), its JSON form, and the RFC 6455 pieces the server needs (SHA-1 of FIPS 180-4, base64 of
// RFC 4648, the handshake accept key, server frames). No sockets, no clock: host_sim/tools/panel_server.* does
// the I/O.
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
  double innovation_m = kNaN;              ///< horizontal innovation of the last GPS correction [m]
  double gps_lat_deg = kNaN, gps_lon_deg = kNaN;
  double pos_sigma_m = kNaN, vel_sigma_mps = kNaN;  ///< filter 1-sigma, horizontal (NaN: not published)
  std::uint32_t mag_flags = 0;
  int cal_valid_mask = -1;  ///< bits of calibration::Slot (accel0..3, gyro, mag); -1 unknown
  double cpu_load_pct = kNaN;
};

/// The one place the panel reads the navigation solution (NavState may gain fields: add them here).
PanelState FromNavState(const app::nav::NavState& s);

/// {"t_s":..., ...} on one line; `source` is "replay" or "serial". NaN -> null.
std::string ToJson(const PanelState& s, const char* source);

/// Updates `s` from one console line of the unit (POS, GPS, ATT, MAG, AIR, CAL record, STATUS's uptime line;
/// firmware/app/commands/). Returns false and leaves `s` unchanged for any other line, a malformed one or a
/// non-finite / out-of-range value.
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
enum class FrameParse { kFrame, kNeedMore, kBad };
/// Parses one masked client frame from data[0..len): kFrame sets `frame` and `used`; kNeedMore when the frame
/// is incomplete; kBad for an unmasked frame, reserved bits or a payload above `max_payload` bytes.
FrameParse ParseClientFrame(const std::uint8_t* data, std::size_t len, std::size_t max_payload,
                            ClientFrame& frame, std::size_t& used);

}  // namespace tn::host::panel
