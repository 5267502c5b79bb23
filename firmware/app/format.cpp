#include "firmware/app/format.hpp"

#include <cmath>
#include <cstring>

namespace tn::app {
namespace {

// Writes `digits` (already in order) with an optional sign; shared tail of the formatters.
std::size_t Emit(bool negative, const char* digits, std::size_t n, char* out, std::size_t cap) {
  const std::size_t total = n + (negative ? 1u : 0u);
  if (cap == 0) return 0;
  if (total + 1 > cap) {
    out[0] = '\0';
    return 0;
  }
  std::size_t pos = 0;
  if (negative) out[pos++] = '-';
  std::memcpy(out + pos, digits, n);
  out[total] = '\0';
  return total;
}

// Digits of `value` into `tmp` (most significant first), at least `min_digits` long (zero padded).
std::size_t Digits(std::uint64_t value, std::size_t min_digits, char* tmp, std::size_t tmp_cap) {
  char rev[24];
  std::size_t n = 0;
  do {
    rev[n++] = static_cast<char>('0' + static_cast<int>(value % 10u));
    value /= 10u;
  } while (value != 0 && n < sizeof(rev));
  while (n < min_digits && n < sizeof(rev)) rev[n++] = '0';
  const std::size_t len = n < tmp_cap ? n : tmp_cap;
  for (std::size_t i = 0; i < len; ++i) tmp[i] = rev[n - 1 - i];
  return len;
}

}  // namespace

std::size_t FormatUint(std::uint64_t value, char* out, std::size_t cap) {
  char tmp[24];
  const std::size_t n = Digits(value, 1, tmp, sizeof(tmp));
  return Emit(false, tmp, n, out, cap);
}

std::size_t FormatInt(std::int64_t value, char* out, std::size_t cap) {
  // Magnitude in unsigned arithmetic so INT64_MIN does not overflow.
  const bool negative = value < 0;
  const std::uint64_t mag =
      negative ? (~static_cast<std::uint64_t>(value) + 1u) : static_cast<std::uint64_t>(value);
  char tmp[24];
  const std::size_t n = Digits(mag, 1, tmp, sizeof(tmp));
  return Emit(negative, tmp, n, out, cap);
}

std::size_t FormatFixed(float value, unsigned decimals, char* out, std::size_t cap) {
  if (decimals > kMaxFixedDecimals) decimals = kMaxFixedDecimals;
  if (std::isnan(value)) return Emit(false, "nan", 3, out, cap);
  const bool negative = std::signbit(value);
  if (std::isinf(value)) return Emit(negative, "inf", 3, out, cap);

  static constexpr double kPow10[kMaxFixedDecimals + 1] = {1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6};
  // Double on purpose: float * 10^d (d <= 6) is exact in double, so rint() rounds the true value (ties to
  // even, the default FE_TONEAREST mode) exactly like glibc's printf. Console output only, never a hot path.
  const double scaled = std::rint(std::fabs(static_cast<double>(value)) * kPow10[decimals]);
  if (scaled >= 9.2233720368547758e18) return Emit(false, "ovf", 3, out, cap);
  const auto units = static_cast<std::uint64_t>(scaled);

  char tmp[32];
  std::size_t n = Digits(units, decimals + 1u, tmp, sizeof(tmp) - 1);
  if (decimals > 0) {
    // Insert the decimal point before the last `decimals` digits.
    for (std::size_t i = n; i > n - decimals; --i) tmp[i] = tmp[i - 1];
    tmp[n - decimals] = '.';
    ++n;
  }
  return Emit(negative, tmp, n, out, cap);
}

TextOut& TextOut::Str(const char* s) {
  if (s == nullptr) return *this;
  return Write(s, std::strlen(s));
}

TextOut& TextOut::Padded(const char* s, std::size_t len, std::size_t width) {
  static constexpr char kSpaces[] = "                                ";
  while (width > len) {
    const std::size_t pad = width - len < sizeof(kSpaces) - 1 ? width - len : sizeof(kSpaces) - 1;
    Write(kSpaces, pad);
    width -= pad;
  }
  return Write(s, len);
}

TextOut& TextOut::Left(const char* s, std::size_t width) {
  if (s == nullptr) s = "";
  const std::size_t len = std::strlen(s);
  Write(s, len);
  static constexpr char kSpaces[] = "                                ";
  std::size_t pad = width > len ? width - len : 0;
  while (pad > 0) {
    const std::size_t n = pad < sizeof(kSpaces) - 1 ? pad : sizeof(kSpaces) - 1;
    Write(kSpaces, n);
    pad -= n;
  }
  return *this;
}

TextOut& TextOut::Uint(std::uint64_t value, std::size_t width) {
  char buf[24];
  const std::size_t n = FormatUint(value, buf, sizeof(buf));
  return Padded(buf, n, width);
}

TextOut& TextOut::Int(std::int64_t value, std::size_t width) {
  char buf[24];
  const std::size_t n = FormatInt(value, buf, sizeof(buf));
  return Padded(buf, n, width);
}

TextOut& TextOut::Fixed(float value, unsigned decimals, std::size_t width) {
  char buf[32];
  const std::size_t n = FormatFixed(value, decimals, buf, sizeof(buf));
  return Padded(buf, n, width);
}

}  // namespace tn::app
