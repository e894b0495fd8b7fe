// Packet layouts, validation messages, CRC, encoder <-> decoder round trip, XYZ test vectors.
#include "drivers/io/input_error.hpp"
#include "drivers/ouster/crc64.hpp"
#include "drivers/ouster/destagger.hpp"
#include "drivers/ouster/lidar_packet_encoder.hpp"
#include "drivers/ouster/packet_format.hpp"
#include "drivers/ouster/scan_assembler.hpp"
#include "drivers/ouster/scan_conversion.hpp"
#include "drivers/ouster/xyz_lut.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>

using namespace galibr::drivers::ouster;
using galibr::drivers::InputError;
using ::testing::HasSubstr;

namespace {

SensorInfo synthetic_info(LidarProfile profile, int rows, int columns = 512) {
  SensorInfo s;
  s.prod_line = "OS-0-" + std::to_string(rows);
  s.prod_sn = "122150000150";
  s.init_id = 5431292;
  s.columns_per_frame = columns;
  s.columns_per_packet = 16;
  s.pixels_per_column = rows;
  s.column_window = {0, columns - 1};
  s.udp_profile_lidar = profile;
  s.header_type = profile == LidarProfile::FUSA_RNG15_RFL8_NIR8_DUAL ? HeaderType::FUSA : HeaderType::STANDARD;
  s.lidar_mode = std::to_string(columns) + "x10";
  for (int u = 0; u < rows; ++u) {
    s.beam_altitude_angles.push_back(45.0 - 90.0 * u / std::max(1, rows - 1));
    s.beam_azimuth_angles.push_back((u % 4 - 1.5) * 2.0);
    s.pixel_shift_by_row.push_back((u % 4) * 8 - 12);
  }
  s.lidar_origin_to_beam_origin_mm = 27.67;
  s.beam_to_lidar_transform[3] = 27.67;
  s.lidar_to_sensor_transform = {-1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1, 36.18, 0, 0, 0, 1};
  return s;
}

// Fills every field the profile carries with random values representable on the wire.
LidarFrame random_frame(const SensorInfo& info, std::uint32_t seed) {
  LidarFrame f = make_frame(info);
  f.frame_id = 1234;
  const PacketFormat fmt(info);
  std::mt19937 rng(seed);
  for (int m = 0; m < f.columns; ++m) f.timestamp[m] = 1'000'000'000ULL + 48'828ULL * m;
  auto fill = [&](auto& v, ChanField field) {
    const FieldLayout* l = fmt.field(field);
    if (!l) return;
    for (auto& x : v) x = static_cast<std::remove_reference_t<decltype(x)>>((rng() & l->mask) << l->upshift);
  };
  fill(f.range, ChanField::RANGE);
  fill(f.range2, ChanField::RANGE2);
  fill(f.signal, ChanField::SIGNAL);
  fill(f.signal2, ChanField::SIGNAL2);
  fill(f.near_ir, ChanField::NEAR_IR);
  fill(f.reflectivity, ChanField::REFLECTIVITY);
  fill(f.reflectivity2, ChanField::REFLECTIVITY2);
  fill(f.flags, ChanField::FLAGS);
  fill(f.flags2, ChanField::FLAGS2);
  fill(f.window, ChanField::WINDOW);
  return f;
}

LidarFrame decode_all(const SensorInfo& info, const std::vector<std::vector<std::uint8_t>>& packets) {
  ScanAssembler a(info);
  for (std::size_t i = 0; i < packets.size(); ++i) a.add_packet(packets[i], "synthetic", i);
  a.flush();
  auto f = a.take_frame();
  EXPECT_TRUE(f.has_value());
  EXPECT_FALSE(a.take_frame().has_value());
  return f ? std::move(*f) : LidarFrame{};
}

const LidarProfile kProfiles[] = {LidarProfile::LEGACY, LidarProfile::RNG19_RFL8_SIG16_NIR16,
                                  LidarProfile::RNG15_RFL8_NIR8, LidarProfile::RNG19_RFL8_SIG16_NIR16_DUAL,
                                  LidarProfile::RNG15_RFL8_NIR8_DUAL, LidarProfile::FUSA_RNG15_RFL8_NIR8_DUAL};

}  // namespace

TEST(OusterPacketFormat, SizesMatchTheReferenceTables) {
  auto size = [](LidarProfile p, int h) { return PacketFormat(p, HeaderType::STANDARD, h, 16).packet_bytes(); };
  EXPECT_EQ(size(LidarProfile::LEGACY, 128), 24896u);
  EXPECT_EQ(size(LidarProfile::LEGACY, 64), 12608u);
  EXPECT_EQ(size(LidarProfile::LEGACY, 32), 6464u);
  EXPECT_EQ(size(LidarProfile::RNG19_RFL8_SIG16_NIR16, 128), 24832u);
  EXPECT_EQ(size(LidarProfile::RNG19_RFL8_SIG16_NIR16_DUAL, 128), 33024u);
  EXPECT_EQ(size(LidarProfile::RNG19_RFL8_SIG16_NIR16_DUAL, 32), 8448u);
  EXPECT_EQ(size(LidarProfile::RNG15_RFL8_NIR8, 128), 8448u);
  EXPECT_EQ(size(LidarProfile::FUSA_RNG15_RFL8_NIR8_DUAL, 128), 16640u);
  EXPECT_EQ(size(LidarProfile::RNG15_RFL8_NIR8, 16), 32u + 16u * (12u + 16u * 4u) + 32u);
}

TEST(OusterPacketFormat, ShortPacketMessageNamesPacketAndExpectation) {
  const PacketFormat fmt(LidarProfile::RNG19_RFL8_SIG16_NIR16, HeaderType::STANDARD, 128, 16);
  std::vector<std::uint8_t> pkt(3328, 0);
  pkt[0] = 1;
  try {
    fmt.validate(pkt, "capture.pcap", 7);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "capture.pcap packet 7: 3328 bytes, expected 24832 for RNG19_RFL8_SIG16_NIR16 128-channel");
  }
}

TEST(OusterPacketFormat, WrongPacketTypeIsRejected) {
  const PacketFormat fmt(LidarProfile::RNG15_RFL8_NIR8, HeaderType::STANDARD, 128, 16);
  std::vector<std::uint8_t> pkt(fmt.packet_bytes(), 0);
  pkt[0] = 2;  // IMU
  try {
    fmt.validate(pkt, "x", 0);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("packet_type 2, expected 1"));
  }
}

TEST(OusterPacketFormat, Crc64XzCheckValue) {
  const std::string s = "123456789";
  EXPECT_EQ(crc64_xz(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()), 0x995DC9BBDF1939FAULL);
}

TEST(OusterPacketFormat, LowDataRateRangeUpshift) {
  // ouster_packets.md §10: 1000 mm encodes as 125 in a RNG15 pixel.
  const SensorInfo info = synthetic_info(LidarProfile::RNG15_RFL8_NIR8, 16, 64);
  LidarFrame f = make_frame(info);
  f.range[0] = 1000;
  const auto packets = encode_lidar_packets(info, f);
  const PacketFormat fmt(info);
  const std::uint8_t* px = fmt.pixel(fmt.column(packets[0].data(), 0), 0);
  EXPECT_EQ(px[0] | (px[1] & 0x7F) << 8, 125);
  f.range[0] = 1001;  // not a multiple of 8 mm
  EXPECT_THROW(encode_lidar_packets(info, f), std::invalid_argument);
  EncodeConfig q;
  q.quantize = true;
  const LidarFrame back = decode_all(info, encode_lidar_packets(info, f, q));
  EXPECT_EQ(back.range[0], 1000u);
}

class OusterRoundTrip : public ::testing::TestWithParam<std::tuple<LidarProfile, int>> {};

TEST_P(OusterRoundTrip, EncodeThenDecodeGivesBackEveryField) {
  const auto [profile, rows] = GetParam();
  const SensorInfo info = synthetic_info(profile, rows);
  const LidarFrame in = random_frame(info, static_cast<std::uint32_t>(rows) * 7 + static_cast<int>(profile));
  const auto packets = encode_lidar_packets(info, in);
  ASSERT_EQ(packets.size(), 512u / 16u);
  const PacketFormat fmt(info);
  for (const auto& p : packets) ASSERT_EQ(p.size(), fmt.packet_bytes());
  if (fmt.has_crc()) {
    EXPECT_EQ(fmt.crc(packets[3].data()), crc64_xz(packets[3].data(), packets[3].size() - 8));
  }
  const LidarFrame out = decode_all(info, packets);
  EXPECT_EQ(out.frame_id, in.frame_id);
  EXPECT_EQ(out.timestamp, in.timestamp);
  EXPECT_EQ(out.range, in.range);
  EXPECT_EQ(out.range2, in.range2);
  EXPECT_EQ(out.signal, in.signal);
  EXPECT_EQ(out.signal2, in.signal2);
  EXPECT_EQ(out.near_ir, in.near_ir);
  EXPECT_EQ(out.reflectivity, in.reflectivity);
  EXPECT_EQ(out.reflectivity2, in.reflectivity2);
  EXPECT_EQ(out.flags, in.flags);
  EXPECT_EQ(out.flags2, in.flags2);
  EXPECT_EQ(out.window, in.window);
  for (int m = 0; m < out.columns; ++m) ASSERT_EQ(out.measurement_id[m], m);
  EXPECT_EQ(out.columns_valid, 512u);
  EXPECT_EQ(out.missing_packets(), 0u);
  // Re-encoding the decoded frame reproduces the packets byte for byte.
  EXPECT_EQ(encode_lidar_packets(info, out), packets);
}

INSTANTIATE_TEST_SUITE_P(AllProfilesAndChannelCounts, OusterRoundTrip,
                         ::testing::Combine(::testing::ValuesIn(kProfiles), ::testing::Values(16, 32, 64, 128)));

TEST(OusterAssembler, MissingAndLatePacketsAreCounted) {
  const SensorInfo info = synthetic_info(LidarProfile::RNG19_RFL8_SIG16_NIR16, 32);
  LidarFrame a = random_frame(info, 1), b = random_frame(info, 2);
  b.frame_id = a.frame_id + 1;
  const auto pa = encode_lidar_packets(info, a), pb = encode_lidar_packets(info, b);
  ScanAssembler asm_(info);
  for (std::size_t i = 0; i < pa.size(); ++i)
    if (i != 5 && i != 6) asm_.add_packet(pa[i], "t", i);  // two packets lost
  asm_.add_packet(pb[0], "t", 100);   // next frame starts: frame a is finished
  asm_.add_packet(pa[5], "t", 101);   // late packet of frame a: dropped
  auto fa = asm_.take_frame();
  ASSERT_TRUE(fa.has_value());
  EXPECT_EQ(fa->frame_id, a.frame_id);
  EXPECT_EQ(fa->packets_received, 30u);
  EXPECT_EQ(fa->missing_packets(), 2u);
  EXPECT_EQ(fa->columns_valid, 512u - 32u);
  EXPECT_EQ(fa->status[5 * 16], 0u);  // columns never seen are zero
  EXPECT_EQ(fa->range[5 * 16 + 3], 0u);
  EXPECT_EQ(fa->range[4 * 16 + 3], a.range[4 * 16 + 3]);
  EXPECT_EQ(asm_.stats().late_packets, 1u);
  asm_.flush();
  auto fb = asm_.take_frame();
  ASSERT_TRUE(fb.has_value());
  EXPECT_EQ(fb->packets_received, 1u);
  EXPECT_EQ(fb->missing_packets(), 31u);
}

TEST(OusterAssembler, FrameIdWrapsAround) {
  const SensorInfo info = synthetic_info(LidarProfile::RNG15_RFL8_NIR8, 16, 64);
  LidarFrame a = random_frame(info, 3), b = random_frame(info, 4);
  a.frame_id = 65535;
  b.frame_id = 0;
  ScanAssembler asm_(info);
  const auto pa = encode_lidar_packets(info, a), pb = encode_lidar_packets(info, b);
  asm_.add_packet(pa[0], "t", 0);
  asm_.add_packet(pb[0], "t", 1);  // 0 follows 65535
  auto f = asm_.take_frame();
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->frame_id, 65535u);
  EXPECT_EQ(asm_.stats().late_packets, 0u);
}

TEST(OusterAssembler, ForeignInitIdOrSerialIsRejected) {
  const SensorInfo info = synthetic_info(LidarProfile::RNG19_RFL8_SIG16_NIR16_DUAL, 16, 64);
  SensorInfo other = info;
  other.init_id = 42;
  const auto pkts = encode_lidar_packets(other, random_frame(other, 5));
  ScanAssembler asm_(info);
  try {
    asm_.add_packet(pkts[0], "cap.pcap", 3);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("cap.pcap packet 3: init_id 42, expected the metadata's initialization_id 5431292"));
  }
  other = info;
  other.prod_sn = "1";
  EXPECT_THROW(asm_.add_packet(encode_lidar_packets(other, random_frame(other, 5))[0], "x", 0), InputError);
}

TEST(OusterAssembler, CrcMismatchDetectedWhenEnabled) {
  const SensorInfo info = synthetic_info(LidarProfile::RNG15_RFL8_NIR8, 16, 64);
  auto pkts = encode_lidar_packets(info, random_frame(info, 6));
  pkts[1][100] ^= 0x01;
  AssemblerConfig cfg;
  cfg.check_crc = true;
  ScanAssembler asm_(info, cfg);
  asm_.add_packet(pkts[0], "x", 0);
  try {
    asm_.add_packet(pkts[1], "x", 1);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("x packet 1: CRC-64"));
  }
}

TEST(OusterEncoder, WrappingColumnWindowEmitsAlignedPackets) {
  SensorInfo info = synthetic_info(LidarProfile::RNG15_RFL8_NIR8, 16, 512);
  info.column_window = {370, 85};  // as windowed_frame2: 15 packets, 228 valid columns
  const LidarFrame in = random_frame(info, 9);
  const auto pkts = encode_lidar_packets(info, in);
  EXPECT_EQ(pkts.size(), 15u);
  const LidarFrame out = decode_all(info, pkts);
  EXPECT_EQ(out.columns_valid, 228u);
  EXPECT_EQ(out.missing_packets(), 0u);
  EXPECT_EQ(out.range[369], 0u);
  EXPECT_EQ(out.range[370], in.range[370]);
  EXPECT_EQ(out.range[85], in.range[85]);
  EXPECT_EQ(out.range[86], 0u);
}

TEST(OusterXyz, ReferenceVectors) {
  // ouster_packets.md §10: phi = 0, alpha = 0, identity transforms, n = 27.67 mm, r = 1 m.
  SensorInfo info = synthetic_info(LidarProfile::LEGACY, 1, 1024);
  info.beam_altitude_angles = {0.0};
  info.beam_azimuth_angles = {0.0};
  info.lidar_to_sensor_transform = kIdentity4;
  const XyzLut lut(info);
  const Eigen::Vector3f p0 = lut.point(0, 0, 1000);
  EXPECT_NEAR(p0.x(), 1.0f, 1e-6f);
  EXPECT_NEAR(p0.y(), 0.0f, 1e-6f);
  EXPECT_NEAR(p0.z(), 0.0f, 1e-6f);
  const Eigen::Vector3f p1 = lut.point(0, 256, 1000);  // m = W/4: the sensor scans clockwise
  EXPECT_NEAR(p1.x(), 0.0f, 1e-6f);
  EXPECT_NEAR(p1.y(), -1.0f, 1e-6f);
  // The beam origin sits on a 27.67 mm circle: origin + 0 * direction.
  EXPECT_NEAR(lut.origin(0, 0).norm(), 0.0f, 1e-6f);
  // With lidar_to_sensor = diag(-1,-1,1) + 36.18 mm z: x and y flip, z shifts.
  info.lidar_to_sensor_transform = {-1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1, 36.18, 0, 0, 0, 1};
  const Eigen::Vector3f q = XyzLut(info).point(0, 0, 1000);
  EXPECT_NEAR(q.x(), -1.0f, 1e-6f);
  EXPECT_NEAR(q.z(), 0.03618f, 1e-6f);
}

TEST(OusterXyz, ElevatedBeamHasOffsetOriginAndUnitDirection) {
  SensorInfo info = synthetic_info(LidarProfile::LEGACY, 4, 256);
  const XyzLut lut(info);
  for (int u = 0; u < 4; ++u)
    for (int m : {0, 17, 200}) {
      EXPECT_NEAR(lut.direction(u, m).norm(), 1.0f, 1e-5f);
      const Eigen::Vector3f p = lut.point(u, m, 5000);
      EXPECT_NEAR((p - lut.origin(u, m)).norm(), 5.0f, 1e-4f);
    }
  // Row 0 points 45 deg up: the origin is offset by the beam radius along the ray, not zero.
  EXPECT_GT(lut.origin(0, 0).norm(), 0.0f);
}

TEST(OusterScanConversion, PointsTimesRingsAndDestaggeredColumns) {
  const SensorInfo info = synthetic_info(LidarProfile::RNG19_RFL8_SIG16_NIR16, 16, 128);
  LidarFrame f = random_frame(info, 11);
  f.range[3 * 128 + 10] = 0;  // no return: dropped
  const LidarFrame dec = decode_all(info, encode_lidar_packets(info, f));
  const XyzLut lut(info);
  const galibr::LidarScan scan = to_lidar_scan(dec, info, lut);
  std::size_t nonzero = 0;
  for (auto r : f.range) nonzero += r != 0;
  EXPECT_EQ(scan.points.size(), nonzero);
  EXPECT_EQ(scan.stamp_ns, static_cast<std::int64_t>(f.timestamp[0]));
  EXPECT_EQ(scan.rings, 16);
  EXPECT_EQ(scan.frame_id, 1234u);
  for (const auto& p : scan.points) {
    ASSERT_GE(p.time_s, 0.0f);
    ASSERT_LT(p.ring, 16);
    // Find the staggered column back from the destaggered one.
    const int shift = info.pixel_shift_by_row[p.ring];
    const int m = destaggered_column(p.column, -shift, 128);
    ASSERT_NEAR(p.time_s, (f.timestamp[m] - f.timestamp[0]) * 1e-9, 1e-7);
    const Eigen::Vector3f want = lut.point(p.ring, m, f.range[p.ring * 128 + m]);
    ASSERT_NEAR(p.x, want.x(), 1e-5f);
    ASSERT_EQ(p.intensity, static_cast<float>(f.reflectivity[p.ring * 128 + m]));
  }
}

TEST(OusterDestagger, InverseUndoesForward) {
  const std::vector<int> shifts = {3, -2, 0, 7};
  std::vector<int> img(4 * 10);
  for (std::size_t i = 0; i < img.size(); ++i) img[i] = static_cast<int>(i);
  const auto d = destagger(img, 4, 10, shifts);
  EXPECT_EQ(d[0 * 10 + 3], img[0]);
  EXPECT_EQ(d[1 * 10 + 8], img[10]);
  EXPECT_EQ(destagger(d, 4, 10, shifts, true), img);
}
