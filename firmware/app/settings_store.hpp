// The settings store on an I2C EEPROM (drivers/eeprom24): the two RecordStore slots are two windows of the
// EEPROM, read through NvStorage views (RecordStore::Load works unchanged), and a save runs as a background
// job that never stalls the CPU: BeginSave() copies the record and returns, Step() (called from the
// cal_optimizer background task) does one bus transaction: one page write, one ACK poll or one 64-byte
// read-back. The order keeps the previous record loadable after a power cut at any point: the payload of the
// target slot (never the slot holding the newest good record) first, its header last, then a read-back check.
#pragma once

#include <cstddef>
#include <cstdint>

#include "drivers/bus/interfaces.hpp"
#include "drivers/eeprom24/eeprom24.hpp"
#include "firmware/app/hooks.hpp"
#include "firmware/app/record_store.hpp"
#include "firmware/app/status.hpp"

namespace tn::app {

/// NvStorage view of [base, base + size) of an EEPROM: reads only (Write/Erase: kUnavailable; the
/// SettingsWriter writes).
class EepromWindow final : public drivers::NvStorage {
 public:
  EepromWindow(drivers::Eeprom24& eeprom, std::size_t base, std::size_t size)
      : eeprom_(eeprom), base_(base), size_(size) {}

 private:
  std::size_t DoSize() const override { return size_; }
  drivers::Status DoRead(std::size_t offset, std::uint8_t* out, std::size_t len) override {
    return eeprom_.Read(base_ + offset, out, len);
  }
  drivers::Status DoWrite(std::size_t, const std::uint8_t*, std::size_t) override {
    return drivers::Status::kUnavailable;
  }
  drivers::Status DoErase() override { return drivers::Status::kUnavailable; }
  drivers::Eeprom24& eeprom_;
  std::size_t base_, size_;
};

class SettingsWriter final : public BackgroundJob {
 public:
  static constexpr std::size_t kMaxRecord = 1024;  ///< largest payload [bytes]
  static constexpr std::size_t kVerifyChunk = 64;  ///< read-back bytes per step

  /// Slot A at EEPROM address 0, slot B at `slot_bytes` (a multiple of the page size, so the header is one
  /// page write; at least kHeaderSize + the largest record).
  SettingsWriter(drivers::Eeprom24& eeprom, std::size_t slot_bytes)
      : eeprom_(eeprom),
        slot_bytes_(slot_bytes),
        a_(eeprom, 0, slot_bytes),
        b_(eeprom, slot_bytes, slot_bytes) {}

  drivers::NvStorage& slot_a() { return a_; }
  drivers::NvStorage& slot_b() { return b_; }

  /// Starts saving `len` bytes (copied) as the next record; `keep_slot` as RecordStore::Save. Returns kOk
  /// when started (the sequence it will get in `sequence`), kBusy while a save runs,
  /// kInvalidArgument/kOutOfRange.
  Status BeginSave(const std::uint8_t* data, std::size_t len, int keep_slot, std::uint32_t& sequence);
  /// BackgroundJob: one step; true while the save runs.
  bool Step() override;
  bool Busy() const { return phase_ != Phase::kIdle; }
  /// Outcome of the last finished save (kOk, kDataLoss: read-back differs, or the EEPROM's error through
  /// FromDriver).
  Status LastResult() const { return last_; }
  std::uint32_t PendingSequence() const { return Busy() ? sequence_ : 0u; }
  std::uint32_t LastSequence() const { return sequence_; }        ///< sequence of the running or last save
  std::size_t TargetSlot() const { return base_ / slot_bytes_; }  ///< slot of the running or last save
  std::uint32_t Saves() const { return saves_; }                  ///< saves completed since start-up
  std::uint32_t Failures() const { return failures_; }            ///< saves failed since start-up
  const drivers::Eeprom24& eeprom() const { return eeprom_; }
  /// Cuts a running save short (power-loss tests).
  void Abandon() {
    eeprom_.Abandon();
    phase_ = Phase::kIdle;
  }

 private:
  enum class Phase : std::uint8_t { kIdle, kPayload, kHeader, kVerify };
  void Finish(Status s);
  drivers::Eeprom24& eeprom_;
  std::size_t slot_bytes_;
  EepromWindow a_, b_;
  Phase phase_ = Phase::kIdle;
  std::uint8_t record_[RecordStore::kHeaderSize + kMaxRecord] = {};
  std::size_t len_ = 0, base_ = 0, verified_ = 0;
  std::uint32_t sequence_ = 0, saves_ = 0, failures_ = 0;
  Status last_ = Status::kOk;
};

}  // namespace tn::app
