// The real KITTI raw extract (../shared/data/kitti_raw_2011_09_26): layout detection, nominal stamps,
// intrinsics, scans, derived ground truth against the matrix in data/README.md.
#include "core/geometry/projection.hpp"
#include "drivers/dataset.hpp"
#include "drivers/truth.hpp"
#include "tests/test_support.hpp"

#include <cmath>

namespace galibr::drivers {
namespace {

const char* kRaw = "kitti_raw_2011_09_26";

TEST(KittiRaw, OpensSharedSequenceWithNominalStampsAndWarning) {
  GALIBR_REQUIRE_SHARED(kRaw);
  OpenOptions opt;
  opt.quiet = true;
  auto seq = open_sequence(test::shared_data() / kRaw, opt);
  const SequenceInfo& info = seq->info();
  EXPECT_EQ(info.kind, DatasetKind::kKittiRaw);
  EXPECT_EQ(info.lidar_count, 77u);
  EXPECT_EQ(info.frame_count, 77u);
  EXPECT_EQ(info.camera_name, "image_02");
  EXPECT_TRUE(info.nominal_timestamps);
  ASSERT_FALSE(info.warnings.empty());
  EXPECT_NE(info.warnings.front().find("nominal"), std::string::npos);
  EXPECT_NEAR(info.lidar_rate_hz, 10.0, 1e-9);
  // Scan i starts at i/10 s; frame i is half a rotation later (the camera instant).
  EXPECT_EQ(seq->lidar_stamp_ns(3), 300'000'000);
  EXPECT_EQ(seq->frame_stamp_ns(3), 350'000'000);
  EXPECT_EQ(nearest_scan(*seq, seq->frame_stamp_ns(40)), 40u);
  const CameraIntrinsics& K = seq->intrinsics();
  EXPECT_EQ(K.width, 1242);
  EXPECT_EQ(K.height, 375);
  EXPECT_NEAR(K.fx, 721.5377, 1e-9);
  EXPECT_NEAR(K.cx, 609.5593, 1e-9);
  EXPECT_NEAR(K.cy, 172.854, 1e-9);
  EXPECT_TRUE(K.distortion.empty());
}

TEST(KittiRaw, ScansHavePlausibleCountsRingsAndTimes) {
  GALIBR_REQUIRE_SHARED(kRaw);
  OpenOptions opt;
  opt.quiet = true;
  auto seq = open_sequence(test::shared_data() / kRaw, opt);
  for (std::size_t i : {0u, 38u, 76u}) {
    const LidarScan scan = seq->lidar(i);
    EXPECT_GT(scan.points.size(), 111000u) << i;
    EXPECT_LT(scan.points.size(), 115000u) << i;
    EXPECT_EQ(scan.stamp_ns, seq->lidar_stamp_ns(i));
    int max_ring = 0;
    float tmin = 1, tmax = 0;
    for (const auto& p : scan.points) {
      max_ring = std::max<int>(max_ring, p.ring);
      tmin = std::min(tmin, p.time_s);
      tmax = std::max(tmax, p.time_s);
    }
    EXPECT_EQ(max_ring, 63) << "64 laser blocks expected in scan " << i;
    EXPECT_GE(tmin, 0.0f);
    EXPECT_LE(tmax, 0.1f);
    EXPECT_GT(tmax - tmin, 0.095f);
  }
  // Convention: straight ahead is mid-scan, the rear is the start/end.
  const LidarScan scan = seq->lidar(0);
  for (const auto& p : scan.points) {
    if (std::abs(p.y) < 0.02f * std::abs(p.x) && p.x > 5) {
      EXPECT_NEAR(p.time_s, 0.05f, 0.001f);
    }
  }
  const CameraFrame f = seq->frame(0);
  EXPECT_EQ(f.image.cols, 1242);
  EXPECT_EQ(f.image.type(), CV_8UC3);
}

TEST(KittiRaw, DerivedTruthForImage02MatchesReadmeMatrix) {
  GALIBR_REQUIRE_SHARED(kRaw);
  const Truth t = load_truth(test::shared_data() / kRaw);
  Eigen::Matrix<double, 3, 4> expected;
  expected << 0.0002348, -0.9999442, -0.0105635, 0.0570524,  //
      0.0104494, 0.0105654, -0.9998896, -0.0754667,           //
      0.9999454, 0.0001244, 0.0104513, -0.2693869;
  const Eigen::Matrix<double, 3, 4> got = t.T_camera_lidar.matrix().topRows<3>();
  // The README prints 7 decimals: agreement to its rounding (5e-8) plus 1e-6 of slack.
  EXPECT_LT((got - expected).cwiseAbs().maxCoeff(), 1e-6) << got;
  // Camera 0 (rectified reference): translation of R_rect_00 * Tr only.
  TruthOptions opt;
  opt.camera = 0;
  const Truth t0 = load_truth(test::shared_data() / kRaw / "2011_09_26", opt);
  EXPECT_NEAR(t0.T_camera_lidar.translation().x(), -0.0027968, 1e-6);
  EXPECT_NEAR(t0.T_camera_lidar.translation().z(), -0.2721328, 1e-6);
}

TEST(KittiRaw, TruthProjectsFrame0OntoTheImage) {
  GALIBR_REQUIRE_SHARED(kRaw);
  OpenOptions opt;
  opt.quiet = true;
  auto seq = open_sequence(test::shared_data() / kRaw, opt);
  const Truth t = load_truth(test::shared_data() / kRaw);
  const auto px = geometry::project_points(seq->lidar(0).points, seq->intrinsics(), t.T_camera_lidar);
  // HDL-64 vertical field covers the lower part of the 1242x375 image with ~20k points.
  EXPECT_GT(px.size(), 15000u);
  double vmin = 1e9;
  for (const auto& p : px) vmin = std::min<double>(vmin, p.v);
  EXPECT_GT(vmin, 40.0);  // nothing far above the horizon (upper laser at +2 deg; near objects reach ~v 75)
}

}  // namespace
}  // namespace galibr::drivers
