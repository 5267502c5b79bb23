// Small hardware interfaces every driver is written against (Pigweed facade style: a public non-virtual
// method checks arguments, a private virtual Do*() does the work). Board implementations live in
// firmware/boards/<board>/, host implementations (simulation, replay, device models) in host_sim/.
#pragma once

#include <cstddef>
#include <cstdint>

#include "drivers/bus/status.hpp"

namespace tn::drivers {

/// Monotonic time since start-up.
class Clock {
 public:
  virtual ~Clock() = default;
  /// Microseconds since start-up; monotonic, wraps after ~584,000 years.
  std::uint64_t NowUs() const { return DoNowUs(); }
  /// Busy-waits at least `us` microseconds (short protocol delays only, never in a task's steady state).
  void DelayUs(std::uint32_t us) { DoDelayUs(us); }

 private:
  virtual std::uint64_t DoNowUs() const = 0;
  virtual void DoDelayUs(std::uint32_t us) = 0;
};

/// Free-running cycle (or instruction) counter used for execution-time accounting.
class CycleCounter {
 public:
  virtual ~CycleCounter() = default;
  /// Current count; wraps modulo 2^32. Differences of two reads are exact while under 2^32.
  std::uint32_t Now() const { return DoNow(); }
  /// Counts per second (CPU clock on the board; instructions per emulated second under QEMU icount).
  std::uint32_t HzValue() const { return DoHz(); }

 private:
  virtual std::uint32_t DoNow() const = 0;
  virtual std::uint32_t DoHz() const = 0;
};

/// Receive errors of a Uart by kind, counted since start-up.
struct UartRxErrors {
  std::uint32_t overruns = 0;     ///< bytes lost in the hardware (overrun: a byte arrived before DR was read)
  std::uint32_t line_errors = 0;  ///< framing, noise or parity errors (the byte is discarded)
  std::uint32_t ring_dropped = 0;  ///< bytes received but lost because the software receive ring was full
};

/// Byte stream (USART). Non-blocking: Write queues what fits, Read returns what has arrived.
class Uart {
 public:
  virtual ~Uart() = default;
  /// Queues up to `len` bytes for transmission; returns how many were accepted (0 when the buffer is full).
  std::size_t Write(const std::uint8_t* data, std::size_t len) {
    if (data == nullptr || len == 0) return 0;
    return DoWrite(data, len);
  }
  /// Copies up to `max_len` received bytes into `out`; returns how many.
  std::size_t Read(std::uint8_t* out, std::size_t max_len) {
    if (out == nullptr || max_len == 0) return 0;
    return DoRead(out, max_len);
  }
  /// Changes the baud rate.
  /// Returns: kOk (the new rate is in force); kInvalidArgument (0, or a rate the port's clock cannot divide
  /// to: the board's USART needs 16 <= BRR <= 0xFFFF); kUnavailable (a port without a settable rate). Any
  /// error leaves the old rate in force.
  Status SetBaud(std::uint32_t baud) {
    if (baud == 0) return Status::kInvalidArgument;
    return DoSetBaud(baud);
  }
  /// Receive errors (overrun, framing, ring-buffer overflow) counted since start-up.
  std::uint32_t ErrorCount() const { return DoErrorCount(); }
  /// The same receive errors by kind (all zero for a port that cannot tell them apart or has none).
  UartRxErrors RxErrors() const { return DoRxErrors(); }

 private:
  virtual std::size_t DoWrite(const std::uint8_t* data, std::size_t len) = 0;
  virtual std::size_t DoRead(std::uint8_t* out, std::size_t max_len) = 0;
  virtual Status DoSetBaud(std::uint32_t baud) = 0;
  virtual std::uint32_t DoErrorCount() const { return 0; }
  virtual UartRxErrors DoRxErrors() const { return UartRxErrors{}; }
};

/// One digital pin (for bit-banged 2-wire/3-wire protocols, chip selects, heater outputs).
class GpioPin {
 public:
  enum class Direction : std::uint8_t { kInput, kOutput };
  virtual ~GpioPin() = default;
  void Set(bool high) { DoSet(high); }
  bool Get() const { return DoGet(); }
  void SetDirection(Direction d) { DoSetDirection(d); }

 private:
  virtual void DoSet(bool high) = 0;
  virtual bool DoGet() const = 0;
  virtual void DoSetDirection(Direction d) = 0;
};

/// A device on an SPI bus: the implementation asserts its chip select around each transfer.
class SpiDevice {
 public:
  virtual ~SpiDevice() = default;
  /// Full-duplex transfer of `len` bytes; `tx` or `rx` may be null (send zeros / discard).
  /// Returns: kOk (all `len` bytes shifted); kInvalidArgument (len 0, or both buffers null: nothing is sent);
  /// kTimeout (TXE/RXNE/BSY did not come within the implementation's spin limit: the transfer stopped part
  /// way, `rx` holds only what arrived); kBusError (mode fault or receive overrun: same). Chip select is
  /// released in every case.
  Status Transfer(const std::uint8_t* tx, std::uint8_t* rx, std::size_t len) {
    if (len == 0 || (tx == nullptr && rx == nullptr)) return Status::kInvalidArgument;
    return DoTransfer(tx, rx, len);
  }

 private:
  virtual Status DoTransfer(const std::uint8_t* tx, std::uint8_t* rx, std::size_t len) = 0;
};

/// Told when an AsyncSpi transfer has finished (called from the bus's completion interrupt on the board).
class AsyncSpiClient {
 public:
  virtual void OnTransferDone() = 0;

 protected:
  ~AsyncSpiClient() = default;
};

/// A full-duplex SPI master that shifts a transfer in the background (SPI + DMA on the board), for one of a
/// few devices on their own chip selects. Begin() selects the device and starts; when the last byte has been
/// received the bus calls client->OnTransferDone(); End() then deselects. tx and rx must stay valid until
/// then.
class AsyncSpi {
 public:
  virtual ~AsyncSpi() = default;
  /// Returns: kOk (started: OnTransferDone() follows); kInvalidArgument (no buffers, len 0 or over 65,535,
  /// a device number the bus does not have, null client); kBusy (a transfer is running: nothing started,
  /// the running one is not disturbed). On an error the client is never called.
  Status Begin(std::uint8_t device, const std::uint8_t* tx, std::uint8_t* rx, std::size_t len,
               AsyncSpiClient* client) {
    if (tx == nullptr || rx == nullptr || len == 0 || client == nullptr) return Status::kInvalidArgument;
    return DoBegin(device, tx, rx, len, client);
  }
  /// Deselects `device` and stops the transfer (finished or not).
  void End(std::uint8_t device) { DoEnd(device); }

 private:
  virtual Status DoBegin(std::uint8_t device, const std::uint8_t* tx, std::uint8_t* rx, std::size_t len,
                         AsyncSpiClient* client) = 0;
  virtual void DoEnd(std::uint8_t device) = 0;
};

/// An I2C bus master (7-bit addresses).
class I2cBus {
 public:
  virtual ~I2cBus() = default;
  /// Writes `tx_len` bytes then (repeated start) reads `rx_len` bytes. Either length may be 0 (not both).
  /// Returns: kOk (all bytes written and read); kInvalidArgument (address over 0x7F, both lengths 0, a null
  /// buffer with a non-zero length: nothing on the bus); kNack (the address or a data byte was not
  /// acknowledged: no such device, or the device refused; a stop is sent); kBusError (bus error, lost
  /// arbitration or overrun); kTimeout (a bus event did not come within the implementation's limit: the
  /// device holds SCL, or the bus is stuck). After an error `rx` is undefined.
  Status WriteRead(std::uint8_t addr7, const std::uint8_t* tx, std::size_t tx_len, std::uint8_t* rx,
                   std::size_t rx_len) {
    if (addr7 > 0x7F || (tx_len == 0 && rx_len == 0) || (tx_len && !tx) || (rx_len && !rx)) {
      return Status::kInvalidArgument;
    }
    return DoWriteRead(addr7, tx, tx_len, rx, rx_len);
  }

 private:
  virtual Status DoWriteRead(std::uint8_t addr7, const std::uint8_t* tx, std::size_t tx_len, std::uint8_t* rx,
                             std::size_t rx_len) = 0;
};

/// One analog input channel of an on-chip ADC.
class AdcChannel {
 public:
  virtual ~AdcChannel() = default;
  /// One conversion into `counts` (0 .. 2^Bits()-1).
  /// Returns: kOk; kTimeout (the end of conversion did not come: `counts` unchanged); kBusError (the ADC
  /// reported an overrun: a result was lost, `counts` unchanged).
  Status Read(std::uint16_t& counts) { return DoRead(counts); }
  std::uint8_t Bits() const { return DoBits(); }
  float ReferenceV() const { return DoReferenceV(); }

 private:
  virtual Status DoRead(std::uint16_t& counts) = 0;
  virtual std::uint8_t DoBits() const = 0;
  virtual float DoReferenceV() const = 0;
};

/// Non-volatile storage (flash sectors on the board, a file on the host), byte addressed.
class NvStorage {
 public:
  virtual ~NvStorage() = default;
  std::size_t Size() const { return DoSize(); }
  /// Returns: kOk; kInvalidArgument (null buffer or len 0); kOutOfRange ([offset, offset+len) outside the
  /// device); kUnavailable (the backing store could not be opened); kBusError (the device did not answer).
  Status Read(std::size_t offset, std::uint8_t* out, std::size_t len) {
    if (out == nullptr || len == 0) return Status::kInvalidArgument;
    if (offset > Size() || len > Size() - offset) return Status::kOutOfRange;
    return DoRead(offset, out, len);
  }
  /// Writes into erased space (programming can only clear bits).
  /// Returns: kOk; kInvalidArgument (null buffer or len 0); kOutOfRange (outside the device); kBusError (a
  /// byte was not erased or did not program: the bytes before it may be written, so a caller keeps a second
  /// copy, as the settings records do); kTimeout (the flash controller stayed busy); kUnavailable (read-only
  /// or no backing store).
  Status Write(std::size_t offset, const std::uint8_t* data, std::size_t len) {
    if (data == nullptr || len == 0) return Status::kInvalidArgument;
    if (offset > Size() || len > Size() - offset) return Status::kOutOfRange;
    return DoWrite(offset, data, len);
  }
  /// Erases the whole device (sets bytes to 0xFF).
  /// Returns: kOk; kBusError (the erase failed or power was lost: contents undefined); kTimeout (the flash
  /// controller stayed busy); kUnavailable (read-only or no backing store).
  Status Erase() { return DoErase(); }

 private:
  virtual std::size_t DoSize() const = 0;
  virtual Status DoRead(std::size_t offset, std::uint8_t* out, std::size_t len) = 0;
  virtual Status DoWrite(std::size_t offset, const std::uint8_t* data, std::size_t len) = 0;
  virtual Status DoErase() = 0;
};

}  // namespace tn::drivers
