#pragma once
// Writes UDP datagrams as Ethernet/IPv4/UDP frames into a pcap file (nanosecond timestamps,
// link type Ethernet) that tshark/Wireshark and PcapReader read. Datagrams larger than the MTU
// are IPv4-fragmented as a real sensor's 1500-byte-MTU capture would be.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <span>
#include <string>

namespace galibr::drivers {

struct PcapWriterConfig {
  int mtu = 1500;                            // IP packet size limit; larger datagrams are fragmented
  std::uint32_t src_ip = 0xA9FE0A01;         // 169.254.10.1 (a link-local sensor address)
  std::uint32_t dst_ip = 0xA9FE0A02;         // 169.254.10.2
};

class PcapWriter {
 public:
  explicit PcapWriter(const std::filesystem::path& path, PcapWriterConfig config = {});
  ~PcapWriter();
  PcapWriter(const PcapWriter&) = delete;
  PcapWriter& operator=(const PcapWriter&) = delete;

  // Appends one datagram (all its fragments get capture time `capture_ns`). Payloads above
  // 65507 bytes do not fit a UDP/IPv4 datagram: std::invalid_argument.
  void write_udp(std::int64_t capture_ns, std::uint16_t src_port, std::uint16_t dst_port,
                 std::span<const std::uint8_t> payload);
  // Flushes and closes; throws InputError naming the file if writing failed.
  void close();

  std::uint64_t records() const { return records_; }
  std::uint64_t datagrams() const { return datagrams_; }

 private:
  void write_record(std::int64_t capture_ns, const std::uint8_t* frame, std::size_t size);

  std::string path_;
  PcapWriterConfig config_;
  std::ofstream out_;
  std::uint16_t ip_id_ = 1;
  std::uint64_t records_ = 0, datagrams_ = 0;
};

}  // namespace galibr::drivers
