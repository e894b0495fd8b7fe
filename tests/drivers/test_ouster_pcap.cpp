// pcap input (libpcap, IPv4 reassembly) and output (Ethernet/IPv4/UDP, fragmenting at the MTU).
#include "drivers/io/input_error.hpp"
#include "drivers/io/pcap_reader.hpp"
#include "drivers/io/pcap_writer.hpp"
#include "drivers/io/text_file.hpp"
#include "tests/test_support.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

using namespace galibr::drivers;
using ::testing::HasSubstr;

namespace {
const char* kDir = "ouster_pcaps/pcaps";

std::vector<std::uint8_t> pattern(std::size_t n, int seed) {
  std::vector<std::uint8_t> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<std::uint8_t>(i * 7 + seed);
  return v;
}

std::string read_error(const std::filesystem::path& p) {
  try {
    PcapReader r(p);
    while (r.next()) {
    }
  } catch (const InputError& e) {
    return e.what();
  }
  return "<no InputError>";
}

void write_bytes(const std::filesystem::path& p, const std::vector<std::uint8_t>& bytes) {
  std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()),
                                           static_cast<std::streamsize>(bytes.size()));
}
}  // namespace

TEST(OusterPcap, WriterOutputReadsBackWithFragmentation) {
  const auto path = galibr::test::temp_dir("pcap_rw") / "out.pcap";
  const std::vector<std::size_t> sizes = {100, 8448, 33024, 1472, 1473};
  {
    PcapWriter w(path);
    for (std::size_t i = 0; i < sizes.size(); ++i)
      w.write_udp(1'700'000'000'123'456'789LL + static_cast<std::int64_t>(i) * 1000, 7502, 7502 + i % 2,
                  pattern(sizes[i], static_cast<int>(i)));
    w.close();
    // 1472 B payload + 8 B UDP + 20 B IP = 1500: one frame; 1473 B needs two.
    EXPECT_EQ(w.records(), 1u + 6u + 23u + 1u + 2u);
  }
  PcapReader r(path);
  for (std::size_t i = 0; i < sizes.size(); ++i) {
    auto d = r.next();
    ASSERT_TRUE(d.has_value()) << i;
    EXPECT_EQ(d->payload, pattern(sizes[i], static_cast<int>(i))) << i;
    EXPECT_EQ(d->capture_ns, 1'700'000'000'123'456'789LL + static_cast<std::int64_t>(i) * 1000);
    EXPECT_EQ(d->dst_port, 7502 + i % 2);
    EXPECT_EQ(d->src_port, 7502);
  }
  EXPECT_FALSE(r.next().has_value());
  EXPECT_EQ(r.stats().reassembled, 3u);
  EXPECT_EQ(r.stats().fragments, 6u + 23u + 2u);
  EXPECT_EQ(r.stats().discarded_fragments, 0u);
}

TEST(OusterPcap, TsharkReadsWrittenFile) {
  if (std::system("command -v tshark > /dev/null 2>&1") != 0) GTEST_SKIP() << "tshark not installed";
  const auto dir = galibr::test::temp_dir("pcap_tshark");
  const auto path = dir / "out.pcap";
  {
    PcapWriter w(path);
    for (int i = 0; i < 7; ++i) w.write_udp(1'000'000'000LL * (i + 1), 7502, 7502, pattern(i % 2 ? 24832 : 300, i));
    w.close();
  }
  const auto out = dir / "tshark.txt";
  const std::string cmd = "tshark -r '" + path.string() + "' -Y udp -T fields -e udp.length > '" + out.string() + "' 2> /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << read_text_file(out);
  const std::string text = read_text_file(out);
  int lines = 0, big = 0;
  for (std::size_t pos = 0; (pos = text.find('\n', pos)) != std::string::npos; ++pos) ++lines;
  for (std::size_t pos = 0; (pos = text.find("24840", pos)) != std::string::npos; ++pos) ++big;
  EXPECT_EQ(lines, 7) << text;  // reassembled by tshark: one UDP line per datagram
  EXPECT_EQ(big, 3) << text;    // UDP length = payload + 8
}

TEST(OusterPcap, StaleFirstFragmentIsDiscarded) {
  // duplicate_id.pcap begins with a stale offset-0 fragment reusing the real datagram's IP id.
  GALIBR_REQUIRE_SHARED(std::string(kDir) + "/duplicate_id.pcap");
  PcapReader r(galibr::test::shared_data() / kDir / "duplicate_id.pcap");
  std::vector<UdpDatagram> all;
  while (auto d = r.next()) all.push_back(std::move(*d));
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].payload.size(), 8448u);
  EXPECT_EQ(all[0].payload[2] | all[0].payload[3] << 8, 1778);  // frame id of the real packet
  EXPECT_EQ(r.stats().reassembled, 1u);
  EXPECT_GE(r.stats().discarded_fragments, 1u);
}

TEST(OusterPcap, FragmentedTwoSensorCapturesDecode) {
  for (const char* name : {"same_ports_legacy.pcap", "same_ports.pcap", "same_ports_nonlegacy.pcap"}) {
    GALIBR_REQUIRE_SHARED(std::string(kDir) + "/" + name);
    PcapReader r(galibr::test::shared_data() / kDir / name);
    std::vector<std::size_t> sizes;
    while (auto d = r.next()) sizes.push_back(d->payload.size());
    EXPECT_GT(r.stats().reassembled, 0u) << name;
    EXPECT_EQ(r.stats().discarded_fragments, 0u) << name;
    if (std::string(name) == "same_ports_legacy.pcap") EXPECT_THAT(sizes, ::testing::UnorderedElementsAre(24896u, 12608u));
    else EXPECT_THAT(sizes, ::testing::Contains(16640u)) << name;
  }
}

TEST(OusterPcap, TruncatedFileNamesFileAndRecord) {
  GALIBR_REQUIRE_SHARED(std::string(kDir) + "/OS-0-128-U1_v2.3.0_1024x10.pcap");
  auto bytes = read_binary_file(galibr::test::shared_data() / kDir / "OS-0-128-U1_v2.3.0_1024x10.pcap");
  bytes.resize(bytes.size() - 1000);
  const auto path = galibr::test::temp_dir("pcap_trunc") / "cut.pcap";
  write_bytes(path, bytes);
  const std::string msg = read_error(path);
  EXPECT_THAT(msg, HasSubstr("cut.pcap record"));
  EXPECT_THAT(msg, HasSubstr("truncated"));
}

TEST(OusterPcap, CorruptHeaderIsRejected) {
  const auto dir = galibr::test::temp_dir("pcap_corrupt");
  write_bytes(dir / "garbage.pcap", pattern(200, 3));
  EXPECT_THAT(read_error(dir / "garbage.pcap"), HasSubstr("garbage.pcap: not a readable pcap file"));
  write_bytes(dir / "short.pcap", {0xd4, 0xc3, 0xb2, 0xa1, 2, 0});
  EXPECT_THAT(read_error(dir / "short.pcap"), HasSubstr("short.pcap: not a readable pcap file"));
  EXPECT_THAT(read_error(dir / "absent.pcap"), HasSubstr("absent.pcap: no such file"));
}

TEST(OusterPcap, SnapLengthCutDatagramIsAnError) {
  // A record whose captured length is shorter than its IPv4 total length: refused, not truncated.
  const auto dir = galibr::test::temp_dir("pcap_snap");
  {
    PcapWriter w(dir / "full.pcap");
    w.write_udp(1000, 1, 2, pattern(400, 1));
    w.close();
  }
  auto bytes = read_binary_file(dir / "full.pcap");
  // Shrink the record's caplen (bytes 24+8..24+11) and drop the tail of the frame.
  const std::uint32_t caplen = 14 + 20 + 8 + 100;
  for (int i = 0; i < 4; ++i) bytes[24 + 8 + i] = static_cast<std::uint8_t>(caplen >> (8 * i));
  bytes.resize(24 + 16 + caplen);
  write_bytes(dir / "snap.pcap", bytes);
  const std::string msg = read_error(dir / "snap.pcap");
  EXPECT_THAT(msg, HasSubstr("snap.pcap record 1"));
  EXPECT_THAT(msg, HasSubstr("cut short by the capture"));
}

TEST(OusterPcap, EmptyCaptureYieldsNothing) {
  GALIBR_REQUIRE_SHARED(std::string(kDir) + "/empty_pcap.pcap");
  PcapReader r(galibr::test::shared_data() / kDir / "empty_pcap.pcap");
  EXPECT_FALSE(r.next().has_value());
  EXPECT_EQ(r.stats().records, 0u);
}
