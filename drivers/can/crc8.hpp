#pragma once
// CRC-8/SAE-J1850 (the CRC of AUTOSAR E2E Profile 1): poly 0x1D, init 0xFF, not reflected,
// xorout 0xFF; check("123456789") = 0x4B. Table-free bitwise loop (8 bytes per frame: fast
// enough, no static table to keep in cache).
#include <cstddef>
#include <cstdint>

namespace galibr::drivers::can {

// CRC over `len` bytes; `crc` is the running register (start with kCrc8Init) so a message can be
// fed in pieces. Finish with crc8_finish().
inline constexpr std::uint8_t kCrc8Init = 0xFF;
std::uint8_t crc8_update(std::uint8_t crc, const std::uint8_t* data, std::size_t len);
inline std::uint8_t crc8_finish(std::uint8_t crc) { return static_cast<std::uint8_t>(crc ^ 0xFF); }
inline std::uint8_t crc8_sae_j1850(const std::uint8_t* data, std::size_t len) {
  return crc8_finish(crc8_update(kCrc8Init, data, len));
}

}  // namespace galibr::drivers::can
