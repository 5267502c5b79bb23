#include "firmware/app/calibration/calibration_set.hpp"

#include <cmath>
#include <cstring>

#include "drivers/common/little_endian.hpp"
#include "firmware/app/calibration/apply.hpp"
#include "firmware/app/format.hpp"
#include "firmware/app/record_store.hpp"
#include "firmware/app/settings_store.hpp"
#include "firmware/app/unit_context.hpp"

namespace tn::app::calibration {
namespace {

using drivers::GetLe32;

using Runtime = CalibrationRuntime;

// The unit's runtime, loaded from the record store on first use.
Runtime& Bind(UnitContext& unit) {
  Runtime& rt = unit.calibration;
  if (!rt.loaded) static_cast<void>(Reload(unit));
  return rt;
}

bool HaveStorage(UnitContext& unit) {
  return unit.platform.storage_a != nullptr && unit.platform.storage_b != nullptr;
}

}  // namespace

const char* SlotName(std::size_t slot) {
  static const char* const kNames[kSlotCount] = {"accel0", "accel1", "accel2", "accel3", "gyro", "mag"};
  return slot < kSlotCount ? kNames[slot] : "?";
}

const CalibrationSet& Active(UnitContext& unit) { return Bind(unit).active; }
bool Bypassed(UnitContext& unit) { return Bind(unit).bypass; }
void SetBypass(UnitContext& unit, bool bypass) { Bind(unit).bypass = bypass; }

namespace {
struct DecodeCtx {
  CalibrationSet set;
  std::uint16_t rejected_version = 0;
  bool rejected = false;
};
// RecordAccept: a record that passes the store's CRC but does not decode (another record version, another
// slot count, non-finite numbers) is rejected, so the store tries the other slot.
bool AcceptRecord(const std::uint8_t* data, std::size_t len, void* ctx) {
  DecodeCtx& c = *static_cast<DecodeCtx*>(ctx);
  if (DecodeRecord(data, len > kRecordSize ? kRecordSize : len, c.set))
    return true;  // a settings tail may follow
  if (!c.rejected) {
    c.rejected = true;
    const bool ours = len >= 6 && GetLe32(data) == kRecordMagic;
    c.rejected_version = ours ? static_cast<std::uint16_t>(data[4] | (data[5] << 8)) : std::uint16_t{0};
  }
  return false;
}
}  // namespace

Status Reload(UnitContext& unit) {
  Runtime& rt = unit.calibration;
  if (!rt.loaded) {
    rt.loaded = true;
    rt.bypass = false;
  }
  rt.active = CalibrationSet{};
  rt.load = LoadReport{};
  rt.rejected_version = 0;
  rt.have_storage = HaveStorage(unit);
  if (!rt.have_storage) return Status::kUnavailable;
  RecordStore store(*unit.platform.storage_a, *unit.platform.storage_b);
  std::uint8_t buf[kRecordSize + kMaxTailSize];
  std::size_t len = 0;
  DecodeCtx ctx;
  const Status s = store.Load(buf, sizeof(buf), len, AcceptRecord, &ctx, &rt.load);
  rt.rejected_version = ctx.rejected_version;
  if (s != Status::kOk) return s;
  rt.active = ctx.set;
  return Status::kOk;
}

void PrintStoreReport(UnitContext& unit, TextOut& out) {
  static constexpr char kSlot[2] = {'A', 'B'};
  const Runtime& rt = Bind(unit);
  out.Str("CAL store ");
  if (!rt.have_storage) {
    out.Str("none: identity calibration").Line();
    return;
  }
  if (rt.load.rejected_slot >= 0) {
    out.Str("record ")
        .Uint(rt.load.rejected_sequence)
        .Str(" (slot ")
        .Char(kSlot[rt.load.rejected_slot & 1])
        .Str(") passes its CRC but cannot be decoded (");
    if (rt.rejected_version != 0 && rt.rejected_version != kRecordVersion) {
      out.Str("record version ").Uint(rt.rejected_version).Str(", this firmware reads ").Uint(kRecordVersion);
    } else {
      out.Str("not a calibration record of this firmware");
    }
    out.Str("): ");
  }
  if (rt.load.slot >= 0) {
    out.Str("using record ")
        .Uint(rt.load.sequence)
        .Str(" (slot ")
        .Char(kSlot[rt.load.slot & 1])
        .Str(")")
        .Line();
  } else if (rt.load.rejected_slot >= 0) {
    out.Str("no usable record, identity calibration").Line();
  } else {
    out.Str("no record stored, identity calibration").Line();
  }
}

namespace {
// A stalling store (internal flash) is written only while the unit is not navigating: not aligned, or no
// navigation installed.
bool Navigating(UnitContext& unit) {
  const bool* aligned = unit.hooks.nav_aligned;
  return aligned != nullptr && *aligned;
}
}  // namespace

Status SaveAndActivate(UnitContext& unit, const CalibrationSet& set) {
  Runtime& rt = Bind(unit);
  if (!HaveStorage(unit)) return Status::kUnavailable;
  std::uint8_t buf[kRecordSize + kMaxTailSize];
  if (!EncodeRecord(set, buf, sizeof(buf))) return Status::kInvalidArgument;
  std::size_t tail = 0;  // the other settings stored after the calibration (telemetry profile) are kept
  if (LoadTail(unit, buf + kRecordSize, kMaxTailSize, tail) != Status::kOk) tail = 0;
  // While the other slot holds a record this firmware cannot decode, the record in use is never overwritten.
  const int keep = rt.load.rejected_slot < 0 ? -1 : rt.load.slot >= 0 ? rt.load.slot : rt.load.rejected_slot;
  if (SettingsWriter* w = unit.platform.settings_writer) {
    // EEPROM: the save runs in the background (cal_optimizer task); the new set is active at once.
    std::uint32_t seq = 0;
    const Status st = w->BeginSave(buf, kRecordSize + tail, keep, seq);
    if (st != Status::kOk) return st;
    unit.hooks.settings_store = w;
    rt.active = set;
    return Status::kOk;
  }
  if (unit.platform.storage_stalls_cpu && Navigating(unit)) return Status::kBusy;
  RecordStore store(*unit.platform.storage_a, *unit.platform.storage_b);
  const Status s = store.Save(buf, kRecordSize + tail, keep);
  if (s != Status::kOk) return s;
  DecodeCtx ctx;
  std::size_t len = 0;
  static_cast<void>(store.Load(buf, sizeof(buf), len, AcceptRecord, &ctx, &rt.load));  // the report now
  rt.rejected_version = ctx.rejected_version;
  rt.active = set;
  return Status::kOk;
}

void OnStoreFinished(UnitContext& unit) {
  Runtime& rt = Bind(unit);
  const SettingsWriter* w = unit.platform.settings_writer;
  if (w == nullptr) return;
  if (w->LastResult() == Status::kOk) {
    const int slot = static_cast<int>(w->TargetSlot());
    if (slot == rt.load.rejected_slot) {
      rt.load.rejected_slot = -1;
      rt.rejected_version = 0;
    }
    rt.load.slot = slot;
    rt.load.sequence = w->LastSequence();
    unit.out.Str("CAL store record ")
        .Uint(w->LastSequence())
        .Str(" written (EEPROM, ")
        .Uint(w->eeprom().PageWrites())
        .Str(" page writes since start-up)")
        .Line();
  } else {
    unit.out.Str("ERROR CAL store record ")
        .Uint(w->LastSequence())
        .Str(": ")
        .Str(ToString(w->LastResult()))
        .Str("; the previous record is loaded at the next start")
        .Line();
  }
}

void PrintWear(UnitContext& unit, TextOut& out) {
  // Lifetime wear from the record sequence number (it counts every save since the store was new; saves
  // alternate between the two slots, so each slot's pages or sector went through about half of them).
  const std::uint32_t seq = StoredSequence(unit);
  const std::uint32_t per_slot = (seq + 1u) / 2u;
  if (const SettingsWriter* w = unit.platform.settings_writer) {
    out.Str("CAL wear eeprom: saves ")
        .Uint(seq)
        .Str(" -> ")
        .Uint(per_slot)
        .Str(" write cycles per slot page of ")
        .Uint(drivers::Eeprom24::kEndurancePerPage)
        .Str(" (")
        .Fixed(
            100.0f * static_cast<float>(per_slot) / static_cast<float>(drivers::Eeprom24::kEndurancePerPage),
            4)
        .Str(" %); since start-up: page writes ")
        .Uint(w->eeprom().PageWrites())
        .Str(" ack polls ")
        .Uint(w->eeprom().AckPolls())
        .Str(" saves ")
        .Uint(w->Saves())
        .Str(" failed ")
        .Uint(w->Failures())
        .Line();
    return;
  }
  if (!HaveStorage(unit)) return;
  constexpr std::uint32_t kFlashEndurance = 10000;  // erase cycles per sector (STM32F405 datasheet DS8626)
  out.Str("CAL wear flash: saves ")
      .Uint(seq)
      .Str(" -> ")
      .Uint(per_slot)
      .Str(" erase cycles per sector of ")
      .Uint(kFlashEndurance)
      .Str(" (")
      .Fixed(100.0f * static_cast<float>(per_slot) / kFlashEndurance, 2)
      .Str(" %)")
      .Line();
}

std::uint32_t StoredSequence(UnitContext& unit) {
  if (const SettingsWriter* w = unit.platform.settings_writer) {
    if (w->Busy()) return w->PendingSequence();  // the save running now
  }
  // From the load report kept up to date by Reload and every save (reading both slots again would cost ~23 ms
  // of I2C traffic on the EEPROM).
  const Runtime& rt = Bind(unit);
  const std::uint32_t used = rt.load.slot >= 0 ? rt.load.sequence : 0u;
  const std::uint32_t passed_over = rt.load.rejected_slot >= 0 ? rt.load.rejected_sequence : 0u;
  return static_cast<std::int32_t>(passed_over - used) > 0 ? passed_over : used;
}

Status LoadTail(UnitContext& unit, std::uint8_t* out, std::size_t cap, std::size_t& len) {
  std::uint8_t buf[kRecordSize + kMaxTailSize];
  std::size_t n = 0;
  if (!HaveStorage(unit)) return Status::kUnavailable;
  RecordStore store(*unit.platform.storage_a, *unit.platform.storage_b);
  DecodeCtx ctx;
  const Status s = store.Load(buf, sizeof(buf), n, AcceptRecord, &ctx, nullptr);
  if (s != Status::kOk) return s == Status::kOutOfRange ? Status::kDataLoss : s;
  if (n < kRecordSize) return Status::kDataLoss;
  if (n - kRecordSize > cap || (n > kRecordSize && out == nullptr)) return Status::kOutOfRange;
  for (std::size_t i = kRecordSize; i < n; ++i) out[i - kRecordSize] = buf[i];
  len = n - kRecordSize;
  return Status::kOk;
}

Status SaveTail(UnitContext& unit, const std::uint8_t* tail, std::size_t len) {
  if (len > kMaxTailSize || (len > 0 && tail == nullptr)) return Status::kInvalidArgument;
  if (!HaveStorage(unit)) return Status::kUnavailable;
  std::uint8_t buf[kRecordSize + kMaxTailSize];
  std::size_t n = 0;
  RecordStore store(*unit.platform.storage_a, *unit.platform.storage_b);
  DecodeCtx ctx;
  LoadReport report;
  const Status s = store.Load(buf, sizeof(buf), n, AcceptRecord, &ctx, &report);
  if (s == Status::kUnavailable && report.rejected_slot < 0) {
    if (!EncodeRecord(CalibrationSet{}, buf, sizeof(buf))) return Status::kInvalidArgument;
  } else if (s != Status::kOk || n < kRecordSize) {
    return Status::kDataLoss;
  }
  for (std::size_t i = 0; i < len; ++i) buf[kRecordSize + i] = tail[i];
  // As SaveAndActivate: the record in use survives while the other slot holds one this firmware cannot
  // decode.
  const int keep = report.rejected_slot < 0 ? -1 : report.slot >= 0 ? report.slot : report.rejected_slot;
  if (SettingsWriter* w = unit.platform.settings_writer) {  // EEPROM: in the background, as SaveAndActivate
    std::uint32_t seq = 0;
    const Status st = w->BeginSave(buf, kRecordSize + len, keep, seq);
    if (st == Status::kOk) unit.hooks.settings_store = w;
    return st;
  }
  if (unit.platform.storage_stalls_cpu && Navigating(unit)) return Status::kBusy;
  return store.Save(buf, kRecordSize + len, keep);
}

namespace {
std::uint32_t BlockMagic(const std::uint8_t* b) {
  std::uint32_t m = 0;
  for (int i = 0; i < 4; ++i) m |= static_cast<std::uint32_t>(b[i]) << (8 * i);
  return m;
}
}  // namespace

Status LoadTailBlock(UnitContext& unit, std::uint32_t magic, std::uint8_t* out) {
  std::uint8_t tail[kMaxTailSize];
  std::size_t len = 0;
  const Status s = LoadTail(unit, tail, sizeof tail, len);
  if (s != Status::kOk) return s;
  for (std::size_t off = 0; off + kTailBlockBytes <= len; off += kTailBlockBytes) {
    if (BlockMagic(tail + off) != magic) continue;
    for (std::size_t i = 0; i < kTailBlockBytes; ++i) out[i] = tail[off + i];
    return Status::kOk;
  }
  return Status::kUnavailable;
}

Status SaveTailBlock(UnitContext& unit, const std::uint8_t* block) {
  if (block == nullptr) return Status::kInvalidArgument;
  std::uint8_t tail[kMaxTailSize];
  std::size_t len = 0;
  if (LoadTail(unit, tail, sizeof tail, len) != Status::kOk) len = 0;
  len -= len % kTailBlockBytes;  // whole blocks only
  std::size_t at = len;
  for (std::size_t off = 0; off + kTailBlockBytes <= len; off += kTailBlockBytes) {
    if (BlockMagic(tail + off) == BlockMagic(block)) at = off;
  }
  if (at + kTailBlockBytes > kMaxTailSize) return Status::kInvalidArgument;
  for (std::size_t i = 0; i < kTailBlockBytes; ++i) tail[at + i] = block[i];
  if (at == len) len += kTailBlockBytes;
  return SaveTail(unit, tail, len);
}

// ---- apply.hpp ----

namespace {
void Apply3(const calib::SensorModel<float>& m, float v[3], float temp_c) {
  const calib::Vec3<float> raw(v[0], v[1], v[2]);
  const calib::Vec3<float> out = calib::Apply(m, raw, std::isfinite(temp_c) ? temp_c : m.t_cal_c);
  v[0] = out.x();
  v[1] = out.y();
  v[2] = out.z();
}
}  // namespace

void ApplyImu(const CalibrationSet& set, ImuRaw& raw, float temp_c) {
  for (std::size_t s = 0; s < 4; ++s) {
    if ((set.valid_mask & (1u << s)) != 0) Apply3(set.model[s], raw.accel_sensor_mps2[s], temp_c);
  }
  if ((set.valid_mask & (1u << kGyro)) != 0) Apply3(set.model[kGyro], raw.gyro_axis_radps, temp_c);
}

void ApplyMag(const CalibrationSet& set, float mag_nt[3], float temp_c) {
  if (mag_nt != nullptr && (set.valid_mask & (1u << kMag)) != 0) Apply3(set.model[kMag], mag_nt, temp_c);
}

void ApplyImu(UnitContext& unit, ImuRaw& raw, float temp_c) {
  Runtime& rt = Bind(unit);
  if (!rt.bypass) ApplyImu(rt.active, raw, temp_c);
}

void ApplyMag(UnitContext& unit, float mag_nt[3], float temp_c) {
  Runtime& rt = Bind(unit);
  if (!rt.bypass) ApplyMag(rt.active, mag_nt, temp_c);
}

}  // namespace tn::app::calibration
