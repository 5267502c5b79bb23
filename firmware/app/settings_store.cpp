#include "firmware/app/settings_store.hpp"

#include <cstring>

namespace tn::app {

Status SettingsWriter::BeginSave(const std::uint8_t* data, std::size_t len, int keep_slot,
                                 std::uint32_t& sequence) {
  if (data == nullptr || len == 0 || keep_slot < -1 || keep_slot > 1) return Status::kInvalidArgument;
  if (len > kMaxRecord || RecordStore::kHeaderSize + len > slot_bytes_ || 2 * slot_bytes_ > eeprom_.Size()) {
    return Status::kOutOfRange;
  }
  if (Busy()) return Status::kBusy;
  RecordStore store(a_, b_);
  std::size_t target = 0;
  store.SaveTarget(keep_slot, target, sequence_);
  RecordStore::MakeHeader(sequence_, data, len, record_);
  std::memcpy(record_ + RecordStore::kHeaderSize, data, len);
  len_ = len;
  base_ = target * slot_bytes_;
  verified_ = 0;
  // Payload first (a power cut leaves the old header over a changed payload: a CRC failure, so the slot is
  // invalid and the other slot's record is loaded), the header last, in its own page write.
  if (FromDriver(eeprom_.BeginWrite(base_ + RecordStore::kHeaderSize, record_ + RecordStore::kHeaderSize,
                                    len_)) != Status::kBusy) {
    return Status::kBusy;  // the EEPROM is busy with another job
  }
  phase_ = Phase::kPayload;
  sequence = sequence_;
  return Status::kOk;
}

void SettingsWriter::Finish(Status s) {
  last_ = s;
  phase_ = Phase::kIdle;
  if (s == Status::kOk) {
    ++saves_;
  } else {
    ++failures_;
  }
}

bool SettingsWriter::Step() {
  switch (phase_) {
    case Phase::kIdle:
      return false;
    case Phase::kPayload:
    case Phase::kHeader: {
      const Status s = FromDriver(eeprom_.Step());
      if (s == Status::kBusy) return true;
      if (s != Status::kOk) {
        Finish(s);
        return false;
      }
      if (phase_ == Phase::kPayload) {
        static_cast<void>(eeprom_.BeginWrite(base_, record_, RecordStore::kHeaderSize));
        phase_ = Phase::kHeader;
      } else {
        phase_ = Phase::kVerify;
      }
      return true;
    }
    case Phase::kVerify: {
      const std::size_t total = RecordStore::kHeaderSize + len_;
      const std::size_t n = total - verified_ < kVerifyChunk ? total - verified_ : kVerifyChunk;
      std::uint8_t back[kVerifyChunk];
      const Status s = FromDriver(eeprom_.Read(base_ + verified_, back, n));
      if (s != Status::kOk) {
        Finish(s);
        return false;
      }
      if (std::memcmp(back, record_ + verified_, n) != 0) {
        Finish(Status::kDataLoss);
        return false;
      }
      verified_ += n;
      if (verified_ < total) return true;
      Finish(Status::kOk);
      return false;
    }
  }
  return false;
}

}  // namespace tn::app
