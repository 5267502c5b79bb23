// Power loss while the settings are saved: a real-size calibration record (all six sensors calibrated, 492
// bytes + the 16-byte store header) saved over two older records, with the power cut after every single event
// of the save, on the EEPROM model (each byte latched into the page buffer, each page's write cycle) and on
// the flash model (each byte programmed, the sector erase). After every cut the unit powers up again and
// loads: it must get the previous record or the new one, byte for byte, never none and never a mix (0 lost
// records).
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "drivers/eeprom24/eeprom24.hpp"
#include "firmware/app/calibration/calibration_set.hpp"
#include "firmware/app/record_store.hpp"
#include "firmware/app/settings_store.hpp"
#include "host_sim/models/eeprom24_model.hpp"
#include "host_sim/models/flash_sector_model.hpp"

namespace cal = tn::app::calibration;
using tn::app::Status;

namespace {

std::vector<std::uint8_t> Record(float k) {
  cal::CalibrationSet set;
  for (std::size_t s = 0; s < cal::kSlotCount; ++s) {
    set.model[s].matrix =
        tn::calib::Mat3<float>::Identity() * (1.0f + 0.01f * k + 0.001f * static_cast<float>(s));
    set.model[s].bias = tn::calib::Vec3<float>(0.1f * k, -0.2f * k, 0.3f + static_cast<float>(s));
    set.residual_rms[s] = 0.002f * k;
    set.poses[s] = static_cast<std::uint16_t>(90 + s);
    set.parameters[s] = 12;
  }
  set.valid_mask = (1u << cal::kSlotCount) - 1u;
  std::vector<std::uint8_t> buf(cal::kRecordSize);
  EXPECT_TRUE(cal::EncodeRecord(set, buf.data(), buf.size()));
  return buf;
}

bool Decodes(const std::uint8_t* data, std::size_t len, void*) {
  cal::CalibrationSet set;
  return cal::DecodeRecord(data, len, set);
}

// What a freshly powered-up unit loads: 0 none, 1 the old record, 2 the new one, -1 something else.
int Loaded(tn::app::RecordStore& store, const std::vector<std::uint8_t>& old_rec,
           const std::vector<std::uint8_t>& new_rec) {
  std::vector<std::uint8_t> buf(1024);
  std::size_t len = 0;
  if (store.Load(buf.data(), buf.size(), len, Decodes, nullptr, nullptr) != Status::kOk) return 0;
  buf.resize(len);
  if (buf == old_rec) return 1;
  if (buf == new_rec) return 2;
  return -1;
}

constexpr std::size_t kSlotBytes = 1024;  // 16 pages of a 24LC256

void RunEepromSave(tn::app::SettingsWriter& w, const std::vector<std::uint8_t>& rec) {
  std::uint32_t seq = 0;
  ASSERT_EQ(w.BeginSave(rec.data(), rec.size(), -1, seq), Status::kOk);
  int steps = 0;
  while (w.Step() && ++steps < 200000) {
  }
  ASSERT_EQ(w.LastResult(), Status::kOk);
}

TEST(SettingsPowerLoss, EepromEveryByteAndPage) {
  const auto r0 = Record(0), r1 = Record(1), r2 = Record(2);
  // The state before the interrupted save: r0 in one slot, r1 (newest) in the other.
  tn::host::ModelClock clock;
  tn::host::Eeprom24Model base(clock, 32768, 64);
  {
    tn::drivers::Eeprom24 e(base, tn::drivers::Eeprom24Part::k24lc256);
    tn::app::SettingsWriter w(e, kSlotBytes);
    RunEepromSave(w, r0);
    RunEepromSave(w, r1);
  }
  // A complete save of r2 (to slot A at address 0), to count its events: the payload at 16..507 is 48 bytes
  // of page 0, six full pages and 60 bytes of page 7 (8 page writes), then the 16-byte header in page 0: 9
  // cycles.
  std::uint64_t total_events = 0;
  {
    tn::host::Eeprom24Model m = base;
    tn::drivers::Eeprom24 e(m, tn::drivers::Eeprom24Part::k24lc256);
    tn::app::SettingsWriter w(e, kSlotBytes);
    const std::uint64_t before = m.events();
    RunEepromSave(w, r2);
    total_events = m.events() - before;
    EXPECT_EQ(e.PageWrites(), 9u);
    EXPECT_EQ(total_events, 492u + 16u + 9u);  // bytes latched + write cycles
    EXPECT_TRUE(m.violations.empty());
  }
  int lost = 0, old_kept = 0, new_loaded = 0;
  for (std::uint64_t cut = 0; cut <= total_events; ++cut) {
    tn::host::Eeprom24Model m = base;
    {
      tn::drivers::Eeprom24 e(m, tn::drivers::Eeprom24Part::k24lc256);
      tn::app::SettingsWriter w(e, kSlotBytes);
      m.PowerCutAfter(cut);
      std::uint32_t seq = 0;
      ASSERT_EQ(w.BeginSave(r2.data(), r2.size(), -1, seq), Status::kOk);
      while (m.powered() && w.Step()) {
      }
      w.Abandon();  // the MCU loses power too
    }
    m.PowerOn();
    clock.AdvanceUs(10000);
    tn::drivers::Eeprom24 e(m, tn::drivers::Eeprom24Part::k24lc256);
    tn::app::SettingsWriter w(e, kSlotBytes);
    tn::app::RecordStore store(w.slot_a(), w.slot_b());
    const int got = Loaded(store, r1, r2);
    if (got <= 0) ++lost;
    if (got == 1) ++old_kept;
    if (got == 2) ++new_loaded;
    EXPECT_TRUE(m.violations.empty()) << cut;
  }
  EXPECT_EQ(lost, 0);
  EXPECT_GT(old_kept, 500);  // every cut before the header's write cycle completed
  EXPECT_GE(new_loaded, 1);  // the uncut save
}

TEST(SettingsPowerLoss, FlashEveryByteAndTheErase) {
  const auto r0 = Record(0), r1 = Record(1), r2 = Record(2);
  tn::host::FlashSectorModel a0(kSlotBytes), b0(kSlotBytes);
  {
    tn::app::RecordStore store(a0, b0);
    ASSERT_EQ(store.Save(r0.data(), r0.size()), Status::kOk);
    ASSERT_EQ(store.Save(r1.data(), r1.size()), Status::kOk);
  }
  const std::uint64_t total_events = 1 + 492 + 16;  // the erase, payload bytes, header bytes
  int lost = 0, interrupted_erases = 0;
  for (std::uint64_t cut = 0; cut <= total_events; ++cut) {
    tn::host::FlashSectorModel a = a0, b = b0;
    a.PowerCutAfter(cut);  // r2 goes to slot A (slot B holds the newest, r1)
    b.PowerCutAfter(cut);
    {
      tn::app::RecordStore store(a, b);
      const Status s = store.Save(r2.data(), r2.size());
      EXPECT_EQ(s == Status::kOk, cut == total_events) << cut;
    }
    if (cut == 0) ++interrupted_erases;
    a.PowerOn();
    b.PowerOn();
    tn::app::RecordStore store(a, b);
    const int got = Loaded(store, r1, r2);
    EXPECT_EQ(got, cut == total_events ? 2 : 1) << cut;
    if (got <= 0) ++lost;
    EXPECT_EQ(a.erase_cycles, a0.erase_cycles + 1) << cut;
  }
  EXPECT_EQ(lost, 0);
  EXPECT_EQ(interrupted_erases, 1);
}

}  // namespace
