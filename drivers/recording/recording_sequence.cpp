#include "drivers/recording/recording_sequence.hpp"

#include "drivers/dataset_util.hpp"
#include "drivers/io/input_error.hpp"
#include "drivers/io/camera_info_yaml.hpp"
#include "drivers/io/image_file.hpp"
#include "drivers/recording/frame_log.hpp"
#include "drivers/recording/recording_lidar.hpp"

namespace galibr::drivers {
namespace fs = std::filesystem;
namespace {

class RecordingSequence final : public Sequence {
 public:
  SequenceInfo info_;
  CameraIntrinsics intrinsics_;
  FrameLog frames_;
  std::unique_ptr<RecordingLidar> lidar_;

  const SequenceInfo& info() const override { return info_; }
  const CameraIntrinsics& intrinsics() const override { return intrinsics_; }
  std::int64_t lidar_stamp_ns(std::size_t i) const override { return lidar_->stamps_ns().at(i); }
  LidarScan lidar(std::size_t i) override { return lidar_->scan(i); }
  std::int64_t frame_stamp_ns(std::size_t i) const override { return frames_.stamps_ns.at(i); }
  CameraFrame frame(std::size_t i) override {
    CameraFrame f;
    const fs::path& path = frames_.images.at(i);
    f.image = read_image_file(path);
    if (f.image.cols != intrinsics_.width || f.image.rows != intrinsics_.height)
      throw InputError(path.string(), "image is " + std::to_string(f.image.cols) + "x" +
                                          std::to_string(f.image.rows) + " but camera.yaml says " +
                                          std::to_string(intrinsics_.width) + "x" +
                                          std::to_string(intrinsics_.height));
    f.stamp_ns = frames_.stamps_ns[i];
    f.index = static_cast<std::uint32_t>(i);
    return f;
  }
};

}  // namespace

bool looks_like_recording(const fs::path& dir) {
  return fs::exists(dir / "camera.yaml") || fs::exists(dir / "lidar.pcap");
}

std::unique_ptr<Sequence> open_recording(const fs::path& dir, const OpenOptions& options) {
  auto seq = std::make_unique<RecordingSequence>();
  seq->info_.kind = DatasetKind::kRecording;
  seq->info_.path = dir.string();
  seq->info_.camera_name = "camera.yaml";
  seq->intrinsics_ = read_camera_info_yaml(dir / "camera.yaml");
  seq->frames_ = read_frame_log(dir / "frames");
  seq->lidar_ = open_recording_lidar(dir / "lidar.pcap", dir / "lidar.json");
  const RecordingLidarInfo& li = seq->lidar_->info();
  SequenceInfo& info = seq->info_;
  info.lidar_model = li.model;
  info.profile = li.profile;
  info.packets = li.packets;
  info.packets_lost = li.packets_lost;
  info.lidar_count = seq->lidar_->stamps_ns().size();
  info.frame_count = seq->frames_.images.size();
  if (info.lidar_count == 0) throw InputError((dir / "lidar.pcap").string(), "holds no complete LiDAR scan");
  info.lidar_rate_hz = 1.0 / median_period_s(seq->lidar_->stamps_ns(), li.rate_hz > 0 ? 1.0 / li.rate_hz : 0.1);
  info.camera_rate_hz = 1.0 / median_period_s(seq->frames_.stamps_ns, 1.0 / 30.0);
  if (li.packets_lost > 0)
    info.warnings.push_back(std::to_string(li.packets_lost) + " LiDAR packets lost in " +
                            (dir / "lidar.pcap").string());
  // Both streams must be on one clock: warn when they do not overlap at all.
  const auto& ls = seq->lidar_->stamps_ns();
  const auto& cs = seq->frames_.stamps_ns;
  if (cs.back() < ls.front() || cs.front() > ls.back())
    info.warnings.push_back("camera stamps [" + std::to_string(cs.front()) + ", " + std::to_string(cs.back()) +
                            "] do not overlap the LiDAR stamps [" + std::to_string(ls.front()) + ", " +
                            std::to_string(ls.back()) + "] ns: are both on the LiDAR clock?");
  emit_warnings(info, options);
  return seq;
}

}  // namespace galibr::drivers
