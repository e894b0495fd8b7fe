#pragma once
// Parses a --can backend spec and opens it:
//   socketcan:IFACE | gs_usb[:SERIAL] | log:FILE | udp:HOST:PORT
#include "drivers/can/can_bus.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace galibr::drivers::can {

struct CanBackendSpec {
  std::string kind;     // socketcan | gs_usb | log | udp
  std::string target;   // iface, serial, file, host
  int port = 0;         // udp only
};

// Throws std::invalid_argument with the expected syntax on a malformed spec.
CanBackendSpec parse_can_backend(const std::string& spec);

// Opens the backend; throws std::runtime_error (naming the backend and the OS error) on failure.
// rx_ids: data frame ids to receive (socketcan filter). bitrate: gs_usb only.
std::unique_ptr<CanBus> open_can_backend(const CanBackendSpec& spec, const std::vector<std::uint32_t>& rx_ids,
                                         std::uint32_t bitrate = 500000);

}  // namespace galibr::drivers::can
