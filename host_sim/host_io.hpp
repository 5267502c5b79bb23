// File input and output for the host tools (tnav, tetranav-sim), with the same rules everywhere:
//   - an input is a regular file or a pipe ("-" is stdin); a directory, a device or a socket is refused with
//   a
//     one-line reason, and a read error (EIO from /proc/self/mem, a vanished disk) is an error, never a crash
//     and never "empty";
//   - lines are read one at a time with a bounded length (memory does not grow with the file);
//   - an output file is written beside its final name and renamed into place only when every write, the fsync
//     and the final close succeeded, so a failed run leaves an existing file unchanged; it replaces only a
//     regular file or nothing (never a symbolic link, a device, a FIFO or a directory); character devices and
//     FIFOs (/dev/stdout, /dev/full, a terminal) are written through, and every write error is reported;
//   - an output that is one of the tool's inputs, or two outputs that are one file, are refused before
//     anything is opened (CheckOutputsAreNotInputs).
//   - a temporary output name is removed when SIGINT, SIGTERM or SIGHUP ends the tool (TempFileRegistry).
#pragma once

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/vfs.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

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
/// and atomics only: the handler calls nothing but unlink(2) and raise(3), both async-signal-safe. The
/// handlers are installed on the first Add(), for a signal whose disposition is still the default (a tool's
/// own handler and an inherited "ignore", as nohup sets, are left alone).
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
  /// Holds SIGINT, SIGTERM and SIGHUP back for its lifetime: a temporary created and Add()ed inside one is
  /// never left behind by a signal arriving between the two (the signal is delivered when the guard ends).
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
      if (::sigaction(sig, nullptr, &old) != 0 || (old.sa_flags & SA_SIGINFO) != 0 ||
          old.sa_handler != SIG_DFL) {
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

/// Opens `path` for reading in binary mode ("-": stdin). Returns null with `error` ("'x' is a directory, not
/// a file", "'x' is a device or socket, not a file", "'x' is a /proc or /sys file, not a data file", "cannot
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

/// Opens `path` for reading when it is a regular file: for an input read twice or by offset (a replay's two
/// passes, a settings file). Opened with O_NONBLOCK, so a FIFO without a writer never blocks, and refused
/// like a directory, device or socket ("'x' is a FIFO, not a regular file"); "-" (stdin) is refused. Null
/// with `error` otherwise; a failed open() leaves its errno (ENOENT for a missing file).
inline std::FILE* OpenRegularInput(const std::string& path, std::string& error) {
  if (path == "-") {
    error = "'-' (stdin) cannot be used here: a regular file is needed";
    errno = EINVAL;
    return nullptr;
  }
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    error = "cannot open '" + path + "': " + std::strerror(err);
    errno = err;
    return nullptr;
  }
  struct stat st {};
  const bool statted = ::fstat(fd, &st) == 0;
  std::FILE* f = nullptr;
  if (!statted) {
    error = "cannot open '" + path + "': " + std::strerror(errno);
  } else if (S_ISDIR(st.st_mode)) {
    error = "'" + path + "' is a directory, not a file";
  } else if (S_ISFIFO(st.st_mode)) {
    error = "'" + path + "' is a FIFO, not a regular file";
  } else if (!S_ISREG(st.st_mode)) {
    error = "'" + path + "' is a device or socket, not a file";
  } else if (::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK) != 0 ||
             (f = ::fdopen(fd, "rb")) == nullptr) {
    error = "cannot open '" + path + "': " + std::strerror(errno);
  } else {
    return f;
  }
  ::close(fd);
  errno = EINVAL;
  return nullptr;
}

inline void CloseInput(std::FILE* f) {
  if (f != nullptr && f != stdin) std::fclose(f);
}

/// Closes an input from OpenInput() or OpenRegularInput() (CloseInput) when it goes out of scope, on every
/// return path. Null and stdin are left alone.
class InputCloser {
 public:
  explicit InputCloser(std::FILE* f) : f_(f) {}
  InputCloser(const InputCloser&) = delete;
  InputCloser& operator=(const InputCloser&) = delete;
  ~InputCloser() { CloseInput(f_); }

 private:
  std::FILE* f_;
};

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
      const int c = getc_unlocked(f_);  // one thread per reader: no per-character lock
      if (c == EOF) {
        if (std::ferror(f_)) return Fail("read error: " + std::string(std::strerror(errno ? errno : EIO)));
        if (line.empty()) return kEnd;
        break;
      }
      ++bytes_;
      if (c == '\n') break;
      if (line.size() >= max_len_) {
        return Fail("line " + std::to_string(line_no_ + 1) + ": longer than " + std::to_string(max_len_) +
                    " bytes");
      }
      line.push_back(static_cast<char>(c));
    }
    ++line_no_;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return kLine;
  }
  long line_no() const { return line_no_; }
  /// Bytes consumed so far (lines and their line ends): a position without a system call, for progress.
  std::uint64_t bytes() const { return bytes_; }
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
  std::uint64_t bytes_ = 0;
  bool failed_ = false;
  std::string error_;
};

/// An output file that never replaces what is not its own (see the file comment). "-" is stdout.
///   - the final name absent or a regular file: written to a new temporary beside it (`<name>.tmp.XXXXXX`,
///     created with O_EXCL|O_NOFOLLOW in the same directory, mode 0644 or the existing file's mode and
///     owner), fsync'ed, and renamed over the final name by Commit(), which first checks again (lstat) that
///     the final name is still a regular file or nothing; the directory is fsync'ed after the rename;
///   - a character device or a FIFO (also behind a symbolic link: /dev/stdout, /dev/fd/N): written through,
///   never
///     replaced; a FIFO nobody reads is refused rather than waited for;
///   - anything else at the final name (a directory, a symbolic link to a file or to nothing, a block device,
///   a
///     socket) is refused: Open() fails and nothing is touched.
/// Every write error (a full disk, /dev/full, EIO) makes Commit() fail, and then no file is replaced.
class OutputFile {
 public:
  OutputFile() = default;
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  ~OutputFile() { Abandon(); }

  /// False with `error` ("cannot write 'x': ...") when `path` cannot or must not be written.
  bool Open(const std::string& path, std::string& error, bool binary = false) {
    Abandon();
    path_ = path;
    const char* mode = binary ? "wb" : "w";
    if (path == "-") {
      f_ = stdout;
      return true;
    }
    const auto fail = [&](const std::string& why) {
      error = "cannot write '" + path + "': " + why;
      return false;
    };
    struct stat lst {};
    if (::lstat(path.c_str(), &lst) != 0) {
      if (errno != ENOENT) return fail(std::strerror(errno));
      return OpenTemporary(nullptr, mode, error);
    }
    if (S_ISREG(lst.st_mode)) return OpenTemporary(&lst, mode, error);
    if (S_ISDIR(lst.st_mode)) return fail("is a directory");
    struct stat st = lst;
    if (S_ISLNK(lst.st_mode) && ::stat(path.c_str(), &st) != 0) {
      return fail("a symbolic link to nothing is not followed or replaced");
    }
    if (!S_ISCHR(st.st_mode) && !S_ISFIFO(st.st_mode)) {
      if (S_ISLNK(lst.st_mode))
        return fail("a symbolic link is not followed or replaced (name the file itself)");
      return fail("a block device or socket is not written");
    }
    // A terminal, /dev/null, /dev/full or a pipe: written through. O_NONBLOCK: a FIFO nobody reads fails with
    // ENXIO at once instead of blocking; cleared again for the writes.
    const int fd = ::open(path.c_str(), O_WRONLY | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) return fail(errno == ENXIO ? "a FIFO nobody reads" : std::strerror(errno));
    struct stat fst {};
    const int flags = ::fcntl(fd, F_GETFL);
    if (::fstat(fd, &fst) != 0 || (!S_ISCHR(fst.st_mode) && !S_ISFIFO(fst.st_mode)) || flags < 0 ||
        ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK) != 0 || (f_ = ::fdopen(fd, mode)) == nullptr) {
      ::close(fd);
      return fail("changed while it was opened");
    }
    return true;
  }
  std::FILE* get() const { return f_; }
  /// Flushes and closes; a temporary is fsync'ed and renamed into place. False with `error` when any write
  /// failed or the final name is no longer a regular file or nothing (the temporary is then removed).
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
    if (ok && !tmp_.empty() && ::fsync(::fileno(f)) != 0) {
      ok = false;
      err = errno;
    }
    if (std::fclose(f) != 0 && ok) {
      ok = false;
      err = errno;
    }
    std::string why = std::strerror(err ? err : EIO);
    if (ok && !tmp_.empty()) {
      struct stat lst {};
      if (::lstat(path_.c_str(), &lst) == 0 && !S_ISREG(lst.st_mode)) {
        ok = false;
        why = "something other than a regular file appeared at the name while it was written; not replaced";
      } else if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
        ok = false;
        why = std::strerror(errno);
      } else {
        ForgetTemp();
        SyncDirectory();
      }
    }
    if (!ok) error = "cannot write '" + path_ + "': " + why;
    if (!tmp_.empty()) ::unlink(tmp_.c_str());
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
  std::string Directory() const {
    const std::size_t slash = path_.find_last_of('/');
    if (slash == std::string::npos) return ".";
    return slash == 0 ? "/" : path_.substr(0, slash);
  }
  // A new, exclusively created temporary beside path_ (`existing`: the regular file it will replace).
  bool OpenTemporary(const struct stat* existing, const char* mode, std::string& error) {
    static const char kChars[] = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
    static unsigned long long counter = 0;
    unsigned long long x =
        static_cast<unsigned long long>(std::chrono::steady_clock::now().time_since_epoch().count()) ^
        (static_cast<unsigned long long>(::getpid()) << 32);
    const mode_t perm = existing != nullptr ? (existing->st_mode & 07777) : 0644;
    int fd = -1;
    const TempFileRegistry::SignalGuard hold_signals;  // until the temporary's name is registered
    for (int attempt = 0; attempt < 100 && fd < 0; ++attempt) {
      x = x * 6364136223846793005ULL + 1442695040888963407ULL + ++counter;  // a fresh name per attempt
      std::string name = path_ + ".tmp.";
      for (int i = 0; i < 6; ++i) name += kChars[(x >> (10 + 6 * i)) % (sizeof kChars - 1)];
      fd = ::open(name.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, perm);
      if (fd >= 0)
        tmp_ = name;
      else if (errno != EEXIST)
        break;
    }
    if (fd < 0) {
      error = "cannot write '" + path_ + "': " + std::strerror(errno);
      return false;
    }
    temp_slot_ = TempFileRegistry::Add(tmp_);
    if (existing != nullptr) {  // the replacement keeps the file's owner and mode (best effort: root only)
      (void)::fchown(fd, existing->st_uid, existing->st_gid);
      (void)::fchmod(fd, perm);
    }
    f_ = ::fdopen(fd, mode);
    if (f_ == nullptr) {
      error = "cannot write '" + path_ + "': " + std::strerror(errno);
      ::close(fd);
      ::unlink(tmp_.c_str());
      ForgetTemp();
      return false;
    }
    return true;
  }
  void ForgetTemp() {
    TempFileRegistry::Remove(temp_slot_);
    temp_slot_ = -1;
    tmp_.clear();
  }
  // The rename is durable only once the directory entry is on disk; a failure here loses nothing written.
  void SyncDirectory() const {
    const int dfd = ::open(Directory().c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd >= 0) {
      (void)::fsync(dfd);
      ::close(dfd);
    }
  }

  std::string path_, tmp_;
  std::FILE* f_ = nullptr;
  int temp_slot_ = -1;  // in TempFileRegistry while tmp_ exists
};

/// Refuses an output that is one of the inputs, or two outputs that are one file (same device and inode;
/// for a name that does not exist yet, the same directory and name), before anything is opened: "-" is stdin
/// among the inputs and stdout among the outputs. Character devices (/dev/null, a terminal) are never
/// compared. Empty names are skipped. False with `error` ("'b.tnr' is an input and cannot be an output (it is
/// 'a.tnr')", "'x.csv' is named as two outputs"); the tools exit 2 (bad arguments).
inline bool CheckOutputsAreNotInputs(const std::vector<std::string>& inputs,
                                     const std::vector<std::string>& outputs, std::string& error) {
  struct Id {
    bool known = false;
    dev_t dev = 0;
    ino_t ino = 0;
    std::string name;  // non-empty: a name not created yet, in the directory (dev, ino)
    bool operator==(const Id& o) const {
      return known && o.known && dev == o.dev && ino == o.ino && name == o.name;
    }
  };
  const auto id_of = [](const std::string& path, int std_fd) {
    Id id;
    struct stat st {};
    if (path == "-" ? ::fstat(std_fd, &st) == 0 : ::stat(path.c_str(), &st) == 0) {
      id.known = !S_ISCHR(st.st_mode);
    } else if (path != "-") {
      const std::size_t slash = path.find_last_of('/');
      const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
      id.name = slash == std::string::npos ? path : path.substr(slash + 1);
      id.known = !id.name.empty() && ::stat(dir.c_str(), &st) == 0;
    }
    id.dev = st.st_dev;
    id.ino = st.st_ino;
    return id;
  };
  std::vector<Id> in_ids, out_ids;
  for (const std::string& p : inputs) in_ids.push_back(p.empty() ? Id{} : id_of(p, 0));
  for (std::size_t o = 0; o < outputs.size(); ++o) {
    if (outputs[o].empty()) {
      out_ids.emplace_back();
      continue;
    }
    const Id id = id_of(outputs[o], 1);
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      if (id == in_ids[i]) {
        error = "'" + outputs[o] + "' is an input and cannot be an output" +
                (inputs[i] == outputs[o] ? std::string() : " (it is '" + inputs[i] + "')");
        return false;
      }
    }
    for (std::size_t k = 0; k < o; ++k) {
      if (id == out_ids[k]) {
        error = "'" + outputs[o] + "' is named as two outputs" +
                (outputs[k] == outputs[o] ? std::string() : " (it is '" + outputs[k] + "')");
        return false;
      }
    }
    out_ids.push_back(id);
  }
  return true;
}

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
