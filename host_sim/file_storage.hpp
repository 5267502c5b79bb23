// NvStorage backed by a host file (tetranav-sim settings that survive a restart), with flash semantics:
// erase fills 0xFF, a write can only clear bits (kBusError otherwise), like the board's flash sectors.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "drivers/bus/interfaces.hpp"

namespace tn::host {

class FileStorage final : public drivers::NvStorage {
 public:
  /// Opens (or creates, erased) `path` holding `size` bytes. ok() is false if the file cannot be used.
  FileStorage(std::string path, std::size_t size);
  /// One section [offset, offset + size) of a file of `file_size` bytes (several storages in one file, e.g.
  /// the two record slots of `tetranav-sim --settings FILE`); a missing file is created erased (0xFF) whole.
  /// ok() is false when the file has another size or cannot be read or written, or is not a regular file (a
  /// directory, a FIFO, a device: refused without blocking); error() then names the cause. Only the section
  /// is rewritten.
  FileStorage(std::string path, std::size_t size, std::size_t offset, std::size_t file_size);
  bool ok() const { return ok_; }
  /// Why ok() is false ("'x' is a directory", "cannot create 'x': No such file or directory", "'x' is 100
  /// bytes, not 8192"), empty when ok.
  const std::string& error() const { return error_; }

 private:
  std::size_t DoSize() const override { return bytes_.size(); }
  drivers::Status DoRead(std::size_t offset, std::uint8_t* out, std::size_t len) override;
  drivers::Status DoWrite(std::size_t offset, const std::uint8_t* data, std::size_t len) override;
  drivers::Status DoErase() override;
  bool Persist();

  std::string path_;
  std::size_t offset_ = 0;
  std::vector<std::uint8_t> bytes_;
  bool ok_ = false;
  std::string error_;
};

/// The unit's settings in one host file (tetranav-sim --settings, tnav panel --settings): the two record
/// slots (firmware/app/record_store.hpp), each kSettingsSlotBytes, back to back; a missing file is created
/// erased.
inline constexpr std::size_t kSettingsSlotBytes = 4096;
struct SettingsFile {
  explicit SettingsFile(const std::string& path)
      : slot_a(path, kSettingsSlotBytes, 0, 2 * kSettingsSlotBytes),
        slot_b(path, kSettingsSlotBytes, kSettingsSlotBytes, 2 * kSettingsSlotBytes) {}
  bool ok() const { return slot_a.ok() && slot_b.ok(); }
  /// Why ok() is false (FileStorage::error()), empty when ok.
  const std::string& error() const { return slot_a.ok() ? slot_b.error() : slot_a.error(); }
  FileStorage slot_a, slot_b;
};

/// A GPIO pin in simulation: remembers its level and direction; an input reads `input_level`.
class SimGpioPin final : public drivers::GpioPin {
 public:
  bool input_level = false;
  bool output_level() const { return level_; }
  Direction direction() const { return dir_; }

 private:
  void DoSet(bool high) override { level_ = high; }
  bool DoGet() const override { return dir_ == Direction::kOutput ? level_ : input_level; }
  void DoSetDirection(Direction d) override { dir_ = d; }
  bool level_ = false;
  Direction dir_ = Direction::kInput;
};

}  // namespace tn::host
