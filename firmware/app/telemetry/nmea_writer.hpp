// NMEA 0183 sentences from the unit's solution (telemetry::Solution): pure functions, no heap, no printf,
// every buffer bounded. docs/telemetry.md has the field table; talker "IN" (integrated navigation) for the
// standard sentences, the proprietary OpenVario "$POV" (as parsed by XCSoar's OpenVario driver) for air data.
//
// Each writer fills `out` with one complete sentence "$...*hh\r\n" (NUL-terminated) and returns its length
// without the NUL, or 0 when `cap` is too small or ($POV only) nothing is known (out then holds an empty
// string). Unknown values are empty
// fields, as NMEA 0183 specifies ("null fields"); a sentence is never cut.
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/app/telemetry/solution.hpp"

namespace tn::app::telemetry::nmea {

/// Room for the longest sentence any writer here makes (XDR with every field at its extreme: 92 with CR LF).
inline constexpr std::size_t kMaxSentence = 100;

/// XOR of the bytes between '$' and '*' (NMEA 0183 checksum), over `len` bytes of `body` (no '$').
std::uint8_t Checksum(const char* body, std::size_t len);

/// GGA fix data: quality 1 (GPS fix), 6 (dead reckoning through an outage), 0 (no position: empty fields).
std::size_t Gga(const Solution& s, char* out, std::size_t cap);
/// RMC recommended minimum: status A with mode A (GPS) or E (dead reckoning, NMEA 2.3 mode indicator), V/N
/// without a position; magnetic variation from WMM.
std::size_t Rmc(const Solution& s, char* out, std::size_t cap);
/// VTG course and speed over ground (true and magnetic course, knots and km/h, mode).
std::size_t Vtg(const Solution& s, char* out, std::size_t cap);
/// ZDA UTC date and time (local zone 00:00); empty without a GPS time.
std::size_t Zda(const Solution& s, char* out, std::size_t cap);
/// HDT true heading (the INS heading); empty before alignment.
std::size_t Hdt(const Solution& s, char* out, std::size_t cap);
/// HDG magnetic heading (true heading minus the WMM declination), deviation empty, variation E/W.
std::size_t Hdg(const Solution& s, char* out, std::size_t cap);
/// XDR transducers: ROLL, PTCH (A, degrees), BARO static pressure (P, bar), AIRT outside air temperature
/// (C, Celsius), HUMI relative humidity (H, percent).
std::size_t Xdr(const Solution& s, char* out, std::size_t cap);
/// OpenVario $POV air data: P static pressure hPa, Q dynamic pressure Pa, E vario m/s, T temperature C,
/// H humidity %, S true airspeed km/h; unknown pairs are left out (the OpenVario parser reads pairs).
std::size_t Pov(const Solution& s, char* out, std::size_t cap);
/// MWV wind speed and angle: the estimated (true, "T": not the apparent wind) wind's direction from,
/// relative to the heading (0..360, clockwise from the bow), its speed in m/s (unit "M"), status A; empty
/// fields and status V before alignment. Only with the airspeed update on (AIR FUSION): 0 without.
std::size_t Mwv(const Solution& s, char* out, std::size_t cap);

}  // namespace tn::app::telemetry::nmea
