#pragma once
// CRC-32 (IEEE 802.3 / zlib: reflected poly 0xEDB88320, init and xorout 0xFFFFFFFF;
// check("123456789") = 0xCBF43926). Used to checksum the persisted calibration payload.
#include <cstddef>
#include <cstdint>

namespace galibr::firmware {

std::uint32_t crc32_ieee(const void* data, std::size_t len);

}  // namespace galibr::firmware
