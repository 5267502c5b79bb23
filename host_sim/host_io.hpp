// File input and output for the host tools (tnav, tetranav-sim), with the same rules everywhere:
//   - an input is a regular file or a pipe ("-" is stdin); a directory, a device or a socket is refused with a
//     one-line reason, and a read error (EIO from /proc/self/mem, a vanished disk) is an error, never a crash
//     and never "empty";
//   - lines are read one at a time with a bounded length (memory does not grow with the file);
//   - an output file is written beside its final name and renamed into place only when every write and the
//     final close succeeded, so a failed run leaves an existing file unchanged; devices and pipes (/dev/stdout,
//     /dev/full) are written directly, and every write error is reported.
#pragma once

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace tn::host {

/// Opens `path` for reading in binary mode ("-": stdin). Returns null with `error` ("'x': is a directory",
/// "'x': is a device, not a file", "cannot open 'x': No such file or directory") when it cannot be read.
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
  } else {
    return f;
  }
  if (f != stdin) std::fclose(f);
  return nullptr;
}

/// Opens `path` for reading when it is a regular file: for an input read twice or by offset (a replay's two
/// passes, a settings file). Opened with O_NONBLOCK, so a FIFO without a writer never blocks, and refused like
/// a directory, device or socket ("'x' is a FIFO, not a regular file"); "-" (stdin) is refused. Null with
/// `error` otherwise; a failed open() leaves its errno (ENOENT for a missing file).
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
  } else if (::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK) != 0 || (f = ::fdopen(fd, "rb")) == nullptr) {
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
    tmp_.clear();
    return ok;
  }
  /// Closes without committing: a temporary file is removed, the final name is left as it was.
  void Abandon() {
    if (f_ != nullptr && f_ != stdout) std::fclose(f_);
    f_ = nullptr;
    if (!tmp_.empty()) ::unlink(tmp_.c_str());
    tmp_.clear();
  }

 private:
  std::string path_, tmp_;
  std::FILE* f_ = nullptr;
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
