#include "drivers/io/pcap_writer.hpp"

#include "drivers/io/input_error.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace galibr::drivers {

namespace {

constexpr std::uint32_t kMagicNanosecond = 0xA1B23C4D;
constexpr std::size_t kEthernetHeader = 14, kIpHeader = 20, kUdpHeader = 8;

template <typename T>
void put_le(std::vector<std::uint8_t>& out, T v) {
  for (std::size_t i = 0; i < sizeof(T); ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void put_be16(std::uint8_t* p, std::uint32_t v) {
  p[0] = static_cast<std::uint8_t>(v >> 8);
  p[1] = static_cast<std::uint8_t>(v);
}
void put_be32(std::uint8_t* p, std::uint32_t v) {
  put_be16(p, v >> 16);
  put_be16(p + 2, v & 0xFFFF);
}
std::uint16_t ip_checksum(const std::uint8_t* h) {
  std::uint32_t sum = 0;
  for (std::size_t i = 0; i < kIpHeader; i += 2) sum += static_cast<std::uint32_t>(h[i] << 8 | h[i + 1]);
  while (sum >> 16) sum = (sum & 0xFFFF) + (sum >> 16);
  return static_cast<std::uint16_t>(~sum);
}

}  // namespace

PcapWriter::PcapWriter(const std::filesystem::path& path, PcapWriterConfig config)
    : path_(path.string()), config_(config), out_(path, std::ios::binary | std::ios::trunc) {
  if (!out_) throw InputError(path_, std::string("cannot create (") + std::strerror(errno) + ")");
  if (config_.mtu < 68 || config_.mtu > 65535) throw std::invalid_argument("PcapWriter: MTU must be 68..65535");
  std::vector<std::uint8_t> h;
  put_le<std::uint32_t>(h, kMagicNanosecond);
  put_le<std::uint16_t>(h, 2);
  put_le<std::uint16_t>(h, 4);
  put_le<std::int32_t>(h, 0);        // thiszone
  put_le<std::uint32_t>(h, 0);       // sigfigs
  put_le<std::uint32_t>(h, 262144);  // snaplen
  put_le<std::uint32_t>(h, 1);       // LINKTYPE_ETHERNET
  out_.write(reinterpret_cast<const char*>(h.data()), static_cast<std::streamsize>(h.size()));
}

PcapWriter::~PcapWriter() {
  if (out_.is_open()) out_.close();
}

void PcapWriter::close() {
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  if (!ok) throw InputError(path_, "write failed");
}

void PcapWriter::write_record(std::int64_t ns, const std::uint8_t* frame, std::size_t size) {
  std::vector<std::uint8_t> h;
  put_le<std::uint32_t>(h, static_cast<std::uint32_t>(ns / 1'000'000'000));
  put_le<std::uint32_t>(h, static_cast<std::uint32_t>(ns % 1'000'000'000));
  put_le<std::uint32_t>(h, static_cast<std::uint32_t>(size));
  put_le<std::uint32_t>(h, static_cast<std::uint32_t>(size));
  out_.write(reinterpret_cast<const char*>(h.data()), static_cast<std::streamsize>(h.size()));
  out_.write(reinterpret_cast<const char*>(frame), static_cast<std::streamsize>(size));
  if (!out_) throw InputError(path_, "write failed");
  ++records_;
}

void PcapWriter::write_udp(std::int64_t ns, std::uint16_t src_port, std::uint16_t dst_port,
                           std::span<const std::uint8_t> payload) {
  if (payload.size() > 65535 - kIpHeader - kUdpHeader)
    throw std::invalid_argument("PcapWriter: UDP payload of " + std::to_string(payload.size()) +
                                " bytes exceeds 65507");
  if (ns < 0) throw std::invalid_argument("PcapWriter: negative capture time");
  // The UDP datagram as the IP payload (checksum 0 = none, allowed for IPv4).
  std::vector<std::uint8_t> udp(kUdpHeader + payload.size());
  put_be16(udp.data(), src_port);
  put_be16(udp.data() + 2, dst_port);
  put_be16(udp.data() + 4, static_cast<std::uint32_t>(udp.size()));
  std::memcpy(udp.data() + kUdpHeader, payload.data(), payload.size());

  const std::size_t max_chunk = (static_cast<std::size_t>(config_.mtu) - kIpHeader) / 8 * 8;
  const std::uint16_t id = ip_id_++;
  std::vector<std::uint8_t> frame;
  for (std::size_t off = 0; off < udp.size() || off == 0; off += max_chunk) {
    const std::size_t chunk = std::min(max_chunk, udp.size() - off);
    const bool more = off + chunk < udp.size();
    frame.assign(kEthernetHeader + kIpHeader + chunk, 0);
    std::uint8_t* eth = frame.data();
    const std::uint8_t dst_mac[6] = {0xff, 0xff, 0xff, 0xff, 0xff, 0xff};
    const std::uint8_t src_mac[6] = {0xbc, 0x0f, 0xa7, 0x00, 0x00, 0x01};  // Ouster OUI
    std::memcpy(eth, dst_mac, 6);
    std::memcpy(eth + 6, src_mac, 6);
    put_be16(eth + 12, 0x0800);
    std::uint8_t* ip = eth + kEthernetHeader;
    ip[0] = 0x45;
    put_be16(ip + 2, static_cast<std::uint32_t>(kIpHeader + chunk));
    put_be16(ip + 4, id);
    put_be16(ip + 6, (more ? 0x2000u : 0u) | static_cast<std::uint32_t>(off / 8));
    ip[8] = 64;
    ip[9] = 17;
    put_be32(ip + 12, config_.src_ip);
    put_be32(ip + 16, config_.dst_ip);
    put_be16(ip + 10, ip_checksum(ip));
    std::memcpy(ip + kIpHeader, udp.data() + off, chunk);
    write_record(ns, frame.data(), frame.size());
    if (!more) break;
  }
  ++datagrams_;
}

}  // namespace galibr::drivers
