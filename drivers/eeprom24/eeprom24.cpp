#include "drivers/eeprom24/eeprom24.hpp"

namespace tn::drivers {

Status Eeprom24::Read(std::size_t addr, std::uint8_t* out, std::size_t len) {
  if (out == nullptr || len == 0) return Status::kInvalidArgument;
  if (addr >= size_ || len > size_ - addr) return Status::kOutOfRange;
  if (Busy()) return Status::kBusy;
  const std::uint8_t a[2] = {static_cast<std::uint8_t>(addr >> 8), static_cast<std::uint8_t>(addr & 0xFFu)};
  return bus_.WriteRead(addr7_, a, 2, out, len);
}

Status Eeprom24::BeginWrite(std::size_t addr, const std::uint8_t* data, std::size_t len) {
  if (data == nullptr || len == 0) return Status::kInvalidArgument;
  if (addr >= size_ || len > size_ - addr) return Status::kOutOfRange;
  if (Busy()) return Status::kBusy;
  data_ = data;
  addr_ = addr;
  left_ = len;
  polls_ = 0;
  state_ = State::kWrite;
  return Status::kBusy;
}

Status Eeprom24::Fail(Status s) {
  state_ = State::kIdle;
  ++failures_;
  return s;
}

Status Eeprom24::Step() {
  switch (state_) {
    case State::kIdle:
      return Status::kOk;
    case State::kWrite: {
      // Up to the end of this page: the part's address counter wraps inside the page.
      const std::size_t room = page_ - (addr_ % page_);
      const std::size_t n = left_ < room ? left_ : room;
      tx_[0] = static_cast<std::uint8_t>(addr_ >> 8);
      tx_[1] = static_cast<std::uint8_t>(addr_ & 0xFFu);
      for (std::size_t i = 0; i < n; ++i) tx_[2 + i] = data_[i];
      const Status s = bus_.WriteRead(addr7_, tx_, 2 + n, nullptr, 0);
      if (s == Status::kNack) {  // still busy with an earlier cycle (another master's or ours): retry
        ++polls_total_;
        if (++polls_ > kMaxPolls) return Fail(Status::kTimeout);
        return Status::kBusy;
      }
      if (s != Status::kOk) return Fail(s);
      ++page_writes_;
      data_ += n;
      addr_ += n;
      left_ -= n;
      polls_ = 0;
      state_ = State::kPoll;
      return Status::kBusy;
    }
    case State::kPoll: {
      // ACK polling (datasheet 7.0): address the part; it acknowledges once the write cycle is over. The word
      // address bytes only set its pointer (no data byte, so no write cycle starts).
      const std::uint8_t a[2] = {static_cast<std::uint8_t>((addr_ % size_) >> 8),
                                 static_cast<std::uint8_t>(addr_ & 0xFFu)};
      const Status s = bus_.WriteRead(addr7_, a, 2, nullptr, 0);
      if (s == Status::kNack) {
        ++polls_total_;
        if (++polls_ > kMaxPolls) return Fail(Status::kTimeout);
        return Status::kBusy;
      }
      if (s != Status::kOk) return Fail(s);
      polls_ = 0;
      state_ = left_ > 0 ? State::kWrite : State::kIdle;
      return state_ == State::kIdle ? Status::kOk : Status::kBusy;
    }
  }
  return Status::kOk;
}

}  // namespace tn::drivers
