#include "host_sim/models/eeprom24_model.hpp"

namespace tn::host {

void Eeprom24Model::PowerOn() {
  powered_ = true;
  busy_until_ns_ = 0;
  ptr_ = 0;
  cut_after_ = UINT64_MAX;
}

bool Eeprom24Model::Event() {
  ++events_;
  if (cut_after_ == 0) {
    powered_ = false;
    return false;
  }
  if (cut_after_ != UINT64_MAX) --cut_after_;
  return true;
}

drivers::Status Eeprom24Model::DoWriteRead(std::uint8_t addr7, const std::uint8_t* tx, std::size_t tx_len,
                                           std::uint8_t* rx, std::size_t rx_len) {
  BusTime(1);  // start + control byte
  if (!powered_ || addr7 != addr7_) return drivers::Status::kNack;
  if (clock_.NowNs() < busy_until_ns_) {
    ++nacked_while_busy;
    return drivers::Status::kNack;
  }
  if (tx_len > 0) {
    BusTime(tx_len);
    if (tx_len < 2) {
      violations.push_back("write with " + std::to_string(tx_len) + " word-address byte (needs 2)");
      return drivers::Status::kOk;
    }
    const std::size_t addr = (static_cast<std::size_t>(tx[0]) << 8) | tx[1];
    if (addr >= mem.size())
      violations.push_back("word address " + std::to_string(addr) + " beyond the array");
    ptr_ = addr % mem.size();
    const std::size_t n = tx_len - 2;
    if (n > 0) {
      if (rx_len > 0) violations.push_back("data bytes then a repeated start: the page write never starts");
      const std::size_t page_start = ptr_ - ptr_ % page_;
      if (n > page_)
        violations.push_back("page write of " + std::to_string(n) + " bytes (page " + std::to_string(page_) +
                             ")");
      if (ptr_ % page_ + n > page_)
        violations.push_back("page write crosses the page boundary at " + std::to_string(page_start + page_));
      // Bytes go into the page buffer; the address counter's low bits wrap inside the page.
      std::vector<std::size_t> at;
      std::vector<std::uint8_t> val;
      for (std::size_t i = 0; i < n; ++i) {
        if (!Event()) return drivers::Status::kNack;  // power gone while latching: nothing is written
        at.push_back(page_start + (ptr_ - page_start + i) % page_);
        val.push_back(tx[2 + i]);
      }
      // STOP: the self-timed write cycle of the whole page.
      ++page_cycles[page_start / page_];
      if (!Event()) {
        for (std::size_t i = 0; i < at.size(); ++i) {
          mem[at[i]] = i < at.size() / 2 ? val[i] : static_cast<std::uint8_t>(val[i] ^ 0xA5u ^ mem[at[i]]);
        }
        return drivers::Status::kOk;  // the master saw its ACKs; the part dies during the cycle
      }
      for (std::size_t i = 0; i < at.size(); ++i) mem[at[i]] = val[i];
      busy_until_ns_ = clock_.NowNs() + t_wc_ns;
      ptr_ = at.back() + 1 - page_start == page_ ? page_start : at.back() + 1;
      return drivers::Status::kOk;
    }
  }
  if (rx_len > 0) {
    BusTime(rx_len + 1);
    for (std::size_t i = 0; i < rx_len; ++i) {
      rx[i] = mem[ptr_];
      ptr_ = (ptr_ + 1) % mem.size();
    }
  }
  return drivers::Status::kOk;
}

}  // namespace tn::host
