#pragma once
// Sequence readers for the two KITTI layouts (see drivers/dataset.hpp for the interface).
//  Odometry: DIR/calib.txt (P0..P3, optional Tr: ignored here), DIR/times.txt (seconds, one per
//            frame, the camera instants), DIR/velodyne/*.bin, DIR/image_0/ or DIR/image_2/ (*.png).
//  Raw:      DRIVE/velodyne_points/data/*.bin, DRIVE/image_0k/data/*.png, optional
//            DRIVE/{velodyne_points,image_0k}/timestamps.txt, calib_cam_to_cam.txt in DRIVE or a
//            parent (P_rect_0k, S_rect_0k). No timestamps: nominal rate, with a warning.
// Stamps: frame i at the camera instant; scan i starts half a rotation earlier (kitti_velodyne.hpp).
#include "drivers/dataset.hpp"

#include <filesystem>
#include <memory>
#include <optional>

namespace galibr::drivers {

bool looks_like_kitti_odometry(const std::filesystem::path& dir);
// The drive folder (holding velodyne_points/data) at `dir`, or within two levels below it when
// there is exactly one; nullopt otherwise.
std::optional<std::filesystem::path> find_kitti_raw_drive(const std::filesystem::path& dir);

std::unique_ptr<Sequence> open_kitti_odometry(const std::filesystem::path& dir, const OpenOptions& options);
std::unique_ptr<Sequence> open_kitti_raw(const std::filesystem::path& drive, const OpenOptions& options);

// Sorted regular files in `dir` whose extension is one of `exts` (lowercase, with dot).
std::vector<std::filesystem::path> list_files(const std::filesystem::path& dir,
                                              const std::vector<std::string>& exts);

}  // namespace galibr::drivers
