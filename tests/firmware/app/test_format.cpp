// Number formatting (no printf on target): compared with glibc's printf, which is the outside reference.
#include <gtest/gtest.h>

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>

#include "firmware/app/format.hpp"

namespace {
std::string Fixed(float v, unsigned d) {
  char buf[64];
  tn::app::FormatFixed(v, d, buf, sizeof(buf));
  return buf;
}
std::string Printf(float v, unsigned d) {
  char buf[128];
  std::snprintf(buf, sizeof(buf), "%.*f", static_cast<int>(d), static_cast<double>(v));
  return buf;
}
}  // namespace

TEST(Format, FixedMatchesPrintfOnRandomFloats) {
  std::mt19937 rng(12345);
  std::uniform_real_distribution<float> mant(-1.0f, 1.0f);
  std::uniform_int_distribution<int> ex(-12, 20);
  for (int i = 0; i < 200000; ++i) {
    const float v = std::ldexp(mant(rng), ex(rng));
    const unsigned d = static_cast<unsigned>(i % 7);
    ASSERT_EQ(Fixed(v, d), Printf(v, d)) << v << " d=" << d;
  }
}

TEST(Format, FixedTiesAndEdges) {
  for (float v : {0.5f, 1.5f, 2.5f, -0.5f, 0.125f, 0.375f, 1e-7f, -0.0f, 0.0f, 123456.789f, 16777216.0f}) {
    for (unsigned d = 0; d <= 6; ++d) EXPECT_EQ(Fixed(v, d), Printf(v, d)) << v << " " << d;
  }
  EXPECT_EQ(Fixed(std::numeric_limits<float>::quiet_NaN(), 2), "nan");
  EXPECT_EQ(Fixed(std::numeric_limits<float>::infinity(), 2), "inf");
  EXPECT_EQ(Fixed(-std::numeric_limits<float>::infinity(), 2), "-inf");
  EXPECT_EQ(Fixed(3e38f, 3), "ovf");
  EXPECT_EQ(Fixed(1.25f, 9), Printf(1.25f, 6));  // decimals clamp to 6
}

TEST(Format, IntegersMatchPrintfAndSmallBuffersFailCleanly) {
  char buf[32];
  for (std::int64_t v :
       {INT64_MIN, INT64_MIN + 1, std::int64_t{-1}, std::int64_t{0}, std::int64_t{42}, INT64_MAX}) {
    char ref[32];
    std::snprintf(ref, sizeof(ref), "%" PRId64, v);
    ASSERT_EQ(tn::app::FormatInt(v, buf, sizeof(buf)), std::string(ref).size());
    EXPECT_STREQ(buf, ref);
  }
  EXPECT_EQ(tn::app::FormatUint(UINT64_MAX, buf, sizeof(buf)), 20u);
  EXPECT_STREQ(buf, "18446744073709551615");
  char tiny[3] = {'x', 'x', 'x'};
  EXPECT_EQ(tn::app::FormatUint(123, tiny, sizeof(tiny)), 0u);
  EXPECT_EQ(tiny[0], '\0');
  EXPECT_EQ(tn::app::FormatFixed(1.5f, 2, tiny, sizeof(tiny)), 0u);
  EXPECT_EQ(tn::app::FormatUint(1, nullptr, 0), 0u);
}

TEST(Format, TextOutPaddingAndTruncation) {
  tn::app::FixedTextOut<64> out;
  out.Left("ab", 4).Uint(7, 3).Int(-5, 4).Fixed(2.5f, 1, 6).Char('|');
  EXPECT_STREQ(out.c_str(), "ab    7  -5   2.5|");
  tn::app::FixedTextOut<5> small;
  small.Str("abcdefgh");
  EXPECT_STREQ(small.c_str(), "abcd");
  EXPECT_TRUE(small.truncated());
}
