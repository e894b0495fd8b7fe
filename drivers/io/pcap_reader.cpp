#include "drivers/io/pcap_reader.hpp"

#include <pcap/pcap.h>

#include <cstring>

namespace galibr::drivers {

namespace {

constexpr int kLinkNull = 0, kLinkEthernet = 1, kLinkRaw12 = 12, kLinkRaw14 = 14, kLinkRaw = 101,
              kLinkLoop = 108, kLinkSll = 113, kLinkIpv4 = 228, kLinkSll2 = 276;

std::uint16_t be16(const std::uint8_t* p) { return static_cast<std::uint16_t>(p[0] << 8 | p[1]); }
std::uint32_t be32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) << 24 | static_cast<std::uint32_t>(p[1]) << 16 |
         static_cast<std::uint32_t>(p[2]) << 8 | p[3];
}

pcap_t* as_pcap(void* p) { return static_cast<pcap_t*>(p); }

}  // namespace

std::string format_ipv4(std::uint32_t ip) {
  return std::to_string(ip >> 24) + "." + std::to_string(ip >> 16 & 0xFF) + "." + std::to_string(ip >> 8 & 0xFF) +
         "." + std::to_string(ip & 0xFF);
}

PcapReader::PcapReader(const std::filesystem::path& path, PcapReaderConfig config)
    : path_(path.string()), config_(config) {
  if (!std::filesystem::exists(path)) throw InputError(path_, "no such file");
  char err[PCAP_ERRBUF_SIZE] = {0};
  pcap_t* p = pcap_open_offline_with_tstamp_precision(path_.c_str(), PCAP_TSTAMP_PRECISION_NANO, err);
  if (!p) throw InputError(path_, std::string("not a readable pcap file (") + err + ")");
  pcap_ = p;
  linktype_ = pcap_datalink(p);
  switch (linktype_) {
    case kLinkNull: case kLinkEthernet: case kLinkRaw12: case kLinkRaw14: case kLinkRaw:
    case kLinkLoop: case kLinkSll: case kLinkIpv4: case kLinkSll2: break;
    default:
      pcap_close(p);
      pcap_ = nullptr;
      throw InputError(path_, "unsupported pcap link type " + std::to_string(linktype_) +
                                  " (expected Ethernet, Linux cooked, loopback or raw IP)");
  }
}

PcapReader::~PcapReader() {
  if (pcap_) pcap_close(as_pcap(pcap_));
}

std::string PcapReader::where() const { return path_ + " record " + std::to_string(stats_.records); }

std::optional<UdpDatagram> PcapReader::next() {
  for (;;) {
    pcap_pkthdr* hdr = nullptr;
    const u_char* data = nullptr;
    const int rc = pcap_next_ex(as_pcap(pcap_), &hdr, &data);
    if (rc == PCAP_ERROR_BREAK) {  // end of file: datagrams still incomplete are lost
      for (const auto& [key, f] : partial_) stats_.discarded_fragments += f.pieces.size();
      partial_.clear();
      return std::nullopt;
    }
    ++stats_.records;
    if (rc == PCAP_ERROR)
      throw InputError(where(), std::string("corrupt or truncated pcap (") + pcap_geterr(as_pcap(pcap_)) + ")");
    if (rc != 1) throw InputError(where(), "unexpected pcap_next_ex result " + std::to_string(rc));
    const std::int64_t ts = static_cast<std::int64_t>(hdr->ts.tv_sec) * 1'000'000'000 + hdr->ts.tv_usec;
    expire(ts);
    if (auto d = handle_record(data, hdr->caplen, hdr->len, ts)) {
      d->record = stats_.records;
      ++stats_.udp_datagrams;
      return d;
    }
  }
}

std::optional<UdpDatagram> PcapReader::handle_record(const std::uint8_t* data, std::size_t caplen, std::size_t len,
                                                     std::int64_t ts) {
  // Link layer -> IPv4 packet.
  std::size_t off = 0;
  bool ipv4 = false;
  switch (linktype_) {
    case kLinkEthernet: {
      if (caplen < 14) break;
      std::uint16_t type = be16(data + 12);
      off = 14;
      while ((type == 0x8100 || type == 0x88A8) && caplen >= off + 4) {  // VLAN tags
        type = be16(data + off + 2);
        off += 4;
      }
      ipv4 = type == 0x0800;
      break;
    }
    case kLinkSll:
      if (caplen >= 16) ipv4 = be16(data + 14) == 0x0800, off = 16;
      break;
    case kLinkSll2:
      if (caplen >= 20) ipv4 = be16(data) == 0x0800, off = 20;
      break;
    case kLinkNull: {
      if (caplen < 4) break;
      std::uint32_t fam;
      std::memcpy(&fam, data, 4);
      ipv4 = fam == 2 || fam == 0x02000000u;
      off = 4;
      break;
    }
    case kLinkLoop:
      if (caplen >= 4) ipv4 = be32(data) == 2, off = 4;
      break;
    default:  // raw IP
      ipv4 = caplen >= 1 && (data[0] >> 4) == 4;
      off = 0;
  }
  if (!ipv4 || caplen < off + 20 || (data[off] >> 4) != 4) {
    ++stats_.non_udp;
    return std::nullopt;
  }
  const std::uint8_t* ip = data + off;
  const std::size_t ihl = static_cast<std::size_t>(ip[0] & 0x0F) * 4;
  const std::size_t total = be16(ip + 2);
  if (ihl < 20 || total < ihl) throw InputError(where(), "corrupt IPv4 header (IHL " + std::to_string(ihl) +
                                                             ", total length " + std::to_string(total) + ")");
  const std::uint8_t proto = ip[9];
  if (proto != 17) {
    ++stats_.non_udp;
    return std::nullopt;
  }
  if (caplen < off + total) {
    throw InputError(where(), "IPv4/UDP packet cut short by the capture: " + std::to_string(caplen - off) + " of " +
                                  std::to_string(total) + " bytes captured (frame length " + std::to_string(len) +
                                  "; record with a larger snap length)");
  }
  const std::uint32_t src = be32(ip + 12), dst = be32(ip + 16);
  const std::uint16_t flags_frag = be16(ip + 6);
  const bool more = (flags_frag & 0x2000) != 0;
  const std::size_t frag_off = static_cast<std::size_t>(flags_frag & 0x1FFF) * 8;
  const std::uint8_t* payload = ip + ihl;
  const std::size_t payload_size = total - ihl;
  if (!more && frag_off == 0) return udp_from_ip_payload(payload, payload_size, src, dst, ts);

  // A fragment.
  ++stats_.fragments;
  const Key key{src, dst, be16(ip + 4), proto};
  auto it = partial_.find(key);
  if (it != partial_.end() && frag_off == 0 && it->second.pieces.count(0)) {
    // A second first fragment: the earlier datagram was stale (lost fragments); restart.
    stats_.discarded_fragments += it->second.pieces.size();
    partial_.erase(it);
    it = partial_.end();
  }
  if (it == partial_.end()) {
    it = partial_.emplace(key, Fragments{}).first;
    it->second.first_ns = ts;
  }
  Fragments& f = it->second;
  if (f.pieces.count(frag_off)) {  // duplicate fragment: keep the first copy
    ++stats_.discarded_fragments;
    return std::nullopt;
  }
  f.pieces.emplace(frag_off, std::vector<std::uint8_t>(payload, payload + payload_size));
  if (!more) {
    f.have_last = true;
    f.total = frag_off + payload_size;
  }
  if (!f.have_last) return std::nullopt;
  std::size_t covered = 0;
  for (const auto& [o, bytes] : f.pieces) {
    if (o != covered) {
      if (o < covered) {  // overlapping fragments: inconsistent, drop the datagram
        stats_.discarded_fragments += f.pieces.size();
        partial_.erase(it);
      }
      return std::nullopt;  // a hole: wait for more
    }
    covered += bytes.size();
  }
  if (covered != f.total) return std::nullopt;
  std::vector<std::uint8_t> whole;
  whole.reserve(f.total);
  for (const auto& [o, bytes] : f.pieces) whole.insert(whole.end(), bytes.begin(), bytes.end());
  partial_.erase(it);
  ++stats_.reassembled;
  return udp_from_ip_payload(whole.data(), whole.size(), src, dst, ts);
}

std::optional<UdpDatagram> PcapReader::udp_from_ip_payload(const std::uint8_t* p, std::size_t size,
                                                           std::uint32_t src, std::uint32_t dst, std::int64_t ts) {
  if (size < 8) throw InputError(where(), "UDP datagram of " + std::to_string(size) + " bytes, shorter than its header");
  const std::size_t udp_len = be16(p + 4);
  if (udp_len < 8 || udp_len > size)
    throw InputError(where(), "UDP length field " + std::to_string(udp_len) + " inconsistent with the " +
                                  std::to_string(size) + " bytes of the IP payload");
  UdpDatagram d;
  d.capture_ns = ts;
  d.src_ip = src;
  d.dst_ip = dst;
  d.src_port = be16(p);
  d.dst_port = be16(p + 2);
  d.payload.assign(p + 8, p + udp_len);
  return d;
}

void PcapReader::expire(std::int64_t now_ns) {
  for (auto it = partial_.begin(); it != partial_.end();) {
    if (now_ns - it->second.first_ns > config_.fragment_timeout_ns) {
      stats_.discarded_fragments += it->second.pieces.size();
      it = partial_.erase(it);
    } else {
      ++it;
    }
  }
}

}  // namespace galibr::drivers
