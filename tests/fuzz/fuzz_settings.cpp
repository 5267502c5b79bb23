// libFuzzer target for the stored settings record: the power-fail-safe RecordStore
// (firmware/app/record_store.hpp) loading two flash slots of arbitrary bytes, and the calibration record
// decoder behind it (firmware/app/calibration/calibration_record.cpp: DecodeRecord, with the settings tail
// the unit accepts after the record). Built and run by tests/fuzz/run_fuzz_settings.sh (ctest
// host_sim.settings_fuzz) with -fsanitize=fuzzer,address,undefined, without exceptions or RTTI as on the
// target. Besides memory safety it checks the contracts: Load returns kOk only with a length within the
// capacity and a slot that holds it; a decoded record is finite and encodes and decodes back to the same set;
// bytes saved load back identical.
//
// Input: byte 0 is a mode (bit 0: give slot A a valid header around its payload, bit 1: the same for slot B,
// bit 2: B's sequence number after A's); the rest is split into the two slots' payloads (without a valid
// header the bytes go into the slot as they are, header included), so the fuzzer reaches the decoder without
// having to forge a CRC-32.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "firmware/app/calibration/calibration_set.hpp"
#include "firmware/app/ram_storage.hpp"
#include "firmware/app/record_store.hpp"

namespace {

namespace cal = tn::app::calibration;
using tn::app::Status;

// The slot size of tetranav-sim --settings (two 4 KiB slots back to back).
constexpr std::size_t kSlotBytes = 4096;
constexpr std::size_t kMaxPayload = kSlotBytes - tn::app::RecordStore::kHeaderSize;

void Check(bool ok) {
  if (!ok) __builtin_trap();
}

bool Finite(const cal::CalibrationSet& s) {
  for (std::size_t k = 0; k < cal::kSlotCount; ++k) {
    const auto& m = s.model[k];
    if (!m.matrix.allFinite() || !m.bias.allFinite() || !m.bias_drift_per_c.allFinite() ||
        !std::isfinite(m.scale_drift_per_c) || !std::isfinite(m.t_cal_c) ||
        !std::isfinite(s.residual_rms[k])) {
      return false;
    }
  }
  return (s.valid_mask >> cal::kSlotCount) == 0;
}

bool Same(const cal::CalibrationSet& a, const cal::CalibrationSet& b) {
  std::uint8_t ea[cal::kRecordSize], eb[cal::kRecordSize];
  Check(cal::EncodeRecord(a, ea, sizeof ea) && cal::EncodeRecord(b, eb, sizeof eb));
  return std::memcmp(ea, eb, sizeof ea) == 0;
}

// A decoded record is finite, and encoding it gives a record that decodes to the same set.
void CheckDecoded(const cal::CalibrationSet& set) {
  Check(Finite(set));
  std::uint8_t enc[cal::kRecordSize];
  Check(cal::EncodeRecord(set, enc, sizeof enc));
  cal::CalibrationSet back;
  Check(cal::DecodeRecord(enc, sizeof enc, back));
  Check(Same(set, back));
}

// As the unit loads its calibration (calibration_set.cpp's AcceptRecord): the record, a settings tail may
// follow.
bool Accept(const std::uint8_t* data, std::size_t len, void* ctx) {
  cal::CalibrationSet& set = *static_cast<cal::CalibrationSet*>(ctx);
  return cal::DecodeRecord(data, len > cal::kRecordSize ? cal::kRecordSize : len, set);
}

void Fill(tn::app::RamStorage<kSlotBytes>& slot, const std::uint8_t* p, std::size_t n, bool header,
          std::uint32_t sequence) {
  std::uint8_t* raw = slot.raw();
  if (header && n > 0) {
    if (n > kMaxPayload) n = kMaxPayload;
    tn::app::RecordStore::MakeHeader(sequence, p, n, raw);
    std::memcpy(raw + tn::app::RecordStore::kHeaderSize, p, n);
  } else {
    std::memcpy(raw, p, n > kSlotBytes ? kSlotBytes : n);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::uint8_t mode = data[0];
  const std::uint8_t* body = data + 1;
  const std::size_t n = size - 1, n_a = n / 2, n_b = n - n_a;

  // The decoder alone, on the raw bytes.
  cal::CalibrationSet direct;
  if (cal::DecodeRecord(body, n, direct)) CheckDecoded(direct);

  // The store over two slots.
  static tn::app::RamStorage<kSlotBytes> a, b;
  std::memset(a.raw(), 0xFF, kSlotBytes);
  std::memset(b.raw(), 0xFF, kSlotBytes);
  const std::uint32_t seq_a = 7, seq_b = (mode & 4) != 0 ? 8 : 6;
  Fill(a, body, n_a, (mode & 1) != 0, seq_a);
  Fill(b, body + n_a, n_b, (mode & 2) != 0, seq_b);
  tn::app::RecordStore store(a, b);
  static std::uint8_t out[kSlotBytes];
  for (std::size_t cap : {cal::kRecordSize + cal::kMaxTailSize, kMaxPayload}) {
    std::size_t len = 0;
    if (store.Load(out, cap, len) == Status::kOk) Check(len > 0 && len <= cap);
    cal::CalibrationSet set;
    tn::app::LoadReport report;
    len = 0;
    const Status st = store.Load(out, cap, len, Accept, &set, &report);
    if (st == Status::kOk) {
      Check(len > 0 && len <= cap && (report.slot == 0 || report.slot == 1));
      Check(report.sequence == (report.slot == 0 ? seq_a : seq_b) || (mode & 3) != 3);
      cal::CalibrationSet again;
      Check(Accept(out, len, &again));
      CheckDecoded(again);
    } else {
      Check(report.slot == -1);
    }
  }

  // Bytes saved load back identical, whatever the slots held before.
  if (n_a > 0 && n_a <= kMaxPayload) {
    const std::uint32_t before = store.NewestSequence();
    if (store.Save(body, n_a) == Status::kOk) {
      std::size_t len = 0;
      Check(store.Load(out, kMaxPayload, len) == Status::kOk);
      Check(len == n_a && std::memcmp(out, body, n_a) == 0);
      Check(store.NewestSequence() == before + 1);
    }
  }
  return 0;
}
