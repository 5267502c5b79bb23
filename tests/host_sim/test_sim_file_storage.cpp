// Host file-backed NvStorage: flash semantics, persistence across re-open, and the record store on top.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <string>

#include "firmware/app/record_store.hpp"
#include "host_sim/file_storage.hpp"

using tn::app::Status;
using DriverStatus = tn::drivers::Status;  // the storage's own results

namespace {
std::string TempPath(const char* tag) {
  return std::string("/tmp/tetranav_fs_") + tag + "_" + std::to_string(getpid());
}
}  // namespace

TEST(FileStorage, FlashSemanticsAndPersistence) {
  const std::string p = TempPath("a");
  std::remove(p.c_str());
  {
    tn::host::FileStorage s(p, 64);
    ASSERT_TRUE(s.ok());
    const std::uint8_t v[2] = {0x12, 0x34};
    EXPECT_EQ(s.Write(10, v, 2), DriverStatus::kOk);
    const std::uint8_t w = 0xFF;
    EXPECT_EQ(s.Write(10, &w, 1), DriverStatus::kBusError);  // 0 -> 1 needs an erase
    EXPECT_EQ(s.Write(63, v, 2), DriverStatus::kOutOfRange);
  }
  {
    tn::host::FileStorage s(p, 64);  // re-open: the data survived
    ASSERT_TRUE(s.ok());
    std::uint8_t r[2] = {};
    ASSERT_EQ(s.Read(10, r, 2), DriverStatus::kOk);
    EXPECT_EQ(r[0], 0x12);
    EXPECT_EQ(r[1], 0x34);
    EXPECT_EQ(s.Erase(), DriverStatus::kOk);
    ASSERT_EQ(s.Read(10, r, 2), DriverStatus::kOk);
    EXPECT_EQ(r[0], 0xFF);
  }
  tn::host::FileStorage wrong(p, 128);  // a file of another size is not accepted
  EXPECT_FALSE(wrong.ok());
  std::uint8_t b;
  EXPECT_EQ(wrong.Read(0, &b, 1), DriverStatus::kUnavailable);
  std::remove(p.c_str());
  tn::host::FileStorage bad("/nonexistent_dir_tetranav/x", 16);
  EXPECT_FALSE(bad.ok());
}

TEST(FileStorage, RecordSurvivesRestart) {
  const std::string pa = TempPath("ra"), pb = TempPath("rb");
  std::remove(pa.c_str());
  std::remove(pb.c_str());
  {
    tn::host::FileStorage a(pa, 256), b(pb, 256);
    tn::app::RecordStore rs(a, b);
    ASSERT_EQ(rs.Save(reinterpret_cast<const std::uint8_t*>("cal-1"), 5), Status::kOk);
    ASSERT_EQ(rs.Save(reinterpret_cast<const std::uint8_t*>("cal-2"), 5), Status::kOk);
  }
  tn::host::FileStorage a(pa, 256), b(pb, 256);
  tn::app::RecordStore rs(a, b);
  std::uint8_t buf[16];
  std::size_t len = 0;
  ASSERT_EQ(rs.Load(buf, sizeof(buf), len), Status::kOk);
  EXPECT_EQ(std::string(reinterpret_cast<char*>(buf), len), "cal-2");
  EXPECT_EQ(rs.NewestSequence(), 2u);
  std::remove(pa.c_str());
  std::remove(pb.c_str());
}

TEST(SimGpioPin, DirectionAndLevels) {
  tn::host::SimGpioPin pin;
  pin.input_level = true;
  EXPECT_TRUE(pin.Get());
  pin.SetDirection(tn::drivers::GpioPin::Direction::kOutput);
  pin.Set(false);
  EXPECT_FALSE(pin.Get());
  EXPECT_FALSE(pin.output_level());
}
