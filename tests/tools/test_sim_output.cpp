// `galibr sim` end to end on short sequences: output layout, byte-identical reruns for a seed,
// different extrinsics for different seeds, and (when the recording is written) a pcap that
// tshark decodes into the expected Ouster packets.
#include "drivers/truth.hpp"
#include "tests/test_support.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::map<std::string, std::string> tree(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file()) files[fs::relative(e.path(), root).string()] = slurp(e.path());
  return files;
}

int run_sim(const std::string& args, const fs::path& out) {
  const std::string cmd = galibr::test::binary("galibr").string() + " sim " + args + " --out " + out.string() +
                          " > " + (out.string() + ".log") + " 2>&1";
  return std::system(cmd.c_str());
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

TEST(SimOutput, SameSeedIsByteIdenticalAndDifferentSeedsDiffer) {
  const fs::path dir = galibr::test::temp_dir("sim_determinism");
  ASSERT_EQ(run_sim("--preset quadruped_forest --seed 7 --frames 3 --threads 2", dir / "a"), 0) << slurp(dir / "a.log");
  ASSERT_EQ(run_sim("--preset quadruped_forest --seed 7 --frames 3 --threads 1", dir / "b"), 0) << slurp(dir / "b.log");
  ASSERT_EQ(run_sim("--preset quadruped_forest --seed 8 --frames 3", dir / "c"), 0) << slurp(dir / "c.log");
  const auto a = tree(dir / "a"), b = tree(dir / "b"), c = tree(dir / "c");
  ASSERT_GE(a.size(), 14u);
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, bytes] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    EXPECT_TRUE(bytes == b.at(name)) << name << " differs between two runs with the same seed";
  }
  EXPECT_NE(a.at("truth.yaml"), c.at("truth.yaml"));
  const auto ta = lines(a.at("truth.yaml")), tc = lines(c.at("truth.yaml"));
  // The first matrix row of T_camera_lidar must differ between seeds.
  ASSERT_GT(ta.size(), 4u);
  EXPECT_NE(ta[3], tc[3]);
}

TEST(SimOutput, CameraOffsetMovesOnlyTheCameraCentreByTheOffset) {
  const fs::path dir = galibr::test::temp_dir("sim_camera_offset");
  ASSERT_EQ(run_sim("--preset car_urban --seed 5 --frames 1 --no-recording", dir / "a"), 0) << slurp(dir / "a.log");
  ASSERT_EQ(run_sim("--preset car_urban --seed 5 --frames 1 --no-recording --camera-offset 0.1 0.3 -0.2", dir / "b"), 0)
      << slurp(dir / "b.log");
  const galibr::Isometry3 A = galibr::drivers::load_truth(dir / "a" / "truth.yaml", {}).T_camera_lidar;
  const galibr::Isometry3 B = galibr::drivers::load_truth(dir / "b" / "truth.yaml", {}).T_camera_lidar;
  EXPECT_LT((A.linear() - B.linear()).norm(), 1e-9);
  // Camera centre in the LiDAR frame: -R^T t.
  const galibr::Vec3 ca = -(A.linear().transpose() * A.translation()), cb = -(B.linear().transpose() * B.translation());
  EXPECT_NEAR((cb - ca - galibr::Vec3(0.1, 0.3, -0.2)).norm(), 0.0, 1e-6);
  EXPECT_NE(run_sim("--preset car_urban --frames 1 --camera-offset 0 3 0", dir / "c"), 0);
}

TEST(SimOutput, KittiLayoutTruthAndRecordingAreComplete) {
  const fs::path dir = galibr::test::temp_dir("sim_layout");
  const fs::path out = dir / "q";
  ASSERT_EQ(run_sim("--preset quadruped_forest --seed 3 --frames 4", out), 0) << slurp(dir / "q.log");
  const std::string calib = slurp(out / "kitti/calib.txt");
  EXPECT_EQ(lines(calib).size(), 4u);
  EXPECT_EQ(calib.find("Tr"), std::string::npos) << "the truth must stay out of calib.txt";
  EXPECT_EQ(lines(slurp(out / "kitti/times.txt")).size(), 4u);
  for (int k = 0; k < 4; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d", k);
    const auto bin = fs::file_size(out / "kitti/velodyne" / (std::string(name) + ".bin"));
    EXPECT_EQ(bin % 16, 0u);
    EXPECT_GT(bin / 16, 50000u) << "an OS0-128 sweep outdoors returns most of its 131072 beams";
    const cv::Mat img = cv::imread((out / "kitti/image_2" / (std::string(name) + ".png")).string());
    ASSERT_FALSE(img.empty());
    EXPECT_EQ(img.cols, 640);
    EXPECT_EQ(img.rows, 480);
  }
  const auto truth = slurp(out / "truth.yaml");
  for (const char* key : {"T_camera_lidar:", "preset: quadruped_forest", "seed: 3", "lidar_poses: lidar_poses.txt",
                          "camera_poses: camera_poses.txt", "frame_poses: frame_poses.txt", "ground: ground_truth.csv"})
    EXPECT_NE(truth.find(key), std::string::npos) << key;
  EXPECT_EQ(lines(slurp(out / "lidar_poses.txt")).size(), 4u);
  EXPECT_EQ(lines(slurp(out / "camera_poses.txt")).size(), 4u);
  const auto ground = lines(slurp(out / "ground_truth.csv"));
  ASSERT_EQ(ground.size(), 5u);
  EXPECT_EQ(ground[0], "scan,stamp_ns,height_m,nx,ny,nz,roll_rad,pitch_rad");
  // Scan 0 is the world origin.
  EXPECT_EQ(lines(slurp(out / "lidar_poses.txt"))[0].substr(0, 15), "1.000000000e+00");
  // The same truth at each sweep middle (what odometry poses and deskewed planes refer to): one line
  // per scan, and not the scan-start poses (the rig moves during the sweep's first half).
  for (const char* key : {"lidar_poses_mid: lidar_poses_mid.txt", "ground_mid: ground_truth_mid.csv"})
    EXPECT_NE(truth.find(key), std::string::npos) << key;
  const auto mid = lines(slurp(out / "lidar_poses_mid.txt"));
  EXPECT_EQ(mid.size(), 4u);
  EXPECT_NE(mid, lines(slurp(out / "lidar_poses.txt")));
  EXPECT_EQ(lines(slurp(out / "ground_truth_mid.csv")).size(), 5u);

  if (!fs::exists(out / "recording")) GTEST_SKIP() << "this build writes no Ouster recording";
  const auto stamps = lines(slurp(out / "recording/frames/timestamps.txt"));
  ASSERT_GE(stamps.size(), 5u);  // 15 Hz over 0.4 s
  EXPECT_EQ(lines(slurp(out / "frame_poses.txt")).size(), stamps.size());
  for (std::size_t k = 1; k < stamps.size(); ++k) EXPECT_GT(std::stoll(stamps[k]), std::stoll(stamps[k - 1]));
  EXPECT_NE(std::stoll(stamps[0]) % 100000000, 0) << "camera phase must not align with the LiDAR";
  EXPECT_TRUE(fs::exists(out / "recording/lidar.json"));
  EXPECT_TRUE(fs::exists(out / "recording/camera.yaml"));
  if (std::system("command -v tshark > /dev/null 2>&1") != 0) GTEST_SKIP() << "tshark not installed";
  const fs::path fields = dir / "tshark.txt";
  const std::string cmd = "tshark -r " + (out / "recording/lidar.pcap").string() +
                          " -Y 'udp.dstport == 7502' -T fields -e udp.length > " + fields.string() + " 2>/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const auto udp = lines(slurp(fields));
  EXPECT_EQ(udp.size(), 4u * 64u) << "64 packets of 16 columns per 1024-column sweep";
  for (const auto& l : udp) EXPECT_EQ(l, "24840") << "RNG19_RFL8_SIG16_NIR16, 128 px, 16 columns + 8 B UDP header";
}

}  // namespace

// Degraded output: dropped KITTI images have no file (and the KITTI reader opens the folder with
// the rest), a bump writes both extrinsics, bad options are refused by name.
TEST(SimOutput, DegradedRunDropsImagesAndStatesTheBumpedTruth) {
  const fs::path dir = galibr::test::temp_dir("sim_degraded");
  ASSERT_EQ(run_sim("--preset car_urban --seed 3 --frames 6 --no-recording --drop-every 3 --bump-time 0.25 "
                    "--bump-translation 0.04 0 0",
                    dir / "d"),
            0)
      << slurp(dir / "d.log");
  const fs::path img = dir / "d" / "kitti" / "image_2";
  EXPECT_TRUE(fs::exists(img / "000000.png"));
  EXPECT_TRUE(fs::exists(img / "000001.png"));
  EXPECT_FALSE(fs::exists(img / "000002.png"));
  EXPECT_TRUE(fs::exists(img / "000004.png"));
  EXPECT_FALSE(fs::exists(img / "000005.png"));
  const std::string truth = slurp(dir / "d" / "truth.yaml");
  EXPECT_NE(truth.find("kitti_images_dropped: [2, 5]"), std::string::npos) << truth;
  EXPECT_NE(truth.find("T_camera_lidar_after:"), std::string::npos);
  // truth_after_bump.yaml: the camera moved 4 cm along its own x, so t changes by -4 cm in x.
  const auto before = lines(truth), after = lines(slurp(dir / "d" / "truth_after_bump.yaml"));
  auto tx = [](const std::vector<std::string>& l) {
    for (std::size_t i = 0; i + 1 < l.size(); ++i)
      if (l[i].rfind("T_camera_lidar:", 0) == 0) {
        const std::string& row = l[i + 1];
        return std::stod(row.substr(row.rfind(',') + 1));
      }
    return 1e9;
  };
  EXPECT_NEAR(tx(after) - tx(before), -0.04, 0.002);
  // Rotations are given in degrees.
  ASSERT_EQ(run_sim("--preset car_urban --frames 2 --no-kitti --no-recording --bump-time 0.1 --bump-rotation 0 1.5 0",
                    dir / "r"),
            0)
      << slurp(dir / "r.log");
  EXPECT_NE(slurp(dir / "r" / "truth.yaml").find("rotation_rad: [0.000000000, 0.026179939, 0.000000000]"),
            std::string::npos);
  EXPECT_NE(run_sim("--preset car_urban --frames 2 --drop-rate 1.5", dir / "bad"), 0);
  EXPECT_NE(slurp(dir / "bad.log").find("drop_rate"), std::string::npos) << slurp(dir / "bad.log");
}
