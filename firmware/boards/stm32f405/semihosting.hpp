// ARM semihosting (ARM DUI 0471, "Semihosting operations"; QEMU: -semihosting-config
// enable=on,target=native). Only for the QEMU bench, replay and test images: on a board without a debugger
// attached BKPT 0xAB faults.
#pragma once

#include <cstddef>
#include <cstdint>

namespace tn::board::semihosting {

inline std::uint32_t Call(std::uint32_t op, const void* arg) {
  register std::uint32_t r0 asm("r0") = op;
  register const void* r1 asm("r1") = arg;
  asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

/// SYS_WRITE0 (0x04): writes a NUL-terminated string to the debugger console.
inline void Write0(const char* s) { static_cast<void>(Call(0x04u, s)); }

/// SYS_OPEN (0x01): opens a host file; `mode` is the ISO C fopen index (0 "r", 1 "rb", 4 "w", 5 "wb").
/// Returns the handle, or -1. QEMU resolves relative names against its working directory.
inline int Open(const char* name, std::uint32_t mode) {
  std::size_t len = 0;
  while (name[len] != '\0') ++len;
  const std::uint32_t block[3] = {reinterpret_cast<std::uint32_t>(name), mode,
                                  static_cast<std::uint32_t>(len)};
  return static_cast<int>(Call(0x01u, block));
}
/// SYS_CLOSE (0x02). Returns 0 on success.
inline int Close(int handle) {
  const std::uint32_t block[1] = {static_cast<std::uint32_t>(handle)};
  return static_cast<int>(Call(0x02u, block));
}
/// SYS_WRITE (0x05): returns the number of bytes NOT written (0 on success).
inline std::size_t Write(int handle, const void* data, std::size_t len) {
  const std::uint32_t block[3] = {static_cast<std::uint32_t>(handle), reinterpret_cast<std::uint32_t>(data),
                                  static_cast<std::uint32_t>(len)};
  return Call(0x05u, block);
}
/// SYS_READ (0x06): reads up to `cap` bytes; returns how many were read (0 at the end of the file or on
/// error).
inline std::size_t Read(int handle, void* out, std::size_t cap) {
  const std::uint32_t block[3] = {static_cast<std::uint32_t>(handle), reinterpret_cast<std::uint32_t>(out),
                                  static_cast<std::uint32_t>(cap)};
  const std::uint32_t not_read = Call(0x06u, block);
  return not_read > cap ? 0u : cap - not_read;
}
/// SYS_FLEN (0x0C): the file's length in bytes, or -1.
inline long Flen(int handle) {
  const std::uint32_t block[1] = {static_cast<std::uint32_t>(handle)};
  return static_cast<long>(static_cast<std::int32_t>(Call(0x0Cu, block)));
}
/// SYS_GET_CMDLINE (0x15): the command line (QEMU: -semihosting-config arg=...), NUL-terminated in `out`.
/// Returns its length, or -1 when it does not fit or is unavailable.
inline int GetCmdline(char* out, std::size_t cap) {
  std::uint32_t block[2] = {reinterpret_cast<std::uint32_t>(out), static_cast<std::uint32_t>(cap)};
  if (Call(0x15u, block) != 0) return -1;
  return static_cast<int>(block[1]);
}

/// SYS_EXIT_EXTENDED (0x20) with ADP_Stopped_ApplicationExit: ends the emulator with exit status `code`.
[[noreturn]] inline void Exit(std::uint32_t code) {
  const std::uint32_t block[2] = {0x20026u, code};
  static_cast<void>(Call(0x20u, block));
  for (;;) {
  }
}

}  // namespace tn::board::semihosting
