#include "drivers/can/crc8.hpp"

namespace galibr::drivers::can {

std::uint8_t crc8_update(std::uint8_t crc, const std::uint8_t* data, std::size_t len) {
  for (std::size_t i = 0; i < len; ++i) {
    crc = static_cast<std::uint8_t>(crc ^ data[i]);
    for (int bit = 0; bit < 8; ++bit) {
      crc = (crc & 0x80) ? static_cast<std::uint8_t>((crc << 1) ^ 0x1D) : static_cast<std::uint8_t>(crc << 1);
    }
  }
  return crc;
}

}  // namespace galibr::drivers::can
