// Two-slot record store and the RAM flash model: CRC-32 against its published check value, alternation of
// slots, fallback to the older copy when the newer is corrupt or half-written (power loss), bad input.
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "firmware/app/ram_storage.hpp"
#include "firmware/app/record_store.hpp"

using tn::app::RamStorage;
using tn::app::RecordStore;
using tn::app::Status;
using DriverStatus = tn::drivers::Status;  // the storage's own results

namespace {
const std::uint8_t* U8(const char* s) { return reinterpret_cast<const std::uint8_t*>(s); }

std::string LoadString(const RecordStore& rs, Status* st = nullptr) {
  std::uint8_t buf[256];
  std::size_t len = 0;
  const Status s = rs.Load(buf, sizeof(buf), len);
  if (st) *st = s;
  return s == Status::kOk ? std::string(reinterpret_cast<char*>(buf), len) : std::string();
}
}  // namespace

TEST(Crc32, PublishedCheckValue) {
  // CRC-32/ISO-HDLC check value for "123456789" (Williams, "A painless guide to CRC error detection", and the
  // reveng CRC catalogue): 0xCBF43926.
  EXPECT_EQ(tn::app::Crc32(U8("123456789"), 9), 0xCBF43926u);
  EXPECT_EQ(tn::app::Crc32(U8(""), 0), 0u);
  // Streaming in two parts gives the same result.
  EXPECT_EQ(tn::app::Crc32(U8("6789"), 4, tn::app::Crc32(U8("12345"), 5)), 0xCBF43926u);
}

TEST(RamStorage, BehavesLikeNorFlash) {
  RamStorage<16> s;
  std::uint8_t b = 0;
  ASSERT_EQ(s.Read(3, &b, 1), DriverStatus::kOk);
  EXPECT_EQ(b, 0xFF);  // erased
  const std::uint8_t v = 0x0F;
  EXPECT_EQ(s.Write(3, &v, 1), DriverStatus::kOk);
  const std::uint8_t w = 0xF0;
  EXPECT_EQ(s.Write(3, &w, 1), DriverStatus::kBusError);  // would need 0 -> 1: not possible without erase
  EXPECT_EQ(s.Write(15, &v, 2), DriverStatus::kOutOfRange);
  EXPECT_EQ(s.Read(16, &b, 1), DriverStatus::kOutOfRange);
  EXPECT_EQ(s.Write(0, nullptr, 1), DriverStatus::kInvalidArgument);
  EXPECT_EQ(s.Erase(), DriverStatus::kOk);
  EXPECT_EQ(s.Write(3, &w, 1), DriverStatus::kOk);
}

TEST(RecordStore, EmptyStoreHasNoRecord) {
  RamStorage<128> a, b;
  RecordStore rs(a, b);
  Status st;
  EXPECT_EQ(LoadString(rs, &st), "");
  EXPECT_EQ(st, Status::kUnavailable);
  EXPECT_EQ(rs.NewestSequence(), 0u);
}

TEST(RecordStore, SavesAlternateSlotsAndLoadNewest) {
  RamStorage<128> a, b;
  RecordStore rs(a, b);
  ASSERT_EQ(rs.Save(U8("first"), 5), Status::kOk);
  EXPECT_EQ(LoadString(rs), "first");
  EXPECT_EQ(rs.NewestSequence(), 1u);
  ASSERT_EQ(rs.Save(U8("second"), 6), Status::kOk);
  EXPECT_EQ(LoadString(rs), "second");
  // "first" must still be intact in the other slot (slot A): the good copy was not touched.
  EXPECT_EQ(std::memcmp(a.raw() + RecordStore::kHeaderSize, "first", 5), 0);
  ASSERT_EQ(rs.Save(U8("third"), 5), Status::kOk);
  EXPECT_EQ(LoadString(rs), "third");
  EXPECT_EQ(rs.NewestSequence(), 3u);
  EXPECT_EQ(std::memcmp(b.raw() + RecordStore::kHeaderSize, "second", 6), 0);
}

TEST(RecordStore, CorruptNewestFallsBackToOlder) {
  RamStorage<128> a, b;
  RecordStore rs(a, b);
  ASSERT_EQ(rs.Save(U8("good"), 4), Status::kOk);   // slot A, seq 1
  ASSERT_EQ(rs.Save(U8("newer"), 5), Status::kOk);  // slot B, seq 2
  b.raw()[RecordStore::kHeaderSize + 1] ^= 0x01;    // one bit flips in the newer payload
  EXPECT_EQ(LoadString(rs), "good");
  EXPECT_EQ(rs.NewestSequence(), 1u);
  // The next save goes to the corrupt slot B, never over the good slot A.
  ASSERT_EQ(rs.Save(U8("again"), 5), Status::kOk);
  EXPECT_EQ(LoadString(rs), "again");
  EXPECT_EQ(std::memcmp(a.raw() + RecordStore::kHeaderSize, "good", 4), 0);
}

TEST(RecordStore, PowerLossDuringSaveKeepsThePreviousRecord) {
  for (std::size_t cut = 0; cut < RecordStore::kHeaderSize + 8; ++cut) {
    RamStorage<128> a, b;
    RecordStore rs(a, b);
    ASSERT_EQ(rs.Save(U8("stable"), 6), Status::kOk);
    b.FailAfter(cut);  // the power goes after `cut` programmed bytes of the next save
    EXPECT_NE(rs.Save(U8("unlucky!"), 8), Status::kOk) << cut;
    EXPECT_EQ(LoadString(rs), "stable") << cut;
  }
}

TEST(RecordStore, BadInputChangesNothing) {
  RamStorage<64> a, b;
  RecordStore rs(a, b);
  ASSERT_EQ(rs.Save(U8("keep"), 4), Status::kOk);
  EXPECT_EQ(rs.Save(nullptr, 4), Status::kInvalidArgument);
  EXPECT_EQ(rs.Save(U8("x"), 0), Status::kInvalidArgument);
  std::uint8_t big[64] = {};
  EXPECT_EQ(rs.Save(big, sizeof(big)), Status::kOutOfRange);  // 64 + 16 header > 64
  EXPECT_EQ(LoadString(rs), "keep");
  std::uint8_t small[2];
  std::size_t len = 99;
  EXPECT_EQ(rs.Load(small, sizeof(small), len), Status::kOutOfRange);
  EXPECT_EQ(len, 99u);
  EXPECT_EQ(rs.Load(nullptr, 8, len), Status::kInvalidArgument);
}

TEST(RecordStore, SequenceWrapsAround) {
  RamStorage<64> a, b;
  RecordStore rs(a, b);
  ASSERT_EQ(rs.Save(U8("x"), 1), Status::kOk);
  // Forge slot A's sequence to 0xFFFFFFFF (with a valid CRC) by rewriting its header through the store's
  // own format: save into a fresh pair, then patch sequence and CRC independently of the store.
  std::uint8_t* h = a.raw();
  const std::uint32_t seq = 0xFFFFFFFFu;
  std::memcpy(h + 4, &seq, 4);  // little-endian host assumed (x86/ARM)
  std::uint8_t crc_in[9];
  std::memcpy(crc_in, h + 4, 8);
  crc_in[8] = 'x';
  const std::uint32_t crc = tn::app::Crc32(crc_in, 9);
  std::memcpy(h + 12, &crc, 4);
  EXPECT_EQ(rs.NewestSequence(), 0xFFFFFFFFu);
  ASSERT_EQ(rs.Save(U8("y"), 1), Status::kOk);  // seq wraps to 0 in slot B and must count as newer
  EXPECT_EQ(LoadString(rs), "y");
  EXPECT_EQ(rs.NewestSequence(), 0u);
}
