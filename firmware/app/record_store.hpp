// Power-fail-safe storage of one record (settings, calibration) in two NvStorage slots (two flash sectors on
// the board). Each save goes to the slot that does NOT hold the newest valid record, so the good copy is
// never erased before the new one is complete; load picks the valid slot with the higher sequence number.
#pragma once

#include <cstddef>
#include <cstdint>

#include "drivers/bus/interfaces.hpp"
#include "drivers/recording/crc32.hpp"
#include "firmware/app/status.hpp"

namespace tn::app {

/// CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320, init and final xor 0xFFFFFFFF): "123456789" ->
/// 0xCBF43926. Continues `crc` (0 for a fresh CRC); the one implementation is drivers/recording/crc32.hpp's.
inline std::uint32_t Crc32(const std::uint8_t* data, std::size_t len, std::uint32_t crc = 0) {
  return ::tn::drivers::recording::Crc32Update(crc, data, len);
}

/// What Load() found: the slot and sequence it used, and a newer record it passed over because it passes its
/// CRC but the caller's check rejected it (e.g. an older or newer record version) or it did not fit.
struct LoadReport {
  int slot = -1;               ///< slot loaded (0 = A, 1 = B), -1 none
  std::uint32_t sequence = 0;  ///< its sequence number
  int rejected_slot = -1;      ///< newer CRC-valid record passed over, -1 none
  std::uint32_t rejected_sequence = 0;
};

/// Decodes/validates a loaded payload; false rejects it (Load then tries the other slot).
using RecordAccept = bool (*)(const std::uint8_t* data, std::size_t len, void* ctx);

class RecordStore {
 public:
  static constexpr std::uint32_t kMagic = 0x544E5652u;  ///< "TNVR"
  static constexpr std::size_t kHeaderSize = 16;        ///< magic, sequence, length, CRC (little endian)

  /// Both slots must be non-null and hold at least kHeaderSize + the largest record.
  RecordStore(drivers::NvStorage& slot_a, drivers::NvStorage& slot_b) : slots_{&slot_a, &slot_b} {}

  /// Loads the newest valid record into `out` (capacity `cap`), its length into `len`.
  /// Errors: kUnavailable (no valid record in either slot), kOutOfRange (record larger than `cap`),
  /// kInvalidArgument (null out), or the storage's read error as FromDriver reads it
  /// (firmware/app/status.hpp).
  Status Load(std::uint8_t* out, std::size_t cap, std::size_t& len) const;
  /// As Load, newest first, but a record that passes its CRC and is rejected by `accept` (or is larger than
  /// `cap`) is passed over and the other slot tried; `report` (may be null) says what happened. Errors:
  /// kDataLoss when every CRC-valid record was rejected, kUnavailable when there is none.
  Status Load(std::uint8_t* out, std::size_t cap, std::size_t& len, RecordAccept accept, void* ctx,
              LoadReport* report) const;
  /// Saves `len` bytes as the new newest record. Errors: kInvalidArgument (null/empty), kOutOfRange (does not
  /// fit the slot), kUnavailable/kDataLoss (the storage failed to erase or program, or the read-back does not
  /// verify; the previous record stays loadable).
  /// `keep_slot` (0/1) is a slot that must not be written, e.g. the one Load() accepted while the other holds
  /// a newer record this firmware cannot decode: the new record then replaces the undecodable one, and its
  /// sequence number is above both. -1: the slot not holding the newest record.
  Status Save(const std::uint8_t* data, std::size_t len, int keep_slot = -1);
  /// Sequence number of the newest valid record (0 when none).
  std::uint32_t NewestSequence() const;

  /// Where Save(…, keep_slot) writes and the sequence number it gives (for writers that store
  /// asynchronously).
  void SaveTarget(int keep_slot, std::size_t& target, std::uint32_t& sequence) const;
  /// The header of a record (magic, sequence, length, CRC over sequence, length and payload).
  static void MakeHeader(std::uint32_t sequence, const std::uint8_t* data, std::size_t len,
                         std::uint8_t out[kHeaderSize]);

 private:
  struct Header {
    std::uint32_t magic, sequence, length, crc;
  };
  // True when slot `i` holds a complete record; fills `h`.
  bool Valid(std::size_t i, Header& h) const;
  // Index of the newest valid slot, or -1.
  int Newest(Header& h) const;

  drivers::NvStorage* slots_[2];
};

}  // namespace tn::app
