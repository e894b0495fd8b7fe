#pragma once
// IPv4 UDP endpoints: parsing "HOST:PORT" / "udp:HOST:PORT" and conversion to sockaddr_in.
// Only numeric IPv4 addresses (and "localhost") are accepted: no DNS on the robot.
#include <netinet/in.h>

#include <cstdint>
#include <string>

namespace galibr::drivers::net {

struct Endpoint {
  std::uint32_t address = 0;  // host byte order (INADDR_ANY = 0)
  std::uint16_t port = 0;
};

// Parses "A.B.C.D:PORT" (an optional "udp:" prefix is stripped). Throws InputError naming `what`.
Endpoint parse_endpoint(const std::string& text, const std::string& what = "endpoint");
// Parses a dotted-quad IPv4 address ("localhost" = 127.0.0.1). Throws InputError.
std::uint32_t parse_ipv4(const std::string& text, const std::string& what = "address");
std::string to_string(const Endpoint& endpoint);
std::string ipv4_to_string(std::uint32_t address);
sockaddr_in to_sockaddr(const Endpoint& endpoint);
Endpoint from_sockaddr(const sockaddr_in& addr);

}  // namespace galibr::drivers::net
