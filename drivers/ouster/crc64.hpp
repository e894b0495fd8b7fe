#pragma once
// CRC-64/XZ (reflected ECMA-182, init and final XOR all ones): the checksum in the last 8 bytes of
// a non-LEGACY Ouster lidar packet with the STANDARD header, computed over all preceding bytes.
#include <cstddef>
#include <cstdint>

namespace galibr::drivers::ouster {

std::uint64_t crc64_xz(const std::uint8_t* data, std::size_t size);

}  // namespace galibr::drivers::ouster
