#pragma once
// The one sequence interface every command (calibrate, overlay, info, eval helpers) and the daemon's
// offline path read recorded data through. Three layouts are recognised by open_sequence():
//   - KITTI odometry: calib.txt (P0..P3, optional Tr), times.txt, velodyne/*.bin, image_0/ or image_2/
//   - KITTI raw drive: velodyne_points/data/*.bin, image_0X/data/*.png, optional timestamps.txt, and
//     calib_cam_to_cam.txt in the drive folder or one of its parents
//   - onboard recording: lidar.pcap + lidar.json (Ouster), camera.yaml (ROS camera_info),
//     frames/%06d.{png,jpg} + frames/timestamps.txt
// There is deliberately NO ground truth here: the calibrator must never see it (see drivers/truth.hpp).
// All readers throw InputError (drivers/io/input_error.hpp) naming the file and what was expected.
#include "core/types.hpp"

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace galibr::drivers {

enum class DatasetKind { kKittiOdometry, kKittiRaw, kRecording };
const char* to_string(DatasetKind kind);  // kitti_odometry | kitti_raw | recording

struct SequenceInfo {
  DatasetKind kind = DatasetKind::kKittiOdometry;
  std::string path;           // the folder that was opened
  std::string lidar_model;    // "Velodyne HDL-64E" for KITTI, Ouster product line for recordings
  std::string camera_name;    // "image_02", "image_0", "camera.yaml", ...
  std::string profile;        // Ouster UDP profile for recordings, empty for KITTI
  std::size_t lidar_count = 0;   // number of scans
  std::size_t frame_count = 0;   // number of camera frames
  double lidar_rate_hz = 0;      // measured from the stamps (or nominal)
  double camera_rate_hz = 0;
  bool nominal_timestamps = false;  // stamps synthesised from a nominal rate (no timestamps file)
  std::uint64_t packets = 0;        // recordings: LiDAR packets read
  std::uint64_t packets_lost = 0;   // recordings: packets the scan assembler expected but never saw
  std::vector<std::string> warnings;  // also printed on stderr when the sequence is opened
};

class Sequence {
 public:
  virtual ~Sequence() = default;
  virtual const SequenceInfo& info() const = 0;
  // Intrinsics of the (rectified, for KITTI) camera whose frames frame() returns.
  virtual const CameraIntrinsics& intrinsics() const = 0;
  // Scans, in time order. lidar() fills per-point time_s (KITTI: derived from the azimuth).
  virtual std::int64_t lidar_stamp_ns(std::size_t i) const = 0;
  virtual LidarScan lidar(std::size_t i) = 0;
  // The same into `scan`, reusing its memory where the reader can (a loop over a whole sequence
  // through one LidarScan then allocates nothing per scan); by default a copy of lidar(i).
  virtual void read_lidar(std::size_t i, LidarScan& scan) { scan = lidar(i); }
  // Camera frames, in time order, on the LiDAR clock. Images are 8-bit gray or BGR.
  virtual std::int64_t frame_stamp_ns(std::size_t i) const = 0;
  virtual CameraFrame frame(std::size_t i) = 0;
};

struct OpenOptions {
  int camera = -1;               // KITTI camera index; -1 = auto (2 if present, else 0)
  double nominal_rate_hz = 10.0; // used when a KITTI raw drive has no timestamps.txt
  bool quiet = false;            // do not print warnings on stderr (they stay in info().warnings)
};

// Auto-detects the layout of `path`; throws InputError when it is none of the above.
std::unique_ptr<Sequence> open_sequence(const std::filesystem::path& path, const OpenOptions& options = {});

// Index of the scan whose middle (stamp + half a rotation) is nearest to `stamp_ns`; InputError when
// the sequence has no scan. For KITTI, frame i -> scan i.
std::size_t nearest_scan(const Sequence& sequence, std::int64_t stamp_ns);

}  // namespace galibr::drivers
