// File input and output for the host tools (tnav, tetranav-sim), with the same rules everywhere:
//   - an input is a regular file or a pipe ("-" is stdin); a directory, a device or a socket is refused with a
//     one-line reason, and a read error (EIO from /proc/self/mem, a vanished disk) is an error, never a crash
//     and never "empty";
//   - lines are read one at a time with a bounded length (memory does not grow with the file);
//   - an output file is written beside its final name and renamed into place only when every write and the
//     final close succeeded, so a failed run leaves an existing file unchanged; devices and pipes (/dev/stdout,
//     /dev/full) are written directly, and every write error is reported;
//   - a temporary output name is removed when SIGINT, SIGTERM or SIGHUP ends the tool (TempFileRegistry).
#pragma once

#include <sys/stat.h>
#include <sys/vfs.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace tn::host {

/// True for a file of the kernel's pseudo file systems (/proc, /sys): "regular" files whose size says 0 and
/// whose content is generated on each read (/proc/self/mem, /proc/kcore), never a tool's input.
inline bool IsKernelFile(int fd) {
  constexpr long kProcSuperMagic = 0x9fa0, kSysfsMagic = 0x62656572;  // linux/magic.h
  struct statfs fs {};
  if (::fstatfs(fd, &fs) != 0) return false;
  const long type = static_cast<long>(fs.f_type);
  return type == kProcSuperMagic || type == kSysfsMagic;
}

/// The temporary output names alive at this moment, removed by a handler of SIGINT, SIGTERM and SIGHUP that
/// then re-raises the signal (the tool dies of it as before, without leaving `OUT.tmp.*` behind). Fixed slots
/// and atomics only: the handler calls nothing but unlink(2) and raise(3), both async-signal-safe. The handlers
/// are installed on the first Add(), for a signal whose disposition is still the default (a tool's own handler
/// and an inherited "ignore", as nohup sets, are left alone).
class TempFileRegistry {
 public:
  static constexpr int kSlots = 16;
  static constexpr std::size_t kMaxPath = 4096;
  /// Registers `path`; returns its slot, or -1 when every slot is taken or the name is too long (the file is
  /// then only removed by the tool's own paths).
  static int Add(const std::string& path) {
    InstallHandlers();
    if (path.size() >= kMaxPath) return -1;
    for (int k = 0; k < kSlots; ++k) {
      int free_slot = kFree;
      if (!state_[k].compare_exchange_strong(free_slot, kWriting)) continue;
      std::memcpy(paths_[k], path.c_str(), path.size() + 1);
      state_[k].store(kLive);
      return k;
    }
    return -1;
  }
  /// Forgets slot `k` (after the name was renamed into place or removed); -1 is ignored.
  static void Remove(int k) {
    if (k >= 0 && k < kSlots) state_[k].store(kFree);
  }
  /// Holds SIGINT, SIGTERM and SIGHUP back for its lifetime: a temporary created and Add()ed inside one is never
  /// left behind by a signal arriving between the two (the signal is delivered when the guard ends).
  class SignalGuard {
   public:
    SignalGuard() {
      sigset_t s;
      sigemptyset(&s);
      for (const int sig : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&s, sig);
      ::sigprocmask(SIG_BLOCK, &s, &old_);
    }
    ~SignalGuard() { ::sigprocmask(SIG_SETMASK, &old_, nullptr); }
    SignalGuard(const SignalGuard&) = delete;
    SignalGuard& operator=(const SignalGuard&) = delete;

   private:
    sigset_t old_;
  };

 private:
  enum : int { kFree = 0, kWriting = 1, kLive = 2 };
  static void OnSignal(int sig) {
    for (int k = 0; k < kSlots; ++k) {
      if (state_[k].load() == kLive) ::unlink(paths_[k]);
    }
    ::raise(sig);  // SA_RESETHAND restored the default action: delivered when the handler returns
  }
  static void InstallHandlers() {
    static std::atomic<bool> installed{false};
    if (installed.exchange(true)) return;
    for (const int sig : {SIGINT, SIGTERM, SIGHUP}) {
      struct sigaction old {};
      if (::sigaction(sig, nullptr, &old) != 0 || (old.sa_flags & SA_SIGINFO) != 0 || old.sa_handler != SIG_DFL) {
        continue;
      }
      struct sigaction sa {};
      sa.sa_handler = &TempFileRegistry::OnSignal;
      sigemptyset(&sa.sa_mask);
      sa.sa_flags = SA_RESETHAND;
      (void)::sigaction(sig, &sa, nullptr);
    }
  }
  static_assert(std::atomic<int>::is_always_lock_free, "the signal handler reads the slots' state");
  static inline std::atomic<int> state_[kSlots] = {};
  static inline char paths_[kSlots][kMaxPath] = {};
};

/// Opens `path` for reading in binary mode ("-": stdin). Returns null with `error` ("'x' is a directory, not a
/// file", "'x' is a device or socket, not a file", "'x' is a /proc or /sys file, not a data file", "cannot
/// open 'x': No such file or directory") when it cannot be read.
inline std::FILE* OpenInput(const std::string& path, std::string& error) {
  std::FILE* f = path == "-" ? stdin : std::fopen(path.c_str(), "rb");
  if (f == nullptr) {
    error = "cannot open '" + path + "': " + std::strerror(errno);
    return nullptr;
  }
  struct stat st {};
  if (::fstat(::fileno(f), &st) != 0) {
    error = "cannot open '" + path + "': " + std::strerror(errno);
  } else if (S_ISDIR(st.st_mode)) {
    error = "'" + path + "' is a directory, not a file";
  } else if (!S_ISREG(st.st_mode) && !S_ISFIFO(st.st_mode)) {
    error = "'" + path + "' is a device or socket, not a file";
  } else if (IsKernelFile(::fileno(f))) {
    error = "'" + path + "' is a /proc or /sys file, not a data file";
  } else {
    return f;
  }
  if (f != stdin) std::fclose(f);
  return nullptr;
}

inline void CloseInput(std::FILE* f) {
  if (f != nullptr && f != stdin) std::fclose(f);
}

/// Line-by-line reader with a bounded line length. Next() returns kLine with the line (without "\n" or
/// "\r\n"), kEnd at the end of the input, or kError with error() set ("line N: longer than M bytes", "read
/// error: Input/output error").
class LineReader {
 public:
  enum Status { kLine, kEnd, kError };
  explicit LineReader(std::FILE* f, std::size_t max_len = 65536) : f_(f), max_len_(max_len) {}
  Status Next(std::string& line) {
    line.clear();
    if (failed_) return kError;
    for (;;) {
      const int c = std::getc(f_);
      if (c == EOF) {
        if (std::ferror(f_)) return Fail("read error: " + std::string(std::strerror(errno ? errno : EIO)));
        if (line.empty()) return kEnd;
        break;
      }
      if (c == '\n') break;
      if (line.size() >= max_len_) {
        return Fail("line " + std::to_string(line_no_ + 1) + ": longer than " + std::to_string(max_len_) + " bytes");
      }
      line.push_back(static_cast<char>(c));
    }
    ++line_no_;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return kLine;
  }
  long line_no() const { return line_no_; }
  const std::string& error() const { return error_; }

 private:
  Status Fail(const std::string& why) {
    failed_ = true;
    error_ = why;
    return kError;
  }
  std::FILE* f_;
  std::size_t max_len_;
  long line_no_ = 0;
  bool failed_ = false;
  std::string error_;
};

/// An output file committed only when complete (see the file comment). "-" is stdout.
class OutputFile {
 public:
  OutputFile() = default;
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  ~OutputFile() { Abandon(); }

  bool Open(const std::string& path, std::string& error, bool binary = false) {
    path_ = path;
    if (path == "-") {
      f_ = stdout;
      return true;
    }
    struct stat st {};
    const bool exists = ::stat(path.c_str(), &st) == 0;
    if (exists && S_ISDIR(st.st_mode)) {
      error = "cannot write '" + path + "': is a directory";
      return false;
    }
    if (exists && !S_ISREG(st.st_mode)) {  // a device or a pipe: written directly
      f_ = std::fopen(path.c_str(), binary ? "wb" : "w");
      if (f_ == nullptr) {
        error = "cannot write '" + path + "': " + std::strerror(errno);
        return false;
      }
      return true;
    }
    std::string tmpl = path + ".tmp.XXXXXX";
    const TempFileRegistry::SignalGuard hold_signals;  // until the name is registered
    const int fd = ::mkstemp(&tmpl[0]);
    if (fd < 0) {
      error = "cannot write '" + path + "': " + std::strerror(errno);
      return false;
    }
    f_ = ::fdopen(fd, binary ? "wb" : "w");
    if (f_ == nullptr) {
      ::close(fd);
      ::unlink(tmpl.c_str());
      error = "cannot write '" + path + "': " + std::strerror(errno);
      return false;
    }
    if (exists) (void)::fchmod(fd, st.st_mode & 07777);
    else (void)::fchmod(fd, 0644);
    tmp_ = tmpl;
    temp_slot_ = TempFileRegistry::Add(tmp_);
    return true;
  }
  std::FILE* get() const { return f_; }
  /// Flushes, closes and renames into place. False with `error` when any write failed.
  bool Commit(std::string& error) {
    if (f_ == nullptr) {
      error = "cannot write '" + path_ + "': not open";
      return false;
    }
    std::FILE* f = f_;
    f_ = nullptr;
    errno = 0;
    bool ok = std::fflush(f) == 0 && !std::ferror(f);
    int err = errno;
    if (f == stdout) {
      if (!ok) error = "cannot write to stdout: " + std::string(std::strerror(err ? err : EIO));
      return ok;
    }
    if (std::fclose(f) != 0 && ok) {
      ok = false;
      err = errno;
    }
    if (ok && !tmp_.empty() && std::rename(tmp_.c_str(), path_.c_str()) != 0) {
      ok = false;
      err = errno;
    }
    if (!ok) {
      error = "cannot write '" + path_ + "': " + std::strerror(err ? err : EIO);
      if (!tmp_.empty()) ::unlink(tmp_.c_str());
    }
    ForgetTemp();
    return ok;
  }
  /// Closes without committing: a temporary file is removed, the final name is left as it was.
  void Abandon() {
    if (f_ != nullptr && f_ != stdout) std::fclose(f_);
    f_ = nullptr;
    if (!tmp_.empty()) ::unlink(tmp_.c_str());
    ForgetTemp();
  }

 private:
  void ForgetTemp() {
    TempFileRegistry::Remove(temp_slot_);
    temp_slot_ = -1;
    tmp_.clear();
  }
  std::string path_, tmp_;
  std::FILE* f_ = nullptr;
  int temp_slot_ = -1;  // in TempFileRegistry while tmp_ exists
};

/// Flushes and closes stdout at the end of a tool. False with `error` when any write to it failed (a full
/// disk, /dev/full, a closed pipe), so the tool exits non-zero instead of reporting success.
inline bool CloseStdout(std::string& error) {
  errno = 0;
  const bool had_error = std::ferror(stdout) != 0;
  const bool flushed = std::fflush(stdout) == 0;
  const int err = errno;
  const bool closed = std::fclose(stdout) == 0;
  if (had_error || !flushed || !closed) {
    error = "cannot write to stdout: " + std::string(std::strerror(err ? err : EIO));
    return false;
  }
  return true;
}

}  // namespace tn::host
