#include "host_sim/file_storage.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <utility>

#include "host_sim/host_io.hpp"

namespace tn::host {

FileStorage::FileStorage(std::string path, std::size_t size) : FileStorage(std::move(path), size, 0, size) {}

FileStorage::FileStorage(std::string path, std::size_t size, std::size_t offset, std::size_t file_size)
    : path_(std::move(path)), offset_(offset), bytes_(size, 0xFF) {
  if (offset > file_size || size > file_size - offset) {
    error_ = "section outside the file";
    return;  // ok_ stays false
  }
  // A FIFO (without a writer it would block the open), a directory or a device is refused.
  if (std::FILE* f = OpenRegularInput(path_, error_)) {
    struct stat st {};
    if (::fstat(::fileno(f), &st) == 0 && static_cast<std::size_t>(st.st_size) != file_size) {
      // A file of another size is not this device: it is neither used nor touched.
      error_ = "'" + path_ + "' is " + std::to_string(st.st_size) + " bytes, not the " +
               std::to_string(file_size) + " of a settings file (left untouched)";
    } else if (std::fseek(f, static_cast<long>(offset_), SEEK_SET) != 0 ||
               std::fread(bytes_.data(), 1, bytes_.size(), f) != bytes_.size()) {
      error_ = "cannot read '" + path_ + "': " + std::strerror(errno ? errno : EIO);
    } else {
      ok_ = true;
      error_.clear();
    }
    std::fclose(f);
    return;
  }
  if (errno != ENOENT) return;  // error_ says why
  // Missing: created erased, exclusively (no symlink followed to somewhere else).
  const int out = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
  std::FILE* f = out < 0 ? nullptr : ::fdopen(out, "wb");
  if (f == nullptr) {
    error_ = "cannot create '" + path_ + "': " + std::strerror(errno);
    if (out >= 0) ::close(out);
    return;
  }
  bool ok = true;
  for (std::size_t i = 0; i < file_size && ok; ++i) ok = std::fputc(0xFF, f) != EOF;
  ok_ = std::fclose(f) == 0 && ok;
  if (!ok_) error_ = "cannot write '" + path_ + "': " + std::strerror(errno ? errno : EIO);
}

bool FileStorage::Persist() {
  std::FILE* f = std::fopen(path_.c_str(), "r+b");
  if (f == nullptr) return false;
  const bool ok = std::fseek(f, static_cast<long>(offset_), SEEK_SET) == 0 &&
                  std::fwrite(bytes_.data(), 1, bytes_.size(), f) == bytes_.size();
  return std::fclose(f) == 0 && ok;
}

drivers::Status FileStorage::DoRead(std::size_t offset, std::uint8_t* out, std::size_t len) {
  if (!ok_) return drivers::Status::kUnavailable;
  std::memcpy(out, bytes_.data() + offset, len);
  return drivers::Status::kOk;
}

drivers::Status FileStorage::DoWrite(std::size_t offset, const std::uint8_t* data, std::size_t len) {
  if (!ok_) return drivers::Status::kUnavailable;
  for (std::size_t i = 0; i < len; ++i) {
    if ((bytes_[offset + i] & data[i]) != data[i]) return drivers::Status::kBusError;  // needs an erase
  }
  std::memcpy(bytes_.data() + offset, data, len);
  return Persist() ? drivers::Status::kOk : drivers::Status::kBusError;
}

drivers::Status FileStorage::DoErase() {
  if (!ok_) return drivers::Status::kUnavailable;
  std::memset(bytes_.data(), 0xFF, bytes_.size());
  return Persist() ? drivers::Status::kOk : drivers::Status::kBusError;
}

}  // namespace tn::host
