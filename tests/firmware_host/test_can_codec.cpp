#include "drivers/can/can_error.hpp"
#include "drivers/can/can_layout.hpp"
#include "drivers/can/crc8.hpp"
#include "drivers/can/galibr_messages.hpp"

#include "tests/alloc_counter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

namespace galibr::drivers::can {
namespace {

TEST(Crc8SaeJ1850, StandardCheckValues) {
  const char* check = "123456789";
  EXPECT_EQ(crc8_sae_j1850(reinterpret_cast<const std::uint8_t*>(check), 9), 0x4B);
  // Vectors of the AUTOSAR CRC library specification for CRC-8 SAE J1850.
  const std::uint8_t v1[] = {0x00, 0x00, 0x00, 0x00};
  EXPECT_EQ(crc8_sae_j1850(v1, 4), 0x59);
  const std::uint8_t v2[] = {0xF2, 0x01, 0x83};
  EXPECT_EQ(crc8_sae_j1850(v2, 3), 0x37);
  const std::uint8_t v3[] = {0x0F, 0xAA, 0x00, 0x55};
  EXPECT_EQ(crc8_sae_j1850(v3, 4), 0x79);
  const std::uint8_t v4[] = {0x00, 0xFF, 0x55, 0x11};
  EXPECT_EQ(crc8_sae_j1850(v4, 4), 0xB8);
  const std::uint8_t v5[] = {0x33, 0x22, 0x55, 0xAA, 0xBB, 0xCC, 0xDD, 0xEE, 0xFF};
  EXPECT_EQ(crc8_sae_j1850(v5, 9), 0xCB);
  const std::uint8_t v6[] = {0x92, 0x6B, 0x55};
  EXPECT_EQ(crc8_sae_j1850(v6, 3), 0x8C);
  const std::uint8_t v7[] = {0xFF, 0xFF, 0xFF, 0xFF};
  EXPECT_EQ(crc8_sae_j1850(v7, 4), 0x74);
}

TEST(CanLayout, RawPackingIntelSignedAndUnsigned) {
  const MessageLayout* m = find_message(kHealthId);
  ASSERT_NE(m, nullptr);
  const SignalLayout* off = find_signal(*m, "ClockOffset");
  ASSERT_NE(off, nullptr);
  std::uint8_t data[8] = {};
  write_raw(data, *off, -2);  // 0xFFFE little-endian in bytes 6,7
  EXPECT_EQ(data[6], 0xFE);
  EXPECT_EQ(data[7], 0xFF);
  EXPECT_EQ(read_raw(data, *off), -2);
  const SignalLayout* alive = find_signal(*m, "AliveCounter");
  write_raw(data, *alive, 0xA);
  EXPECT_EQ(data[1], 0x0A);
  EXPECT_EQ(read_raw(data, *off), -2);  // neighbours untouched
  EXPECT_EQ(physical_to_raw(*off, 1e9), 32767);   // clamped to [min|max]
  EXPECT_EQ(physical_to_raw(*off, -1e9), -32767);  // SNA (-32768) stays reserved
  EXPECT_EQ(sna_raw(*off), -32768);
  EXPECT_EQ(physical_to_raw(*off, NAN), -32768);
}

TEST(GalibrMessages, StatusRoundTripAndProtection) {
  StatusSignals s;
  s.state = WireState::kRefining;
  s.progress_pct = 62.5;
  s.reason_code = 9;
  s.lidar_alive = true;
  s.camera_dropping = true;
  s.stored_calib_valid = true;
  s.rt_degraded = true;
  s.result_counter = 200;
  s.last_command = 3;
  s.command_counter = 17;  // modulo 16 -> 1
  const CanFrame f = encode_status(s, 7);
  EXPECT_EQ(f.id(), kStatusId);
  EXPECT_EQ(f.len, 8);
  EXPECT_EQ(alive_counter(f), 7);
  EXPECT_EQ(check(f), CheckResult::kOk);
  StatusSignals d;
  ASSERT_TRUE(decode_status(f, &d));
  EXPECT_EQ(d.state, WireState::kRefining);
  EXPECT_DOUBLE_EQ(d.progress_pct, 62.5);
  EXPECT_EQ(d.reason_code, 9);
  EXPECT_TRUE(d.lidar_alive);
  EXPECT_FALSE(d.camera_alive);
  EXPECT_TRUE(d.camera_dropping);
  EXPECT_TRUE(d.stored_calib_valid);
  EXPECT_TRUE(d.rt_degraded);
  EXPECT_FALSE(d.persist_error);
  EXPECT_EQ(d.result_counter, 200);
  EXPECT_EQ(d.last_command, 3);
  EXPECT_EQ(d.command_counter, 1);

  // Every single-bit corruption of the payload is detected by the CRC.
  for (int byte = 1; byte < 8; ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      CanFrame bad = f;
      bad.data[byte] ^= static_cast<std::uint8_t>(1u << bit);
      EXPECT_EQ(check(bad), CheckResult::kBadCrc) << byte << ":" << bit;
      EXPECT_FALSE(decode_status(bad, &d));
    }
  }
  // The DataID (CAN id) is part of the CRC: the same bytes under another id fail.
  CanFrame moved = f;
  moved.can_id = kHealthId;
  EXPECT_EQ(check(moved), CheckResult::kBadCrc);
  CanFrame shortf = f;
  shortf.len = 7;
  EXPECT_EQ(check(shortf), CheckResult::kWrongLength);
}

TEST(GalibrMessages, ResultRoundTripWithinQuantisation) {
  ResultSignals r;
  r.valid = true;
  r.from_store = true;
  r.translation_m[0] = 0.0512;
  r.translation_m[1] = -0.1234;
  r.translation_m[2] = -0.25678;
  r.rpy_deg[0] = 90.004;
  r.rpy_deg[1] = -1.237;
  r.rpy_deg[2] = 89.5;
  const CanFrame t = encode_result_trans(r, 1), o = encode_result_rot(r, 2);
  ResultSignals d;
  ASSERT_TRUE(decode_result(t, o, &d));
  EXPECT_TRUE(d.valid);
  EXPECT_TRUE(d.from_store);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(d.translation_m[i], r.translation_m[i], 0.00005 + 1e-12);
    EXPECT_NEAR(d.rpy_deg[i], r.rpy_deg[i], 0.005 + 1e-12);
  }
}

TEST(GalibrMessages, InvalidResultCarriesSnaValues) {
  ResultSignals r;  // valid = false
  r.translation_m[0] = 1.0;
  const CanFrame t = encode_result_trans(r, 0);
  const MessageLayout* m = find_message(kResultTransId);
  EXPECT_EQ(read_raw(t.data, *find_signal(*m, "TransX")), -32768);
  EXPECT_EQ(read_raw(t.data, *find_signal(*m, "Valid")), 0);
  QualitySignals q;
  q.valid = true;
  q.sigma_m[0] = 0.002;
  q.sigma_m[1] = -1;    // unknown -> SNA
  q.sigma_m[2] = 10.0;  // saturates at 0.127 m, below SNA
  q.sigma_deg[0] = 0.05;
  q.sigma_deg[1] = 0.1;
  q.sigma_deg[2] = 0.2;
  QualitySignals qd;
  ASSERT_TRUE(decode_quality(encode_quality(q, 3), &qd));
  EXPECT_NEAR(qd.sigma_m[0], 0.002, 0.00025 + 1e-12);
  EXPECT_EQ(qd.sigma_m[1], -1);
  EXPECT_NEAR(qd.sigma_m[2], 0.127, 1e-9);
  EXPECT_NEAR(qd.sigma_deg[2], 0.2, 0.005 + 1e-12);
  HealthSignals h;
  h.lidar_rate_hz = 10.04;
  h.camera_rate_hz = 29.9;
  h.lidar_dropped = 1000;  // saturates
  h.clock_offset_known = false;
  HealthSignals hd;
  ASSERT_TRUE(decode_health(encode_health(h, 4), &hd));
  EXPECT_NEAR(hd.lidar_rate_hz, 10.0, 0.05 + 1e-9);
  EXPECT_NEAR(hd.camera_rate_hz, 29.9, 0.125 + 1e-9);
  EXPECT_EQ(hd.lidar_dropped, 254u);
  EXPECT_FALSE(hd.clock_offset_known);
  h.clock_offset_known = true;
  h.clock_offset_ms = -12.34;
  ASSERT_TRUE(decode_health(encode_health(h, 5), &hd));
  EXPECT_TRUE(hd.clock_offset_known);
  EXPECT_NEAR(hd.clock_offset_ms, -12.3, 1e-9);
  FitSignals fit;
  fit.valid = true;
  fit.residual_px = 1.234;
  fit.inlier_pct = 87.0;
  fit.lidar_frames = 5000;
  fit.camera_frames = 321;
  FitSignals fd;
  ASSERT_TRUE(decode_fit(encode_fit(fit, 6), &fd));
  EXPECT_NEAR(fd.residual_px, 1.23, 1e-9);
  EXPECT_DOUBLE_EQ(fd.inlier_pct, 87.0);
  EXPECT_EQ(fd.lidar_frames, 4094);
  EXPECT_EQ(fd.camera_frames, 321);
}

TEST(GalibrMessages, CommandDecodeRejectsCorruptAndUnknown) {
  Command c = Command::kNone;
  ASSERT_TRUE(decode_command(encode_command(Command::kFreeze, 9), &c));
  EXPECT_EQ(c, Command::kFreeze);
  CanFrame bad = encode_command(Command::kReset, 1);
  bad.data[0] ^= 0x01;
  EXPECT_FALSE(decode_command(bad, &c));
  CanFrame unknown = encode_command(Command::kStart, 1);
  unknown.data[1] = static_cast<std::uint8_t>((unknown.data[1] & 0x0F) | (9 << 4));
  protect(&unknown, 1);
  EXPECT_FALSE(decode_command(unknown, &c));
  CanFrame other = encode_status(StatusSignals{}, 0);
  EXPECT_FALSE(decode_command(other, &c));
}

TEST(GalibrMessages, RollPitchYawConventionRoundTrips) {
  // Typical forward camera: x_c = -y_l, y_c = -z_l, z_c = x_l  ->  Roll 90, Pitch 0, Yaw 90.
  const double R[9] = {0, -1, 0, 0, 0, -1, 1, 0, 0};
  double rpy[3];
  rpy_deg_from_rotation(R, rpy);
  EXPECT_NEAR(rpy[0], 90, 1e-9);
  EXPECT_NEAR(rpy[1], 0, 1e-9);
  EXPECT_NEAR(rpy[2], 90, 1e-9);
  const double angles[][3] = {{10, 20, 30}, {-170, 45, 120}, {90.5, -3, 88}, {0, 89.9, 0}};
  for (const auto& a : angles) {
    double M[9], back[3], M2[9];
    rotation_from_rpy_deg(a, M);
    rpy_deg_from_rotation(M, back);
    rotation_from_rpy_deg(back, M2);
    for (int i = 0; i < 9; ++i) EXPECT_NEAR(M[i], M2[i], 1e-9);
  }
}

TEST(GalibrMessages, EncodingNeverAllocates) {
  StatusSignals s;
  ResultSignals r;
  r.valid = true;
  test::AllocCountScope scope;
  for (int i = 0; i < 1000; ++i) {
    CanFrame f = encode_status(s, static_cast<std::uint8_t>(i));
    f = encode_result_rot(r, static_cast<std::uint8_t>(i));
    StatusSignals d;
    decode_status(encode_status(s, 1), &d);
    (void)f;
  }
  EXPECT_EQ(scope.allocations(), 0);
}

TEST(CanError, ErrorFramesAreClassifiedAndCounted) {
  CanErrorCounters c;
  CanFrame busoff;
  busoff.can_id = kErrFlag | kErrClassBusOff;
  busoff.len = 8;
  account_error_frame(busoff, &c);
  CanFrame ctrl;
  ctrl.can_id = kErrFlag | kErrClassCrtl | kErrClassCnt;
  ctrl.len = 8;
  ctrl.data[1] = 0x10 | 0x01;  // RX passive + RX overflow
  ctrl.data[6] = 130;
  ctrl.data[7] = 97;
  account_error_frame(ctrl, &c);
  CanFrame data;
  data.can_id = 0x123;
  account_error_frame(data, &c);  // not an error frame: ignored
  EXPECT_EQ(c.error_frames, 2u);
  EXPECT_EQ(c.bus_off, 1u);
  EXPECT_EQ(c.controller, 1u);
  EXPECT_EQ(c.passive, 1u);
  EXPECT_EQ(c.rx_overflow, 1u);
  EXPECT_EQ(c.tx_error_counter, 130);
  EXPECT_EQ(c.rx_error_counter, 97);
}

}  // namespace
}  // namespace galibr::drivers::can
