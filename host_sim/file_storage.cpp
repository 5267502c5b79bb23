#include "host_sim/file_storage.hpp"

#include <cstdio>
#include <cstring>
#include <utility>

namespace tn::host {

FileStorage::FileStorage(std::string path, std::size_t size) : FileStorage(std::move(path), size, 0, size) {}

FileStorage::FileStorage(std::string path, std::size_t size, std::size_t offset, std::size_t file_size)
    : path_(std::move(path)), offset_(offset), bytes_(size, 0xFF) {
  if (offset > file_size || size > file_size - offset) return;  // ok_ stays false
  if (std::FILE* f = std::fopen(path_.c_str(), "rb")) {
    // A file of another size is not this device: it is neither used nor touched.
    const bool sized = std::fseek(f, 0, SEEK_END) == 0 && std::ftell(f) == static_cast<long>(file_size);
    const bool read = sized && std::fseek(f, static_cast<long>(offset_), SEEK_SET) == 0 &&
                      std::fread(bytes_.data(), 1, bytes_.size(), f) == bytes_.size();
    std::fclose(f);
    ok_ = read;
    return;
  }
  std::FILE* f = std::fopen(path_.c_str(), "wb");
  if (f == nullptr) return;
  bool ok = true;
  for (std::size_t i = 0; i < file_size && ok; ++i) ok = std::fputc(0xFF, f) != EOF;
  ok_ = std::fclose(f) == 0 && ok;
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
