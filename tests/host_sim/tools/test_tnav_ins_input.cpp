// The numeric cells of tnav ins's text inputs (host_sim/tools/tnav_ins_input.hpp): ParseCell's exact fast
// path and its fallback give the double glibc's strtod gives (correctly rounded), bit for bit, and refuse
// what the one number rule of every tnav tool refuses.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "host_sim/tools/tnav_ins_input.hpp"

namespace {

using tn::host::tools::ins_input::ParseCell;
using tn::host::tools::ins_input::ParseRow;
using tn::host::tools::ins_input::RowStatus;

// The tools' own formats (%.9e, %.4f, ...) of random doubles over 120 binary orders of magnitude, and the
// edges of the fast path: 15 and 16 digits, 10^22 and 10^23, leading zeros, -0, the smallest subnormal.
TEST(TnavInsInput, CellIsTheCorrectlyRoundedDouble) {
  std::vector<std::string> cells = {"-0",
                                    "-0.0",
                                    "+2.5",
                                    "5.",
                                    ".5",
                                    "0.000000000000001",
                                    "999999999999999",
                                    "9999999999999999",
                                    "1e22",
                                    "1e23",
                                    "123456789012345e-22",
                                    "123456789012345e-23",
                                    "1E+0005",
                                    "4.9e-324",
                                    "1.7976931348623157e308",
                                    "0.1",
                                    "00000000000000000000001.5"};
  std::mt19937_64 rng(21);
  const char* formats[] = {"%.9e", "%.4f", "%.17g", "%.6f", "%.15g", "%.3e", "%.9f"};
  char b[512];
  for (int i = 0; i < 20000; ++i) {
    const double mag = std::ldexp(static_cast<double>(rng() >> 11), static_cast<int>(rng() % 120) - 90);
    std::snprintf(b, sizeof b, formats[i % 7], (rng() & 1) ? -mag : mag);
    cells.push_back(b);
  }
  for (const std::string& c : cells) {
    double v = 0;
    ASSERT_TRUE(ParseCell(c.c_str(), &v)) << c;
    const double ref = std::strtod(c.c_str(), nullptr);
    ASSERT_EQ(std::memcmp(&v, &ref, sizeof v), 0) << c << ": " << v << " against strtod's " << ref;
  }
}

TEST(TnavInsInput, CellRefusesWhatIsNotADecimal) {
  for (const char* c : {"", "-", "+", ".", "e5", "0x10", "nan", "inf", "1e", "1e+", "1e5x", "12abc", "1.5.3",
                        "--1", "1e999", "1,5", "1 "}) {
    double v = 0;
    EXPECT_FALSE(ParseCell(c, &v)) << "'" << c << "'";
  }
  std::vector<double> row;
  std::string why;
  EXPECT_EQ(ParseRow("1.5 2e3,-0.25", &row, &why), RowStatus::kData);
  EXPECT_EQ(row, (std::vector<double>{1.5, 2000.0, -0.25}));
  EXPECT_EQ(ParseRow("1.5 0x10", &row, &why), RowStatus::kBad);
}

}  // namespace
