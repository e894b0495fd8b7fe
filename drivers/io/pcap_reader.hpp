#pragma once
// Reads UDP datagrams out of a pcap file (libpcap): Ethernet (optionally 802.1Q tagged), Linux
// cooked (SLL/SLL2), BSD loopback and raw-IP link types; IPv4 only. Fragmented IPv4 datagrams are
// reassembled by (src, dst, id, protocol); a second first-fragment for a key restarts that
// datagram (the stale one is discarded), and incomplete datagrams older than
// `fragment_timeout_ns` of capture time are expired and counted as discarded.
// Truncated or corrupt files, and datagrams cut short by the capture's snap length, throw
// InputError naming the file and the record number.
#include "drivers/io/input_error.hpp"

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

namespace galibr::drivers {

struct UdpDatagram {
  std::int64_t capture_ns = 0;  // capture timestamp of the (last) frame
  std::uint32_t src_ip = 0, dst_ip = 0;  // host order
  std::uint16_t src_port = 0, dst_port = 0;
  std::uint64_t record = 0;  // 1-based pcap record number of the (last) frame
  std::vector<std::uint8_t> payload;
};

struct PcapReaderConfig {
  std::int64_t fragment_timeout_ns = 1'000'000'000;  // expire incomplete datagrams after this
};

struct PcapReaderStats {
  std::uint64_t records = 0;           // pcap records read
  std::uint64_t udp_datagrams = 0;     // datagrams returned
  std::uint64_t non_udp = 0;           // records skipped: not IPv4/UDP
  std::uint64_t fragments = 0;         // IPv4 fragments seen
  std::uint64_t reassembled = 0;       // datagrams rebuilt from fragments
  std::uint64_t discarded_fragments = 0;  // fragments of stale/expired/inconsistent datagrams
};

class PcapReader {
 public:
  explicit PcapReader(const std::filesystem::path& path, PcapReaderConfig config = {});
  ~PcapReader();
  PcapReader(const PcapReader&) = delete;
  PcapReader& operator=(const PcapReader&) = delete;

  // Next UDP datagram in capture order, or nullopt at the end of the file.
  std::optional<UdpDatagram> next();
  const PcapReaderStats& stats() const { return stats_; }
  const std::string& path() const { return path_; }
  int linktype() const { return linktype_; }

 private:
  struct Fragments {
    std::int64_t first_ns = 0;
    std::map<std::size_t, std::vector<std::uint8_t>> pieces;  // offset -> bytes of the IP payload
    std::size_t total = 0;  // known once the last fragment (MF = 0) arrived
    bool have_last = false;
  };
  using Key = std::tuple<std::uint32_t, std::uint32_t, std::uint16_t, std::uint8_t>;
  std::optional<UdpDatagram> handle_record(const std::uint8_t* data, std::size_t caplen, std::size_t len,
                                           std::int64_t ts_ns);
  std::optional<UdpDatagram> udp_from_ip_payload(const std::uint8_t* ip_payload, std::size_t size,
                                                 std::uint32_t src, std::uint32_t dst, std::int64_t ts_ns);
  void expire(std::int64_t now_ns);
  std::string where() const;

  std::string path_;
  PcapReaderConfig config_;
  void* pcap_ = nullptr;  // pcap_t
  int linktype_ = 0;
  std::map<Key, Fragments> partial_;
  PcapReaderStats stats_;
};

std::string format_ipv4(std::uint32_t ip);

}  // namespace galibr::drivers
