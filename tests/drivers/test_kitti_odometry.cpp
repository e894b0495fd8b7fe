// KITTI odometry layout on a small synthetic folder: stamps, intrinsics, truth from Tr, time files.
#include "drivers/dataset.hpp"
#include "drivers/io/text_file.hpp"
#include "drivers/kitti/kitti_timestamps.hpp"
#include "drivers/kitti/kitti_velodyne.hpp"
#include "drivers/truth.hpp"
#include "tests/drivers/kitti_fixture.hpp"
#include "tests/test_support.hpp"

namespace galibr::drivers {
namespace {

TEST(KittiOdometry, ReadsSyntheticSequence) {
  const auto dir = test::temp_dir("kitti_odo");
  test::write_kitti_odometry(dir, 3, /*with_tr=*/true);
  OpenOptions opt;
  opt.quiet = true;
  auto seq = open_sequence(dir, opt);
  EXPECT_EQ(seq->info().kind, DatasetKind::kKittiOdometry);
  EXPECT_EQ(seq->info().lidar_count, 3u);
  EXPECT_EQ(seq->info().frame_count, 3u);
  EXPECT_EQ(seq->info().camera_name, "image_0");
  EXPECT_FALSE(seq->info().nominal_timestamps);
  EXPECT_NEAR(seq->info().camera_rate_hz, 10.0, 1e-6);
  // times.txt holds camera instants; scans start half a rotation earlier.
  EXPECT_EQ(seq->frame_stamp_ns(1), 103'000'000);
  EXPECT_EQ(seq->lidar_stamp_ns(1), 53'000'000);
  EXPECT_EQ(seq->intrinsics().width, 64);
  EXPECT_EQ(seq->intrinsics().height, 48);
  EXPECT_DOUBLE_EQ(seq->intrinsics().fx, 50.0);
  const LidarScan scan = seq->lidar(2);
  ASSERT_EQ(scan.points.size(), 4u);
  EXPECT_FLOAT_EQ(scan.points[0].x, 10.0f);
  EXPECT_NEAR(scan.points[0].time_s, 0.05f, 1e-6);  // straight ahead = mid-scan
  const CameraFrame f = seq->frame(2);
  EXPECT_EQ(f.image.rows, 48);
  EXPECT_EQ(f.stamp_ns, 203'000'000);
}

TEST(KittiOdometry, MissingImagesAreDroppedFramesPairedByNumber) {
  const auto dir = test::temp_dir("kitti_odo_drop");
  test::write_kitti_odometry(dir, 4, /*with_tr=*/false);
  std::filesystem::remove(dir / "image_0" / "000001.png");
  OpenOptions opt;
  opt.quiet = true;
  auto seq = open_sequence(dir, opt);
  EXPECT_EQ(seq->info().lidar_count, 4u);
  ASSERT_EQ(seq->info().frame_count, 3u);
  // Frames 0, 2, 3 keep the camera instants of their times.txt lines; scans keep all four.
  EXPECT_EQ(seq->frame_stamp_ns(0), 3'000'000);
  EXPECT_EQ(seq->frame_stamp_ns(1), 203'000'000);
  EXPECT_EQ(seq->frame_stamp_ns(2), 303'000'000);
  EXPECT_EQ(seq->lidar_stamp_ns(1), 53'000'000);
  EXPECT_EQ(seq->frame(1).stamp_ns, 203'000'000);
  bool warned = false;
  for (const auto& w : seq->info().warnings) warned = warned || w.find("dropped") != std::string::npos;
  EXPECT_TRUE(warned);
}

TEST(KittiOdometry, MissingImagesWithUnnumberedNamesAreAnError) {
  const auto dir = test::temp_dir("kitti_odo_drop_bad");
  test::write_kitti_odometry(dir, 3, /*with_tr=*/false);
  std::filesystem::rename(dir / "image_0" / "000001.png", dir / "image_0" / "frame_b.png");
  std::filesystem::remove(dir / "image_0" / "000002.png");
  OpenOptions opt;
  opt.quiet = true;
  try {
    open_sequence(dir, opt);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame_b.png"), std::string::npos) << e.what();
  }
}

TEST(KittiOdometry, TruthFromTrAddsCameraOffset) {
  const auto dir = test::temp_dir("kitti_odo_truth");
  test::write_kitti_odometry(dir, 1, true);
  const Truth t = load_truth(dir);  // camera auto: image_0 only -> P0, t = K^-1 P0[:,3] = (0.1, 0, 0)
  EXPECT_NEAR(t.T_camera_lidar.translation().x(), 0.1 + 0.01, 1e-12);
  EXPECT_NEAR(t.T_camera_lidar.translation().y(), -0.02, 1e-12);
  EXPECT_NEAR(t.T_camera_lidar(2, 0), 1.0, 1e-12);
}

TEST(KittiOdometry, NoTrMeansNoTruth) {
  const auto dir = test::temp_dir("kitti_odo_notr");
  test::write_kitti_odometry(dir, 1, false);
  try {
    load_truth(dir);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("calib.txt"), std::string::npos) << e.what();
  }
}

TEST(KittiTime, ParsesRawDatetimes) {
  std::int64_t a = 0, b = 0;
  ASSERT_TRUE(parse_kitti_datetime("2011-09-26 13:02:25.964389445", &a));
  ASSERT_TRUE(parse_kitti_datetime("2011-09-26 13:02:26.0641", &b));
  EXPECT_EQ(b - a, 99'710'555);
  EXPECT_EQ(a % 1'000'000'000, 964'389'445);
  EXPECT_EQ(a / 1'000'000'000, 1317042145);  // date -u -d '2011-09-26 13:02:25' +%s
  EXPECT_FALSE(parse_kitti_datetime("2011-09-26T13:02:25", &a));
  EXPECT_FALSE(parse_kitti_datetime("26.09.2011 13:02:25", &a));
  EXPECT_FALSE(parse_kitti_datetime("2011-09-26 13:02:25.12x", &a));
}

TEST(KittiVelodyne, PointTimeConvention) {
  EXPECT_NEAR(kitti_point_time(1, 0, 0.1), 0.05f, 1e-7);     // ahead: camera instant
  EXPECT_NEAR(kitti_point_time(0, 1, 0.1), 0.025f, 1e-7);    // left: a quarter turn earlier (clockwise spin)
  EXPECT_NEAR(kitti_point_time(0, -1, 0.1), 0.075f, 1e-7);   // right
  EXPECT_NEAR(kitti_point_time(-1, 1e-6f, 0.1), 0.0f, 1e-6); // rear-left: start
  EXPECT_NEAR(kitti_point_time(-1, -1e-6f, 0.1), 0.1f, 1e-6);// rear-right: end
}

}  // namespace
}  // namespace galibr::drivers
