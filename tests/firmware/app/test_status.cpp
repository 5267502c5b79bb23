// The application's status (firmware/app/status.hpp): the words the console prints (docs/calibration.md and
// docs/telemetry.md quote them), the one conversion from a driver's result with its documented table, and the
// record store as the first place a driver's result crosses into the application.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>

#include "firmware/app/ram_storage.hpp"
#include "firmware/app/record_store.hpp"
#include "firmware/app/status.hpp"

namespace {

using tn::app::Status;
using DriverStatus = tn::drivers::Status;

static_assert(sizeof(Status) == 1, "one byte, as the drivers' status: the change costs no flash or RAM");

TEST(AppStatus, ConsoleWords) {
  // The words the user docs quote: "NOT stored: save failed (busy)", "ERROR CAL CLEAR: busy"
  // (docs/calibration.md), "OUTPUT NMEA 5 Hz (active, not stored: corrupt data)" (docs/telemetry.md).
  const struct {
    Status s;
    const char* words;
  } kTable[] = {
      {Status::kOk, "ok"},
      {Status::kInvalidArgument, "invalid argument"},
      {Status::kOutOfRange, "out of range"},
      {Status::kFailedPrecondition, "failed precondition"},
      {Status::kUnavailable, "unavailable"},
      {Status::kBusy, "busy"},
      {Status::kDataLoss, "corrupt data"},
  };
  for (const auto& row : kTable) EXPECT_STREQ(tn::app::ToString(row.s), row.words);
  EXPECT_STREQ(tn::app::ToString(static_cast<Status>(200)), "unknown");
}

TEST(AppStatus, FromDriverFollowsItsTable) {
  // docs/conventions.md "Errors": a device that did not answer, answered wrongly or failed its self-test is
  // unavailable to the application; a failed CRC or plausibility check is a data loss; the rest keep their
  // meaning.
  const struct {
    DriverStatus d;
    Status app;
  } kTable[] = {
      {DriverStatus::kOk, Status::kOk},
      {DriverStatus::kInvalidArgument, Status::kInvalidArgument},
      {DriverStatus::kTimeout, Status::kUnavailable},
      {DriverStatus::kNack, Status::kUnavailable},
      {DriverStatus::kBusError, Status::kUnavailable},
      {DriverStatus::kBusy, Status::kBusy},
      {DriverStatus::kCorrupt, Status::kDataLoss},
      {DriverStatus::kOutOfRange, Status::kOutOfRange},
      {DriverStatus::kUnavailable, Status::kUnavailable},
      {DriverStatus::kIdentityMismatch, Status::kUnavailable},
      {DriverStatus::kSelfTestFailed, Status::kUnavailable},
  };
  for (const auto& row : kTable) {
    EXPECT_EQ(tn::app::FromDriver(row.d), row.app) << tn::drivers::ToString(row.d);
  }
}

TEST(AppStatus, RecordStoreReportsAFailingFlashAsUnavailable) {
  // GIVEN flash that stops programming (the RAM model returns the bus error a NOR flash controller reports)
  tn::app::RamStorage<128> a, b;
  tn::app::RecordStore store(a, b);
  const std::uint8_t first[4] = {1, 2, 3, 4};
  ASSERT_EQ(store.Save(first, sizeof first), Status::kOk);
  b.FailAfter(0);
  a.FailAfter(0);
  // WHEN a record is saved, THEN the store says the storage is unavailable, and the old record stays.
  const std::uint8_t second[4] = {5, 6, 7, 8};
  EXPECT_EQ(store.Save(second, sizeof second), Status::kUnavailable);
  std::uint8_t out[8] = {};
  std::size_t len = 0;
  ASSERT_EQ(store.Load(out, sizeof out, len), Status::kOk);
  ASSERT_EQ(len, sizeof first);
  EXPECT_EQ(std::memcmp(out, first, sizeof first), 0);
}

bool RejectAll(const std::uint8_t*, std::size_t, void*) { return false; }

TEST(AppStatus, RecordStoreReportsARejectedRecordAsDataLoss) {
  tn::app::RamStorage<128> a, b;
  tn::app::RecordStore store(a, b);
  const std::uint8_t rec[4] = {1, 2, 3, 4};
  ASSERT_EQ(store.Save(rec, sizeof rec), Status::kOk);
  std::uint8_t out[8] = {};
  std::size_t len = 0;
  // A record behind a valid CRC that the reader cannot use (a wrong version): the data is lost to it.
  EXPECT_EQ(store.Load(out, sizeof out, len, RejectAll, nullptr, nullptr), Status::kDataLoss);
  tn::app::RamStorage<128> c, d;
  tn::app::RecordStore empty(c, d);
  EXPECT_EQ(empty.Load(out, sizeof out, len, RejectAll, nullptr, nullptr), Status::kUnavailable);
}

}  // namespace
