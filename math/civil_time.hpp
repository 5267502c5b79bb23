// Civil (proleptic Gregorian) calendar dates and days since 1970-01-01, after Howard Hinnant's public-domain
// `days_from_civil` / `civil_from_days` algorithms (http://howardhinnant.github.io/date_algorithms.html).
// Pure integer arithmetic, valid for every date a 64-bit day count holds.
#pragma once

#include <cstdint>

namespace tn::math {

/// Days since 1970-01-01 of year `y`, month `m` (1..12), day `d` (1..31).
constexpr std::int64_t DaysFromCivil(int y, int m, int d) {
  const std::int64_t yy = static_cast<std::int64_t>(y) - (m <= 2 ? 1 : 0);
  const std::int64_t era = (yy >= 0 ? yy : yy - 399) / 400;
  const std::int64_t yoe = yy - era * 400;
  const std::int64_t doy = (153 * (m > 2 ? m - 3 : m + 9) + 2) / 5 + d - 1;
  const std::int64_t doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + doe - 719468;
}

/// The civil date of day `z` since 1970-01-01.
constexpr void CivilFromDays(std::int64_t z, int& y, int& m, int& d) {
  z += 719468;
  const std::int64_t era = (z >= 0 ? z : z - 146096) / 146097;
  const std::int64_t doe = z - era * 146097;
  const std::int64_t yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const std::int64_t doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const std::int64_t mp = (5 * doy + 2) / 153;
  d = static_cast<int>(doy - (153 * mp + 2) / 5 + 1);
  m = static_cast<int>(mp < 10 ? mp + 3 : mp - 9);
  y = static_cast<int>(yoe + era * 400 + (m <= 2 ? 1 : 0));
}

/// Days since 1970-01-01 of the first day (Sunday) of GPS week `week` (week 0 began on 1980-01-06).
constexpr std::int64_t DaysFromGpsWeek(std::int64_t week) { return DaysFromCivil(1980, 1, 6) + 7 * week; }

}  // namespace tn::math
