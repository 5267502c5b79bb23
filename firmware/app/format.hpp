// Number formatting without printf: the target links newlib-nano, whose printf has no %f (and pulling in the
// full printf costs ~20 KB of flash and heap). Shared by host and board so the host tests cover the target
// code.
#pragma once

#include <cstddef>
#include <cstdint>

namespace tn::app {

/// Largest number of decimals FormatFixed accepts. With at most 6 decimals value*10^d is exact in double
/// (24-bit float mantissa times 5^6 < 2^14 fits in 53 bits), which is what makes the rounding exact.
inline constexpr unsigned kMaxFixedDecimals = 6;

/// Writes `value` as fixed-point decimal with `decimals` digits after the point ("-12.345") into `out` and
/// NUL-terminates it. Rounding is to nearest, ties to even, on the exact binary value: the same digits as C's
/// printf("%.*f", decimals, (double)value). Non-finite values print "nan", "inf", "-inf"; values whose scaled
/// magnitude reaches 2^63 print "ovf". `decimals` above kMaxFixedDecimals are clamped to it.
/// Returns the length written (without the NUL), or 0 (with out[0] = NUL if cap > 0) when `cap` is too small.
std::size_t FormatFixed(float value, unsigned decimals, char* out, std::size_t cap);

/// Decimal digits of `value`; same return and NUL conventions as FormatFixed.
std::size_t FormatUint(std::uint64_t value, char* out, std::size_t cap);

/// Decimal digits of `value` with a leading '-' when negative (INT64_MIN included).
std::size_t FormatInt(std::int64_t value, char* out, std::size_t cap);

/// Text output: a public non-virtual API over a private virtual byte sink (console, fixed buffer, host file).
/// Every helper returns *this so lines read like `out.Str("runs ").Uint(n).Line();`.
class TextOut {
 public:
  virtual ~TextOut() = default;

  TextOut& Write(const char* data, std::size_t len) {
    if (data != nullptr && len > 0) DoWrite(data, len);
    return *this;
  }
  /// NUL-terminated string; null prints nothing.
  TextOut& Str(const char* s);
  /// `s` left-aligned in a field of `width` characters (longer strings are not cut).
  TextOut& Left(const char* s, std::size_t width);
  /// Unsigned/signed integer right-aligned in `width` characters (0: no padding).
  TextOut& Uint(std::uint64_t value, std::size_t width = 0);
  TextOut& Int(std::int64_t value, std::size_t width = 0);
  /// FormatFixed right-aligned in `width` characters.
  TextOut& Fixed(float value, unsigned decimals, std::size_t width = 0);
  TextOut& Char(char c) { return Write(&c, 1); }
  /// End of line: CR LF, which every serial terminal shows correctly.
  TextOut& Line() { return Write("\r\n", 2); }

 private:
  TextOut& Padded(const char* s, std::size_t len, std::size_t width);
  virtual void DoWrite(const char* data, std::size_t len) = 0;
};

/// TextOut into a fixed char array (always NUL-terminated; excess text is dropped and flagged).
template <std::size_t N>
class FixedTextOut final : public TextOut {
  static_assert(N >= 1, "need room for the NUL");

 public:
  const char* c_str() const { return buf_; }
  std::size_t size() const { return len_; }
  bool truncated() const { return truncated_; }
  void clear() {
    len_ = 0;
    buf_[0] = '\0';
    truncated_ = false;
  }

 private:
  void DoWrite(const char* data, std::size_t len) override {
    for (std::size_t i = 0; i < len; ++i) {
      if (len_ + 1 >= N) {
        truncated_ = true;
        break;
      }
      buf_[len_++] = data[i];
    }
    buf_[len_] = '\0';
  }
  char buf_[N] = {};
  std::size_t len_ = 0;
  bool truncated_ = false;
};

}  // namespace tn::app
