// Conformance with the ouster-sdk test-capture digests (../shared/reference/ouster_digest.md):
// for every capture with a *_digest.json, every stored packet_hash and scans entry is reproduced.
#include "drivers/io/pcap_reader.hpp"
#include "drivers/io/text_file.hpp"
#include "drivers/ouster/md5.hpp"
#include "drivers/ouster/ouster_pcap_source.hpp"
#include "drivers/ouster/packet_format.hpp"
#include "tests/test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <map>

using namespace galibr::drivers::ouster;
using galibr::drivers::PcapReader;

namespace {

const char* kDir = "ouster_pcaps/pcaps";

template <typename T>
void hash_values(Md5& m, const std::vector<T>& v) {
  m.update(v.data(), v.size() * sizeof(T));
}

// packet_hash: one MD5 per key, fed per lidar packet with the 16 column-header values and the
// H x 16 (channel-major) block of each pixel field, in the field's fixed dtype.
std::map<std::string, std::string> packet_hashes(const std::filesystem::path& pcap, const SensorInfo& info) {
  const PacketFormat fmt(info);
  const int h = fmt.pixels_per_column(), c = fmt.columns_per_packet();
  std::map<std::string, Md5> md5;
  PcapReader reader(pcap);
  while (auto d = reader.next()) {
    if (d->dst_port != info.udp_port_lidar || d->payload.size() != fmt.packet_bytes()) continue;
    const std::uint8_t* p = d->payload.data();
    std::vector<std::uint64_t> ts(c);
    std::vector<std::uint32_t> enc(c), status(c);
    std::vector<std::uint16_t> mid(c), fid(c);
    for (int k = 0; k < c; ++k) {
      const std::uint8_t* col = fmt.column(p, k);
      ts[k] = fmt.col_timestamp(col);
      enc[k] = fmt.col_encoder_count(col);
      status[k] = fmt.col_status(col);
      mid[k] = fmt.col_measurement_id(col);
      fid[k] = fmt.col_frame_id(col);
    }
    hash_values(md5["TIMESTAMP"], ts);
    hash_values(md5["ENCODER_COUNT"], enc);
    hash_values(md5["STATUS"], status);
    hash_values(md5["MEASUREMENT_ID"], mid);
    hash_values(md5["FRAME_ID"], fid);
    for (const FieldLayout& f : fmt.fields()) {
      std::vector<std::uint32_t> v32;
      std::vector<std::uint16_t> v16;
      std::vector<std::uint8_t> v8;
      const bool is32 = f.field == ChanField::RANGE || f.field == ChanField::RANGE2;
      const bool is16 = f.field == ChanField::SIGNAL || f.field == ChanField::SIGNAL2 || f.field == ChanField::NEAR_IR;
      for (int row = 0; row < h; ++row)
        for (int k = 0; k < c; ++k) {
          const std::uint32_t v = PacketFormat::field_value(fmt.pixel(fmt.column(p, k), row), f);
          if (is32) v32.push_back(v);
          else if (is16) v16.push_back(static_cast<std::uint16_t>(v));
          else v8.push_back(static_cast<std::uint8_t>(v));
        }
      Md5& m = md5[to_string(f.field)];
      if (is32) hash_values(m, v32);
      else if (is16) hash_values(m, v16);
      else hash_values(m, v8);
    }
    for (int w = 0; w < fmt.pixel_bytes() / 4; ++w) {
      std::vector<std::uint32_t> raw;
      for (int row = 0; row < h; ++row)
        for (int k = 0; k < c; ++k) raw.push_back(PacketFormat::load<std::uint32_t>(fmt.pixel(fmt.column(p, k), row) + 4 * w));
      hash_values(md5["RAW32_WORD" + std::to_string(w + 1)], raw);
    }
  }
  std::map<std::string, std::string> out;
  for (auto& [k, m] : md5) out[k] = m.hex_digest();
  return out;
}

// scans[i]: the assembled staggered H x W frame, one MD5 per field, headers widened as stored.
std::map<std::string, std::string> frame_hashes(const LidarFrame& f) {
  std::map<std::string, std::string> out;
  auto put = [&](const std::string& key, const auto& v) {
    if (!v.empty()) out[key] = md5_hex(v.data(), v.size() * sizeof(v[0]));
  };
  out["FRAME_ID"] = std::to_string(f.frame_id);
  put("TIMESTAMP", f.timestamp);
  put("MEASUREMENT_ID", f.measurement_id);
  put("STATUS", std::vector<std::uint64_t>(f.status.begin(), f.status.end()));
  put("ENCODER_COUNT", std::vector<std::uint64_t>(f.encoder_count.begin(), f.encoder_count.end()));
  put("RANGE", f.range);
  put("RANGE2", f.range2);
  put("SIGNAL", f.signal);
  put("SIGNAL2", f.signal2);
  put("NEAR_IR", f.near_ir);
  put("REFLECTIVITY", f.reflectivity);
  put("REFLECTIVITY2", f.reflectivity2);
  put("FLAGS", f.flags);
  put("FLAGS2", f.flags2);
  put("WINDOW", f.window);
  return out;
}

class OusterDigest : public ::testing::TestWithParam<std::string> {};

}  // namespace

TEST_P(OusterDigest, ReproducesEveryStoredDigest) {
  const std::string name = GetParam();
  GALIBR_REQUIRE_SHARED(std::string(kDir) + "/" + name + "_digest.json");
  const auto dir = galibr::test::shared_data() / kDir;
  const SensorInfo info = read_sensor_info(dir / (name + ".json"));
  const auto digest = nlohmann::json::parse(galibr::drivers::read_text_file(dir / (name + "_digest.json")));
  int compared = 0;

  const auto packets = packet_hashes(dir / (name + ".pcap"), info);
  for (const auto& [key, value] : digest.at("packet_hash").items()) {
    ASSERT_TRUE(packets.count(key)) << name << ": packet_hash key " << key << " not produced";
    EXPECT_EQ(packets.at(key), value.get<std::string>()) << name << " packet_hash " << key;
    ++compared;
  }

  const auto& scans = digest.contains("scans") ? digest.at("scans") : digest.at("frames");
  OusterPcapSource source(dir / (name + ".pcap"), info);
  std::size_t i = 0;
  while (auto frame = source.next_frame()) {
    ASSERT_LT(i, scans.size()) << name << ": more frames than the digest";
    const auto mine = frame_hashes(*frame);
    for (const auto& [key, value] : scans[i].items()) {
      ASSERT_TRUE(mine.count(key)) << name << ": scan key " << key << " not produced";
      EXPECT_EQ(mine.at(key), value.get<std::string>()) << name << " scans[" << i << "] " << key;
      ++compared;
    }
    ++i;
  }
  EXPECT_EQ(i, scans.size()) << name << ": frame count";
  EXPECT_GE(compared, 15);  // the files store 18-27 keys
  EXPECT_EQ(source.stats().lost_packets, 0u);
  EXPECT_EQ(source.stats().lidar_packets, 64u);
}

INSTANTIATE_TEST_SUITE_P(Captures, OusterDigest,
                         ::testing::Values("OS-0-128-U1_v2.3.0_1024x10", "OS-0-32-U1_v2.2.0_1024x10",
                                           "OS-1-32-G_v2.1.1_1024x10", "OS-2-128-U1_v2.3.0_1024x10",
                                           "OS-2-32-U0_v2.0.0_1024x10"),
                         [](const auto& p) {
                           std::string s = p.param;
                           for (char& ch : s)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return s;
                         });

TEST(OusterDigestWorkedExample, FirstPacketOfLowDataRateCapture) {
  // ouster_digest.md §7.1: header fields and the first RANGE values of column 0.
  GALIBR_REQUIRE_SHARED(std::string(kDir) + "/OS-0-128-U1_v2.3.0_1024x10.pcap");
  const auto dir = galibr::test::shared_data() / kDir;
  const SensorInfo info = read_sensor_info(dir / "OS-0-128-U1_v2.3.0_1024x10.json");
  const PacketFormat fmt(info);
  PcapReader reader(dir / "OS-0-128-U1_v2.3.0_1024x10.pcap");
  std::optional<galibr::drivers::UdpDatagram> d;
  while ((d = reader.next()) && d->dst_port != 7502) {
  }
  ASSERT_TRUE(d.has_value());
  const std::uint8_t* p = d->payload.data();
  EXPECT_EQ(fmt.frame_id(p), 1491u);
  EXPECT_EQ(fmt.init_id(p), 5431292u);
  EXPECT_EQ(fmt.prod_sn(p), 122150000150ULL);
  EXPECT_EQ(fmt.col_timestamp(fmt.column(p, 0)), 1462559461690ULL);
  const FieldLayout* range = fmt.field(ChanField::RANGE);
  const FieldLayout* nir = fmt.field(ChanField::NEAR_IR);
  const std::uint32_t want_range[4] = {0, 0, 9056, 8264}, want_nir[4] = {240, 272, 912, 800};
  for (int row = 0; row < 4; ++row) {
    EXPECT_EQ(PacketFormat::field_value(fmt.pixel(fmt.column(p, 0), row), *range), want_range[row]);
    EXPECT_EQ(PacketFormat::field_value(fmt.pixel(fmt.column(p, 0), row), *nir), want_nir[row]);
  }
}
