// Running the host tools (tnav, tetranav-sim) from tests, and scratch files for them.
//
// ctest runs every GoogleTest case as its own process, two or more at a time (`ctest -j2`), so a fixed
// scratch name such as /tmp/stderr.txt is shared by tests running side by side: one test then reads what
// another wrote. Everything here lives in a directory that belongs to this process only (ProcessTempDir()).
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

namespace tn::test {

// A directory made for this process (mkdtemp under GoogleTest's TempDir()), created on first use and removed
// with everything in it when the process exits.
inline const std::string& ProcessTempDir() {
  static const std::string dir = [] {
    std::string base = testing::TempDir();
    if (base.empty()) base = "/tmp/";
    if (base.back() != '/') base += '/';
    std::string tmpl = base + "tetranav_test_" + std::to_string(::getpid()) + "_XXXXXX";
    const char* made = ::mkdtemp(&tmpl[0]);
    if (made == nullptr) {
      ADD_FAILURE() << "cannot create a scratch directory from " << tmpl;
      return base;
    }
    static std::string made_dir;
    made_dir = made;
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(made_dir, ec);
    });
    return made_dir + "/";
  }();
  return dir;
}

// A scratch file name private to this process.
inline std::string TempPath(const std::string& name) { return ProcessTempDir() + name; }

inline std::string ReadWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

struct ToolResult {
  int exit_code =
      -1;           // the process's exit status, -1 if it did not exit normally (signal) or could not start
  std::string out;  // stdout
  std::string err;  // stderr
};

// Runs `command_line` with /bin/sh (popen) as written, capturing stdout; stderr goes where the command line
// sends it (the test's own stderr unless it redirects). `err` stays empty.
inline ToolResult RunShell(const std::string& command_line) {
  ToolResult r;
  std::FILE* p = ::popen(command_line.c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int st = ::pclose(p);
  r.exit_code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

// Runs `command_line` with /bin/sh, capturing stdout and stderr separately (the command line must not
// redirect stderr itself). stderr goes through a file private to this process and to this call.
inline ToolResult RunCommand(const std::string& command_line) {
  static int call = 0;
  const std::string err_path = TempPath("stderr_" + std::to_string(++call) + ".txt");
  ToolResult r = RunShell(command_line + " 2>'" + err_path + "'");
  r.err = ReadWholeFile(err_path);
  std::remove(err_path.c_str());
  return r;
}

// The cells of one line of a tool's output: split at `sep`, or at runs of blanks for ' ' (.nav files).
inline std::vector<std::string> SplitCells(const std::string& line, char sep) {
  std::vector<std::string> v;
  std::stringstream ss(line);
  std::string cell;
  if (sep == ' ') {
    while (ss >> cell) v.push_back(cell);
  } else {
    while (std::getline(ss, cell, sep)) v.push_back(cell);
  }
  return v;
}

// The index of column `name` in a CSV header's cells (head.size() when absent).
inline std::size_t ColumnOf(const std::vector<std::string>& head, const char* name) {
  std::size_t i = 0;
  while (i < head.size() && head[i] != name) ++i;
  return i;
}

// Calls row(cells) for each aligned row of tnav ins's FILE.nav (week t lat lon h vN vE vD roll pitch yaw;
// nan before alignment).
template <typename F>
void ForEachNavRow(const std::string& path, F row) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> v = SplitCells(line, ' ');
    if (v.size() != 11 || v[2] == "nan") continue;
    row(v);
  }
}

}  // namespace tn::test
