// The gyro-temperature study's full table for docs/estimator.md ("Gyro bias and the plate temperature"):
// every plate-temperature profile, with and without a 60 s GNSS outage, for every prior variant. A report,
// not a test (it asserts nothing; tests/math/ins/test_ins_gyro_temp.cpp asserts the rows the decision rests
// on).
//
// usage: report_ins_gyro_temp [PROFILE]    PROFILE 0..4 limits it to one profile (hold, warm-up, hot, cold,
//                                          no dependence); prints a Markdown table on stdout.
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "tests/math/ins/ins_gyro_temp_study.hpp"

int main(int argc, char** argv) {
  using namespace tn::test::gyro_temp;
  int only = -1;
  if (argc > 2 || (argc == 2 && (std::strlen(argv[1]) != 1 || argv[1][0] < '0' || argv[1][0] > '4'))) {
    std::fprintf(stderr, "usage: report_ins_gyro_temp [PROFILE 0..4]\n");
    return 2;
  }
  if (argc == 2) only = argv[1][0] - '0';
  std::printf(
      "| plate temperature | GNSS | prior | yaw max in outage (deg) | tilt max in outage (deg) | yaw RMS "
      "with GNSS "
      "(deg) | bias error RMS (deg/s) | bias error at outage end (deg/s) | k at end (deg/s/C) |\n");
  for (Profile p : {Profile::kHold, Profile::kWarmUp, Profile::kHot, Profile::kCold, Profile::kWarmUpFlat}) {
    if (only >= 0 && only != static_cast<int>(p)) continue;
    for (bool outage : {false, true}) {
      for (Variant v :
           {Variant::kNone, Variant::kCalK, Variant::kCalK70, Variant::kLearned, Variant::kCalKLearned}) {
        PrintRow(p, v, outage, RunCase(p, v, outage));
      }
    }
  }
  return 0;
}
