// Fixed-capacity ring of timestamped samples for the estimator's delayed sources (pure, no heap), after PX4
// EKF2's RingBuffer: the IMU delay buffer, the output predictor's history and the pending GNSS, magnetometer,
// barometer, still and array-window samples all use it.
//
// Items are kept in the order they were pushed (oldest first); every source feeds its samples in time order,
// so that is time order. A push into a full ring drops the oldest item (the newest data wins, as in PX4's
// ring); a push of an item older than the caller's horizon is refused (TimeRingPush::kTooLate) and changes
// nothing.
#pragma once

#include <cstdint>

namespace tn::math::ins {

/// What Push did with the item.
enum class TimeRingPush : uint8_t {
  kQueued,               // stored
  kQueuedDroppedOldest,  // stored; the ring was full and its oldest item was dropped
  kTooLate,              // refused: its time is before the horizon given (nothing changed)
};

/// Item: any copyable struct (Push and DrainDue read its `t_us`, the time of validity in microseconds).
/// Capacity >= 1.
template <typename Item, int Capacity>
class TimeRing {
  static_assert(Capacity >= 1 && Capacity <= 32767, "TimeRing: 1 <= Capacity <= 32767");

 public:
  static constexpr int kCapacity = Capacity;

  int size() const { return count_; }
  bool empty() const { return count_ == 0; }
  bool full() const { return count_ == Capacity; }
  void clear() {
    head_ = 0;
    count_ = 0;
  }
  /// i-th item from the oldest (0 <= i < size()).
  const Item& operator[](int i) const { return buf_[Slot(i)]; }
  Item& operator[](int i) { return buf_[Slot(i)]; }
  const Item& front() const { return buf_[head_]; }         // the oldest (not empty)
  const Item& back() const { return (*this)[count_ - 1]; }  // the newest (not empty)

  /// Appends `item`, dropping the oldest item first when full. Returns true when an item was dropped.
  bool PushDropOldest(const Item& item) {
    bool dropped = false;
    PushSlot(&dropped) = item;
    return dropped;
  }
  /// Appends `item` unless item.t_us < min_t_us (kTooLate: refused, nothing changed); a full ring drops its
  /// oldest item (kQueuedDroppedOldest).
  TimeRingPush Push(const Item& item, uint64_t min_t_us) {
    if (item.t_us < min_t_us) return TimeRingPush::kTooLate;
    return PushDropOldest(item) ? TimeRingPush::kQueuedDroppedOldest : TimeRingPush::kQueued;
  }
  /// Makes room for a new newest item (dropping the oldest first when full) and returns it, to be filled in
  /// place; *dropped says whether an item was dropped.
  Item& PushSlot(bool* dropped) {
    *dropped = count_ == Capacity;
    if (*dropped) PopFront();
    Item& slot = buf_[Slot(count_)];
    ++count_;
    return slot;
  }
  /// Removes the oldest item (not empty).
  void PopFront() {
    head_ = static_cast<uint16_t>(Slot(1));
    --count_;
  }
  /// Removes every item with t_us <= t_end_us, oldest first, handing each to fuse(const Item&); the others
  /// keep their order.
  template <typename F>
  void DrainDue(uint64_t t_end_us, F&& fuse) {
    int keep = 0;
    for (int i = 0; i < count_; ++i) {
      const Item& it = (*this)[i];
      if (it.t_us <= t_end_us) {
        fuse(it);
      } else {
        if (keep != i) (*this)[keep] = it;
        ++keep;
      }
    }
    count_ = static_cast<uint16_t>(keep);
  }

 private:
  // Unsigned: a power-of-two capacity (the filter's are) makes the modulo a mask.
  unsigned Slot(int i) const { return (static_cast<unsigned>(head_) + static_cast<unsigned>(i)) % Capacity; }

  Item buf_[Capacity];  // default-initialised: every slot is written before it is read
  uint16_t head_ = 0;   // 16-bit: the unit's filter holds seven rings in its short RAM (CCM)
  uint16_t count_ = 0;
};

}  // namespace tn::math::ins
