#include "drivers/net/udp_endpoint.hpp"

#include "drivers/io/input_error.hpp"

#include <arpa/inet.h>

#include <cstring>

namespace galibr::drivers::net {

std::uint32_t parse_ipv4(const std::string& text, const std::string& what) {
  const std::string host = text == "localhost" ? std::string("127.0.0.1") : text;
  in_addr addr{};
  if (inet_pton(AF_INET, host.c_str(), &addr) != 1)
    throw InputError(what, "'" + text + "' is not a numeric IPv4 address (A.B.C.D)");
  return ntohl(addr.s_addr);
}

Endpoint parse_endpoint(const std::string& text, const std::string& what) {
  std::string rest = text;
  if (rest.rfind("udp:", 0) == 0) rest = rest.substr(4);
  const auto colon = rest.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 >= rest.size())
    throw InputError(what, "'" + text + "' is not HOST:PORT");
  Endpoint e;
  e.address = parse_ipv4(rest.substr(0, colon), what);
  const std::string port = rest.substr(colon + 1);
  unsigned long value = 0;
  for (char c : port) {
    if (c < '0' || c > '9') throw InputError(what, "port '" + port + "' is not a number");
    value = value * 10 + static_cast<unsigned long>(c - '0');
    if (value > 65535) throw InputError(what, "port '" + port + "' is above 65535");
  }
  e.port = static_cast<std::uint16_t>(value);
  return e;
}

std::string ipv4_to_string(std::uint32_t address) {
  return std::to_string((address >> 24) & 0xff) + "." + std::to_string((address >> 16) & 0xff) + "." +
         std::to_string((address >> 8) & 0xff) + "." + std::to_string(address & 0xff);
}

std::string to_string(const Endpoint& endpoint) {
  return ipv4_to_string(endpoint.address) + ":" + std::to_string(endpoint.port);
}

sockaddr_in to_sockaddr(const Endpoint& endpoint) {
  sockaddr_in addr;
  std::memset(&addr, 0, sizeof addr);
  addr.sin_family = AF_INET;
  addr.sin_port = htons(endpoint.port);
  addr.sin_addr.s_addr = htonl(endpoint.address);
  return addr;
}

Endpoint from_sockaddr(const sockaddr_in& addr) {
  return Endpoint{ntohl(addr.sin_addr.s_addr), ntohs(addr.sin_port)};
}

}  // namespace galibr::drivers::net
