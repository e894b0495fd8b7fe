// OusterPcapSource: real captures (multi-frame, windowed, partial FUSA, CRC) and a simulated
// recording written with the encoder + pcap writer, read back frame by frame.
#include "drivers/io/input_error.hpp"
#include "drivers/io/pcap_writer.hpp"
#include "drivers/ouster/lidar_packet_encoder.hpp"
#include "drivers/ouster/ouster_pcap_source.hpp"
#include "tests/test_support.hpp"

#include <cmath>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

using namespace galibr::drivers::ouster;
using galibr::drivers::InputError;
using galibr::drivers::PcapWriter;
using ::testing::HasSubstr;

namespace {
const char* kDir = "ouster_pcaps/pcaps";
std::filesystem::path data(const std::string& name) { return galibr::test::shared_data() / kDir / name; }
}  // namespace

TEST(OusterSource, ThreeFrameCaptureGivesThreeCompleteScans) {
  GALIBR_REQUIRE_SHARED(std::string(kDir) + "/OS-1-128_v2.3.0_1024x10_lb_n3.pcap");
  OusterPcapSource src(data("OS-1-128_v2.3.0_1024x10_lb_n3.pcap"), data("OS-1-128_v2.3.0_1024x10.json"));
  std::vector<galibr::LidarScan> scans;
  while (auto s = src.next_scan()) scans.push_back(std::move(*s));
  ASSERT_EQ(scans.size(), 3u);
  for (std::size_t i = 0; i < scans.size(); ++i) {
    EXPECT_EQ(scans[i].frame_id, 1795u + i);
    EXPECT_EQ(scans[i].missing_packets, 0u);
    EXPECT_EQ(scans[i].rings, 128);
    EXPECT_EQ(scans[i].columns, 1024);
    EXPECT_GT(scans[i].points.size(), 50000u);
    EXPECT_LE(scans[i].points.size(), 128u * 1024u);
    float max_t = 0;
    for (const auto& p : scans[i].points) {
      ASSERT_GE(p.time_s, 0.0f);
      ASSERT_LT(p.column, 1024);
      const float r = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
      ASSERT_GT(r, 0.0f);
      ASSERT_LT(r, 300.0f);
      max_t = std::max(max_t, p.time_s);
    }
    // 1024 columns at 10 Hz: the last column is ~99.9 ms after the first.
    EXPECT_NEAR(max_t, 0.0999, 0.002);
  }
  // Frames are 100 ms apart.
  EXPECT_NEAR((scans[1].stamp_ns - scans[0].stamp_ns) * 1e-9, 0.1, 0.002);
  const auto st = src.stats();
  EXPECT_EQ(st.lidar_packets, 192u);
  EXPECT_EQ(st.imu_packets, 30u);
  EXPECT_EQ(st.frames, 3u);
  EXPECT_EQ(st.lost_packets, 0u);
}

TEST(OusterSource, WindowedFramesCountOnlyWindowPackets) {
  GALIBR_REQUIRE_SHARED(std::string(kDir) + "/windowed_frame2.pcap");
  struct Case {
    const char* pcap;
    const char* json;
    std::uint32_t frame, columns, packets;
  };
  for (const Case c : {Case{"windowed_frame1.pcap", "windowed_frame1_0.json", 1553, 256, 17},
                       Case{"windowed_frame2.pcap", "windowed_frame2_0.json", 1314, 228, 15}}) {
    OusterPcapSource src(data(c.pcap), data(c.json));
    auto f = src.next_frame();
    ASSERT_TRUE(f.has_value()) << c.pcap;
    EXPECT_EQ(f->frame_id, c.frame) << c.pcap;
    EXPECT_EQ(f->columns_valid, c.columns) << c.pcap;
    EXPECT_EQ(f->packets_received, c.packets) << c.pcap;
    EXPECT_EQ(f->missing_packets(), 0u) << c.pcap;
    EXPECT_FALSE(src.next_frame().has_value());
    EXPECT_EQ(src.stats().imu_packets, 10u);
  }
}

TEST(OusterSource, PartialFusaFrameReportsLostPackets) {
  GALIBR_REQUIRE_SHARED(std::string(kDir) + "/OS-1-128_767798045_1024x10_20230712_120049.pcap");
  OusterPcapSource src(data("OS-1-128_767798045_1024x10_20230712_120049.pcap"),
                       data("OS-1-128_767798045_1024x10_20230712_120049.json"));
  auto scan = src.next_scan();
  ASSERT_TRUE(scan.has_value());
  EXPECT_EQ(scan->frame_id, 229u);
  EXPECT_EQ(scan->missing_packets, 64u - 8u);
  EXPECT_GT(scan->points.size(), 0u);
  for (const auto& p : scan->points) ASSERT_GE(p.time_s, 0.0f);
  EXPECT_EQ(src.stats().lost_packets, 56u);
  EXPECT_EQ(src.stats().imu_packets, 2u);
}

TEST(OusterSource, CrcVerifiesOnFirmware32) {
  GALIBR_REQUIRE_SHARED(std::string(kDir) + "/crc_test.pcap");
  OusterPcapSourceConfig cfg;
  cfg.assembler.check_crc = true;
  OusterPcapSource src(data("crc_test.pcap"), data("crc_test.json"), cfg);
  std::vector<std::uint32_t> ids;
  while (auto f = src.next_frame()) ids.push_back(f->frame_id);
  EXPECT_THAT(ids, ::testing::ElementsAre(254u, 255u));
  EXPECT_EQ(src.stats().lidar_packets, 34u);
}

TEST(OusterSource, FragmentedCaptureDecodes) {
  GALIBR_REQUIRE_SHARED(std::string(kDir) + "/duplicate_id.pcap");
  OusterPcapSource src(data("duplicate_id.pcap"), data("duplicate_id.json"));
  auto f = src.next_frame();
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->frame_id, 1778u);
  EXPECT_EQ(f->columns_valid, 16u);
  EXPECT_GE(src.stats().fragments_reassembled, 1u);
  EXPECT_GE(src.stats().fragments_discarded, 1u);
}

TEST(OusterSource, SimulatedRecordingRoundTrips) {
  SensorInfo info;
  info.prod_line = "OS-0-128";
  info.prod_sn = "122150000150";
  info.init_id = 77;
  info.columns_per_frame = 512;
  info.pixels_per_column = 32;
  info.column_window = {0, 511};
  info.udp_profile_lidar = LidarProfile::RNG19_RFL8_SIG16_NIR16;
  info.lidar_mode = "512x10";
  for (int u = 0; u < 32; ++u) {
    info.beam_altitude_angles.push_back(45.0 - u * 90.0 / 31);
    info.beam_azimuth_angles.push_back(0.0);
    info.pixel_shift_by_row.push_back(0);
  }
  const auto dir = galibr::test::temp_dir("ouster_sim");
  std::vector<LidarFrame> frames;
  {
    PcapWriter w(dir / "sim.pcap");
    for (int k = 0; k < 3; ++k) {
      LidarFrame f = make_frame(info);
      f.frame_id = 10 + k;
      for (int m = 0; m < 512; ++m) f.timestamp[m] = 5'000'000'000ULL + k * 100'000'000ULL + m * 195'312ULL;
      for (std::size_t i = 0; i < f.range.size(); ++i) f.range[i] = static_cast<std::uint32_t>((i * 37 + k) % 30000);
      const auto packets = encode_lidar_packets(info, f);
      for (std::size_t i = 0; i < packets.size(); ++i)
        w.write_udp(static_cast<std::int64_t>(f.timestamp[i * 16]), 7502, 7502, packets[i]);
      frames.push_back(std::move(f));
    }
    w.close();
  }
  {
    std::ofstream(dir / "sim.json") << to_json(info);
  }
  OusterPcapSource src(dir / "sim.pcap", dir / "sim.json");
  for (int k = 0; k < 3; ++k) {
    auto f = src.next_frame();
    ASSERT_TRUE(f.has_value()) << k;
    EXPECT_EQ(f->frame_id, frames[k].frame_id);
    EXPECT_EQ(f->range, frames[k].range);
    EXPECT_EQ(f->timestamp, frames[k].timestamp);
    EXPECT_EQ(f->missing_packets(), 0u);
  }
  EXPECT_FALSE(src.next_frame().has_value());
  EXPECT_EQ(src.stats().fragments_reassembled, 3u * 32u);  // 24832-byte packets over a 1500 MTU
}

TEST(OusterSource, ShortPacketInPcapNamesFileAndPacket) {
  GALIBR_REQUIRE_SHARED(std::string(kDir) + "/OS-2-128-U1_v2.3.0_1024x10.json");
  const auto dir = galibr::test::temp_dir("ouster_short");
  {
    PcapWriter w(dir / "short.pcap");
    std::vector<std::uint8_t> pkt(3328, 0);
    pkt[0] = 1;
    w.write_udp(1, 7502, 7502, pkt);
    w.close();
  }
  try {
    OusterPcapSource src(dir / "short.pcap", data("OS-2-128-U1_v2.3.0_1024x10.json"));
    while (src.next_frame()) {
    }
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("short.pcap packet 0: 3328 bytes, expected 24832 for RNG19_RFL8_SIG16_NIR16 128-channel"));
  }
}
