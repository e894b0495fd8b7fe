#include "drivers/can/can_backend.hpp"

#include "drivers/can/candump_log_bus.hpp"
#include "drivers/can/gs_usb_bus.hpp"
#include "drivers/can/socketcan_bus.hpp"
#include "drivers/can/udp_can_bus.hpp"

#include <stdexcept>

namespace galibr::drivers::can {

CanBackendSpec parse_can_backend(const std::string& spec) {
  const std::string usage = "expected socketcan:IFACE | gs_usb[:SERIAL] | log:FILE | udp:HOST:PORT, got '" + spec + "'";
  CanBackendSpec out;
  const std::size_t colon = spec.find(':');
  out.kind = spec.substr(0, colon);
  const std::string rest = colon == std::string::npos ? "" : spec.substr(colon + 1);
  if (out.kind == "gs_usb") {
    out.target = rest;
    return out;
  }
  if (rest.empty()) throw std::invalid_argument(usage);
  if (out.kind == "socketcan" || out.kind == "log") {
    out.target = rest;
    if (out.kind == "socketcan" && rest.size() > 15) throw std::invalid_argument("interface name too long: " + usage);
    return out;
  }
  if (out.kind == "udp") {
    const std::size_t c = rest.rfind(':');
    if (c == std::string::npos || c == 0) throw std::invalid_argument(usage);
    out.target = rest.substr(0, c);
    try {
      std::size_t used = 0;
      out.port = std::stoi(rest.substr(c + 1), &used);
      if (used != rest.size() - c - 1) throw std::invalid_argument("port");
    } catch (const std::exception&) {
      throw std::invalid_argument("bad port: " + usage);
    }
    if (out.port <= 0 || out.port > 65535) throw std::invalid_argument("bad port: " + usage);
    return out;
  }
  throw std::invalid_argument(usage);
}

std::unique_ptr<CanBus> open_can_backend(const CanBackendSpec& spec, const std::vector<std::uint32_t>& rx_ids,
                                         std::uint32_t bitrate) {
  if (spec.kind == "socketcan") return std::make_unique<SocketCanBus>(spec.target, rx_ids);
  if (spec.kind == "gs_usb") return std::make_unique<GsUsbBus>(spec.target, bitrate);
  if (spec.kind == "log") return std::make_unique<CandumpLogBus>(spec.target);
  if (spec.kind == "udp") return std::make_unique<UdpCanBus>(spec.target, spec.port);
  throw std::runtime_error("unknown CAN backend '" + spec.kind + "'");
}

}  // namespace galibr::drivers::can
