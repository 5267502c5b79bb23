// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320, init and final XOR 0xFFFFFFFF), as used by zlib/PNG.
// Check value: Crc32("123456789") == 0xCBF43926.
#pragma once

#include <cstddef>
#include <cstdint>

namespace tn::drivers::recording {

/// Continues a CRC over `len` more bytes; start with `crc = 0` for a fresh CRC.
std::uint32_t Crc32Update(std::uint32_t crc, const std::uint8_t* data, std::size_t len);

inline std::uint32_t Crc32(const std::uint8_t* data, std::size_t len) { return Crc32Update(0, data, len); }

}  // namespace tn::drivers::recording
