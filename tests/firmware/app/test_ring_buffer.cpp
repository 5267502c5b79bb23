// RingBuffer: FIFO order, capacity, full/empty behaviour, bulk operations, concurrent SPSC use.
#include <gtest/gtest.h>

#include <cstdint>
#include <thread>

#include "firmware/app/ring_buffer.hpp"

using tn::app::RingBuffer;

TEST(RingBuffer, FifoOrderAndCapacity) {
  RingBuffer<8> r;
  EXPECT_TRUE(r.Empty());
  for (std::uint8_t i = 0; i < 8; ++i) EXPECT_TRUE(r.Push(i));
  EXPECT_EQ(r.Size(), 8u);
  EXPECT_EQ(r.Free(), 0u);
  EXPECT_FALSE(r.Push(99));  // full: rejected, contents unchanged
  for (std::uint8_t i = 0; i < 8; ++i) {
    std::uint8_t b = 0xAA;
    ASSERT_TRUE(r.Pop(b));
    EXPECT_EQ(b, i);
  }
  std::uint8_t b = 0x55;
  EXPECT_FALSE(r.Pop(b));
  EXPECT_EQ(b, 0x55);  // unchanged on empty
}

TEST(RingBuffer, WrapsAroundManyTimes) {
  RingBuffer<4> r;
  std::uint8_t next_in = 0, next_out = 0;
  for (int round = 0; round < 1000; ++round) {
    for (int k = 0; k < 3; ++k) ASSERT_TRUE(r.Push(next_in++));
    for (int k = 0; k < 3; ++k) {
      std::uint8_t b;
      ASSERT_TRUE(r.Pop(b));
      ASSERT_EQ(b, next_out++);
    }
  }
}

TEST(RingBuffer, BulkPushTakesWhatFitsAndBulkPopWhatIsThere) {
  RingBuffer<16> r;
  std::uint8_t in[20];
  for (int i = 0; i < 20; ++i) in[i] = static_cast<std::uint8_t>(i + 1);
  EXPECT_EQ(r.Push(in, 10), 10u);
  EXPECT_EQ(r.Push(in + 10, 10), 6u);  // only 6 free
  std::uint8_t out[32] = {};
  EXPECT_EQ(r.Pop(out, 32), 16u);
  for (int i = 0; i < 16; ++i) EXPECT_EQ(out[i], i + 1);
  EXPECT_EQ(r.Pop(out, 32), 0u);
}

TEST(RingBuffer, ConcurrentProducerConsumerKeepsEveryByteInOrder) {
  // One thread pushes 500,000 bytes of a known sequence, another pops; the order must be exact.
  static RingBuffer<256> r;
  constexpr std::uint32_t kCount = 500000;
  std::thread producer([] {
    for (std::uint32_t i = 0; i < kCount;) {
      if (r.Push(static_cast<std::uint8_t>(i * 7u))) ++i;
    }
  });
  std::uint32_t errors = 0;
  for (std::uint32_t i = 0; i < kCount;) {
    std::uint8_t b;
    if (r.Pop(b)) {
      if (b != static_cast<std::uint8_t>(i * 7u)) ++errors;
      ++i;
    }
  }
  producer.join();
  EXPECT_EQ(errors, 0u);
  EXPECT_TRUE(r.Empty());
}
