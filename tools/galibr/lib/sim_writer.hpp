#pragma once
// File writers of `galibr sim` (KITTI layout, recording, truth). Text files go through
// write_file_atomic; numbers are printed with fixed formats so output is byte-reproducible.
#include "core/sim/lidar.hpp"
#include "core/sim/scenario.hpp"
#include "core/types.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace galibr::tools {

// ---- KITTI odometry layout -----------------------------------------------------------------
void write_kitti_static(const std::filesystem::path& dir, const sim::Scenario& s);  // calib, times
// velodyne/%06d.bin: float32 x y z intensity, valid returns only, column-major (time order).
// `point` (optional) computes a return's point, e.g. with the Ouster XYZ LUT exactly as the
// packet decoder does; default: the simulator's own rays.
using PointFn = std::function<Eigen::Vector3f(int row, int column, std::uint32_t range_mm)>;
std::string kitti_scan_bytes(const sim::SimScan& scan, const sim::LidarRays& rays, const PointFn& point = {});
void write_png(const std::filesystem::path& path, const cv::Mat& image);

// ---- truth -----------------------------------------------------------------------------------
void write_truth(const std::filesystem::path& dir, const sim::Scenario& s);
std::string format_pose_line(const Isometry3& T);

}  // namespace galibr::tools
