#pragma once
// `galibr sim`: generates one simulated sequence into a folder (see README "Simulator"):
//   DIR/kitti/      KITTI odometry layout (calib.txt without Tr, times.txt = image instants,
//                   velodyne/%06d.bin, image_2/%06d.png)
//   DIR/recording/  onboard recording (lidar.pcap, lidar.json, camera.yaml, frames/%06d.png,
//                   frames/timestamps.txt) — Ouster presets only
//   DIR/truth.yaml  + lidar_poses.txt, camera_poses.txt, frame_poses.txt, ground_truth.csv
// Work is split across `threads` threads; output does not depend on the split.
#include "core/sim/degradation.hpp"

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>

namespace galibr::tools {

struct SimOptions {
  std::string preset = "quadruped_forest";
  std::uint64_t seed = 1;
  int frames = 0;  // 0 = preset default
  std::filesystem::path out;
  int threads = 2;
  bool kitti = true;
  bool recording = true;
  sim::Degradation degradation;  // off by default (see core/sim/degradation.hpp)
  // LiDAR mount on the body, overriding the preset's (level) one: see sim::MotionConfig.
  double lidar_pitch_deg = 0.0, lidar_roll_deg = 0.0;
  // Camera moved by this (m, LiDAR frame) from the preset's drawn position: another mount.
  Vec3 camera_offset_m = Vec3::Zero();
};

struct SimSummary {
  int scans = 0, images = 0, frames = 0;
  double seconds = 0;
};

SimSummary run_sim(const SimOptions& options, std::ostream& progress);

}  // namespace galibr::tools
