// The navigation CSV (docs/formats.md, "Replay"): one row of NavState per --csv-period. One formatter for
// both writers, `tetranav-sim --replay REC --out NAV.csv` (host) and the QEMU replay image
// tetranav-replay.elf (through semihosting), so the two files differ only where the navigation differs. No
// printf: the target's newlib-nano has no %f.
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/app/format.hpp"
#include "firmware/app/nav/nav_system.hpp"

namespace tn::app::nav {

/// Radians (float state) to degrees in double, as the CSV prints them (headings then go through
/// math::Wrap360Deg, math/numeric.hpp).
double DegreesOf(float rad);

/// The column-name line, with its '\n'. with_air (the airspeed update on, AIR FUSION, when the file starts):
/// the wind columns appended (wind_n_mps .. wind_held); without, the columns are those of a unit without it.
const char* NavCsvHeader(bool with_air = false);

/// One row (t_s, then NavState in the header's order; with_air as NavCsvHeader), ending in '\n'. Degrees and
/// t_s are formatted from double like printf("%.*f"): the digits are the same except when the value lies
/// within ~1e-15 (relative) of a rounding tie of the last decimal (the scaled value is rounded in double
/// arithmetic).
void WriteNavCsvRow(TextOut& out, double t_s, const NavState& s, bool with_air = false);

/// "counts: align_samples=N gps_fixes=N ..." : the run's event counters (alignment, GPS sentences, fixes,
/// rejected sentences, corrections, mechanization/decoder errors, WMM evaluations, gyro drift windows) on one
/// line, no newline. Printed at the end of both replays; the host/target agreement test compares them.
void WriteNavCounts(TextOut& out, const NavState& s);

/// printf("%.*f", decimals, value) for double values with |value * 10^decimals| < 2^63 (else "ovf"),
/// decimals <= 9; see WriteNavCsvRow for the rounding. Same return and NUL conventions as FormatFixed.
std::size_t FormatFixedDouble(double value, unsigned decimals, char* out, std::size_t cap);

}  // namespace tn::app::nav
