// Calling a tnav subcommand's entry point (int fn(int argc, char** argv)) as a function from a test, with its
// stdout and stderr captured (the tests link the subcommand's source).
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace tn::test {

struct CallResult {
  int rc = -1;
  std::string out, err;
};

inline CallResult Call(int (*fn)(int, char**), std::vector<std::string> args) {
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(&a[0]);
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  CallResult r;
  r.rc = fn(static_cast<int>(argv.size()), argv.data());
  r.out = testing::internal::GetCapturedStdout();
  r.err = testing::internal::GetCapturedStderr();
  return r;
}

}  // namespace tn::test
