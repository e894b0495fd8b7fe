#include "firmware_host/calibration_store.hpp"
#include "firmware_host/crc32.hpp"
#include "firmware_host/scripted_engine.hpp"

#include "tests/test_support.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

namespace galibr::firmware {
namespace {

StoredCalibration good(double tx) {
  StoredCalibration c;
  c.result = scripted_demo_result();
  c.result.T_camera_lidar.translation().x() = tx;
  c.rig = "test_rig";
  c.saved_unix_s = 1700000000;
  return c;
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void spit(const std::filesystem::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << s;
}

TEST(Crc32, CheckValue) {
  EXPECT_EQ(crc32_ieee("123456789", 9), 0xCBF43926u);
  EXPECT_EQ(crc32_ieee("", 0), 0u);
}

TEST(CalibrationFile, RoundTripsExactly) {
  const StoredCalibration c = good(0.0512345678901234);
  const std::string bytes = encode_calibration_file(c);
  EXPECT_EQ(bytes.rfind("GALIBR-CALIBRATION 1\npayload-bytes: ", 0), 0u);
  StoredCalibration d;
  std::string error;
  ASSERT_TRUE(decode_calibration_file(bytes, &d, &error)) << error;
  EXPECT_TRUE(d.result.T_camera_lidar.matrix().isApprox(c.result.T_camera_lidar.matrix(), 1e-15));
  EXPECT_EQ(d.result.status, CalibrationStatus::kConverged);
  EXPECT_EQ(d.result.sigma, c.result.sigma);
  EXPECT_DOUBLE_EQ(d.result.quality.at("residual_px"), 1.25);
  EXPECT_EQ(d.rig, "test_rig");
  EXPECT_EQ(d.saved_unix_s, 1700000000);
}

TEST(CalibrationFile, DetectsCorruptionTruncationAndWrongVersion) {
  const std::string bytes = encode_calibration_file(good(0.05));
  StoredCalibration d;
  std::string error;
  std::string flipped = bytes;
  flipped[bytes.size() - 10] ^= 0x01;  // one bit in the payload
  EXPECT_FALSE(decode_calibration_file(flipped, &d, &error));
  EXPECT_NE(error.find("checksum"), std::string::npos) << error;
  EXPECT_FALSE(decode_calibration_file(bytes.substr(0, bytes.size() - 5), &d, &error));
  EXPECT_NE(error.find("length"), std::string::npos) << error;
  std::string v2 = bytes;
  v2[19] = '2';
  EXPECT_FALSE(decode_calibration_file(v2, &d, &error));
  EXPECT_NE(error.find("version"), std::string::npos) << error;
  EXPECT_FALSE(decode_calibration_file("", &d, &error));
  EXPECT_FALSE(decode_calibration_file("GALIBR-CALIBRATION 1\ngarbage", &d, &error));
  // A payload with a valid checksum but a non-rigid transform is refused too.
  StoredCalibration bad = good(0.05);
  bad.result.T_camera_lidar.matrix()(0, 0) = 2.0;
  EXPECT_FALSE(decode_calibration_file(encode_calibration_file(bad), &d, &error));
  EXPECT_NE(error.find("rigid"), std::string::npos) << error;
}

TEST(CalibrationStore, SaveKeepsPreviousAsBackupAndReloads) {
  const auto dir = test::temp_dir("store");
  CalibrationStore store(dir);
  EXPECT_FALSE(store.load().loaded);
  std::string error;
  ASSERT_TRUE(store.save(good(0.01), &error)) << error;
  ASSERT_TRUE(store.save(good(0.02), &error)) << error;
  const StoreLoadReport r = store.load();
  ASSERT_TRUE(r.loaded);
  EXPECT_FALSE(r.from_backup);
  EXPECT_DOUBLE_EQ(r.calibration.result.T_camera_lidar.translation().x(), 0.02);
  StoredCalibration b;
  ASSERT_TRUE(decode_calibration_file(slurp(store.backup()), &b, &error));
  EXPECT_DOUBLE_EQ(b.result.T_camera_lidar.translation().x(), 0.01);
  // Not-converged results are never persisted.
  StoredCalibration nc = good(0.5);
  nc.result.status = CalibrationStatus::kNotConverged;
  EXPECT_FALSE(store.save(nc, &error));
  EXPECT_DOUBLE_EQ(store.load().calibration.result.T_camera_lidar.translation().x(), 0.02);
  std::filesystem::remove_all(dir);
}

// A crash in the middle of a write leaves a temp file next to the good one, and a corrupted
// current file (e.g. a bad sector) must fall back to the backup; neither may cost us the good one.
TEST(CalibrationStore, GoodCalibrationSurvivesCrashMidWriteAndCorruptFile) {
  const auto dir = test::temp_dir("store_crash");
  CalibrationStore store(dir);
  std::string error;
  ASSERT_TRUE(store.save(good(0.01), &error));
  ASSERT_TRUE(store.save(good(0.02), &error));
  // 1. Crash mid-write: half a file in calibration.galibr.tmp.
  const std::string next = encode_calibration_file(good(0.03));
  spit(store.file().string() + ".tmp", next.substr(0, next.size() / 2));
  StoreLoadReport r = store.load();
  ASSERT_TRUE(r.loaded);
  EXPECT_DOUBLE_EQ(r.calibration.result.T_camera_lidar.translation().x(), 0.02);
  EXPECT_FALSE(std::filesystem::exists(store.file().string() + ".tmp"));
  bool noted = false;
  for (const auto& n : r.notes) noted = noted || n.find("interrupted write") != std::string::npos;
  EXPECT_TRUE(noted);
  // 2. The current file gets corrupted: reported, backup used, corrupt file left in place.
  std::string bytes = slurp(store.file());
  bytes[bytes.size() - 3] ^= 0x20;
  spit(store.file(), bytes);
  r = store.load();
  ASSERT_TRUE(r.loaded);
  EXPECT_TRUE(r.from_backup);
  EXPECT_TRUE(r.problem);
  EXPECT_DOUBLE_EQ(r.calibration.result.T_camera_lidar.translation().x(), 0.01);
  // 3. Saving a new good one now must not move the corrupt file over the good backup.
  ASSERT_TRUE(store.save(good(0.04), &error));
  StoredCalibration b;
  ASSERT_TRUE(decode_calibration_file(slurp(store.backup()), &b, &error)) << error;
  EXPECT_DOUBLE_EQ(b.result.T_camera_lidar.translation().x(), 0.01);
  EXPECT_DOUBLE_EQ(store.load().calibration.result.T_camera_lidar.translation().x(), 0.04);
  // 4. Both corrupt: nothing loaded, problem reported, no crash.
  spit(store.file(), "GALIBR-CALIBRATION 1\npayload-bytes: 3\npayload-crc32: 00000000\n---\nabc");
  spit(store.backup(), "\x00\x01\x02");
  r = store.load();
  EXPECT_FALSE(r.loaded);
  EXPECT_TRUE(r.problem);
  std::filesystem::remove_all(dir);
}

TEST(CalibrationStore, ClearRenamesInsteadOfDeleting) {
  const auto dir = test::temp_dir("store_clear");
  CalibrationStore store(dir);
  std::string error;
  ASSERT_TRUE(store.save(good(0.01), &error));
  ASSERT_TRUE(store.save(good(0.02), &error));
  ASSERT_TRUE(store.clear(&error)) << error;
  EXPECT_FALSE(store.load().loaded);
  EXPECT_TRUE(std::filesystem::exists(store.file().string() + ".cleared"));
  EXPECT_TRUE(std::filesystem::exists(store.backup().string() + ".cleared"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace galibr::firmware
