#include "drivers/kitti/kitti_sequence.hpp"

#include "drivers/io/image_file.hpp"
#include "drivers/kitti/kitti_calib.hpp"
#include "drivers/kitti/kitti_extrinsic.hpp"
#include "drivers/kitti/kitti_timestamps.hpp"
#include "drivers/kitti/kitti_velodyne.hpp"
#include "drivers/dataset_util.hpp"

#include <algorithm>
#include <cctype>
#include <optional>
#include <functional>
#include <cmath>
#include <stdexcept>
#include <string>

namespace galibr::drivers {
namespace fs = std::filesystem;
namespace {

// KITTI names every file by its frame number (0000000005.png). The numbers of `files` in order, or
// nothing when a name is not a number or the numbers do not increase (then *bad, when given, is the
// index of the first such file).
std::optional<std::vector<std::size_t>> frame_numbers(const std::vector<fs::path>& files, std::size_t* bad = nullptr) {
  std::vector<std::size_t> out;
  out.reserve(files.size());
  for (const fs::path& f : files) {
    const std::string stem = f.stem().string();
    const bool digits = !stem.empty() && stem.size() <= 12 &&
                        std::all_of(stem.begin(), stem.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
    if (!digits || (!out.empty() && std::stoul(stem) <= out.back())) {
      if (bad) *bad = out.size();
      return std::nullopt;
    }
    out.push_back(std::stoul(stem));
  }
  return out;
}

// "5, 17, 18" (at most `max` numbers, then "...") of the numbers in [0, end) that `numbers` lacks.
std::string missing_numbers(const std::vector<std::size_t>& numbers, std::size_t end, int max = 8) {
  std::string out;
  int shown = 0;
  std::size_t k = 0;
  for (std::size_t i = 0; i < end; ++i) {
    while (k < numbers.size() && numbers[k] < i) ++k;
    if (k < numbers.size() && numbers[k] == i) continue;
    if (shown == max) return out + ", ...";
    out += (shown++ ? ", " : "") + std::to_string(i);
  }
  return out;
}

// Both KITTI layouts: lists of scan and image files with stamps.
class KittiSequence final : public Sequence {
 public:
  SequenceInfo info_;
  CameraIntrinsics intrinsics_;
  std::vector<fs::path> scans_, images_;
  std::vector<std::int64_t> scan_stamps_, frame_stamps_;
  double period_s_ = 0.1;

  const SequenceInfo& info() const override { return info_; }
  const CameraIntrinsics& intrinsics() const override { return intrinsics_; }
  std::int64_t lidar_stamp_ns(std::size_t i) const override { return scan_stamps_.at(i); }
  std::int64_t frame_stamp_ns(std::size_t i) const override { return frame_stamps_.at(i); }
  LidarScan lidar(std::size_t i) override {
    LidarScan scan;
    read_lidar(i, scan);
    return scan;
  }
  void read_lidar(std::size_t i, LidarScan& scan) override {
    read_kitti_velodyne(scans_.at(i), scan_stamps_.at(i), period_s_, scan);
    scan.frame_id = static_cast<std::uint32_t>(i);
  }
  CameraFrame frame(std::size_t i) override {
    CameraFrame f;
    f.image = read_image_file(images_.at(i));
    if (f.image.cols != intrinsics_.width || f.image.rows != intrinsics_.height)
      throw InputError(images_[i].string(),
                       "image is " + std::to_string(f.image.cols) + "x" + std::to_string(f.image.rows) +
                           ", expected " + std::to_string(intrinsics_.width) + "x" +
                           std::to_string(intrinsics_.height) + " like the first frame");
    f.stamp_ns = frame_stamps_.at(i);
    f.index = static_cast<std::uint32_t>(i);
    return f;
  }

  // A warning naming the numbers missing below the last one, if any.
  void warn_missing(const std::vector<std::size_t>& numbers, const std::string& dir, const std::string& what) {
    if (numbers.empty() || numbers.back() + 1 == numbers.size()) return;
    info_.warnings.push_back(dir + "/: " + what + " numbers " + missing_numbers(numbers, numbers.back() + 1) +
                             " missing: taken as dropped (" + what + "s paired with the other sensor by number)");
  }

  // Common tail: nominal stamps when needed, rates, image size from the first image.
  void finish(const std::string& camera_dir_name, double nominal_rate_hz) {
    const auto period_ns = static_cast<std::int64_t>(std::llround(1e9 / nominal_rate_hz));
    if (frame_stamps_.empty() && scan_stamps_.empty()) {
      // Nominal stamps follow the file numbers, so that a missing file is a dropped frame and not a
      // shift of every later one by a period (frame N is LiDAR scan N's forward instant).
      info_.nominal_timestamps = true;
      const auto image_numbers = frame_numbers(images_), scan_numbers = frame_numbers(scans_);
      const bool numbered = image_numbers && scan_numbers;
      for (std::size_t i = 0; i < images_.size(); ++i)
        frame_stamps_.push_back(static_cast<std::int64_t>(numbered ? (*image_numbers)[i] : i) * period_ns +
                                period_ns / 2);
      for (std::size_t i = 0; i < scans_.size(); ++i)
        scan_stamps_.push_back(static_cast<std::int64_t>(numbered ? (*scan_numbers)[i] : i) * period_ns);
      if (numbered) {
        warn_missing(*image_numbers, camera_dir_name, "image");
        warn_missing(*scan_numbers, "velodyne", "scan");
      } else if (images_.size() != scans_.size()) {
        throw InputError(info_.path, std::to_string(images_.size()) + " images but " + std::to_string(scans_.size()) +
                                         " scans, no timestamps and file names that are not frame numbers: "
                                         "cannot pair them");
      }
    }
    period_s_ = median_period_s(frame_stamps_.size() >= 2 ? frame_stamps_ : scan_stamps_,
                                1.0 / nominal_rate_hz);
    info_.lidar_rate_hz = 1.0 / median_period_s(scan_stamps_, 1.0 / nominal_rate_hz);
    info_.camera_rate_hz = 1.0 / median_period_s(frame_stamps_, 1.0 / nominal_rate_hz);
    info_.lidar_count = scans_.size();
    info_.frame_count = images_.size();
    info_.lidar_model = "Velodyne HDL-64E";
    info_.camera_name = camera_dir_name;
    check_monotonic(scan_stamps_, info_.path + " (LiDAR stamps)");
    check_monotonic(frame_stamps_, info_.path + " (camera stamps)");
    if (!images_.empty()) {
      const cv::Mat first = read_image_file(images_.front());
      if (intrinsics_.width == 0) {
        intrinsics_.width = first.cols;
        intrinsics_.height = first.rows;
      }
    }
  }
};

int pick_camera(const OpenOptions& options, const std::function<bool(int)>& present,
                const std::string& where) {
  if (options.camera >= 0) {
    if (options.camera > 3) throw InputError(where, "camera index must be 0..3");
    if (!present(options.camera))
      throw InputError(where, "camera " + std::to_string(options.camera) + " has no image folder");
    return options.camera;
  }
  if (present(2)) return 2;
  if (present(0)) return 0;
  throw InputError(where, "no image folder (expected image_2/ or image_0/; raw: image_02/data or image_00/data)");
}

void require_nonempty(const std::vector<fs::path>& files, const fs::path& dir, const std::string& what) {
  if (files.empty()) throw InputError(dir.string(), "no " + what + " files found");
}

}  // namespace

std::vector<fs::path> list_files(const fs::path& dir, const std::vector<std::string>& exts) {
  std::vector<fs::path> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (!entry.is_regular_file()) continue;
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (std::find(exts.begin(), exts.end(), ext) != exts.end()) out.push_back(entry.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

bool looks_like_kitti_odometry(const fs::path& dir) {
  return fs::is_regular_file(dir / "calib.txt") && fs::is_directory(dir / "velodyne");
}

std::optional<fs::path> find_kitti_raw_drive(const fs::path& dir) {
  if (fs::is_directory(dir / "velodyne_points" / "data")) return dir;
  std::vector<fs::path> found;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); it != fs::recursive_directory_iterator(); ++it) {
    if (it.depth() >= 2) it.disable_recursion_pending();
    if (it->is_directory() && fs::is_directory(it->path() / "velodyne_points" / "data"))
      found.push_back(it->path());
  }
  if (found.size() == 1) return found.front();
  return std::nullopt;
}

std::unique_ptr<Sequence> open_kitti_odometry(const fs::path& dir, const OpenOptions& options) {
  auto seq = std::make_unique<KittiSequence>();
  seq->info_.kind = DatasetKind::kKittiOdometry;
  seq->info_.path = dir.string();
  const int cam = pick_camera(options, [&](int k) {
    return !list_files(dir / ("image_" + std::to_string(k)), {".png", ".jpg"}).empty();
  }, dir.string());
  const std::string cam_dir = "image_" + std::to_string(cam);
  const KittiCalibFile calib = KittiCalibFile::load(dir / "calib.txt");
  seq->scans_ = list_files(dir / "velodyne", {".bin"});
  require_nonempty(seq->scans_, dir / "velodyne", ".bin");
  seq->images_ = list_files(dir / cam_dir, {".png", ".jpg"});
  seq->intrinsics_ = decompose_projection(calib.matrix3x4("P" + std::to_string(cam)), 0, 0,
                                          calib.where()).intrinsics;
  const fs::path times = dir / "times.txt";
  if (fs::exists(times)) {
    seq->frame_stamps_ = read_kitti_odometry_times(times);
    if (seq->frame_stamps_.size() != seq->scans_.size())
      throw InputError(times.string(), "has " + std::to_string(seq->frame_stamps_.size()) +
                                           " lines but velodyne/ has " + std::to_string(seq->scans_.size()) +
                                           " scans (odometry scans are index-aligned)");
    if (seq->images_.size() > seq->scans_.size())
      throw InputError((dir / "velodyne").string(),
                       "has " + std::to_string(seq->scans_.size()) + " scans but " + cam_dir + "/ has " +
                           std::to_string(seq->images_.size()) + " images (odometry scans are index-aligned)");
    const double period = median_period_s(seq->frame_stamps_, 1.0 / options.nominal_rate_hz);
    const auto half = static_cast<std::int64_t>(std::llround(period * 0.5e9));
    for (const auto t : seq->frame_stamps_) seq->scan_stamps_.push_back(t - half);
    if (seq->images_.size() < seq->scans_.size()) {
      // Dropped camera frames: image NNNNNN.png is the frame of times.txt line NNNNNN.
      std::size_t bad = 0;
      const auto numbers = frame_numbers(seq->images_, &bad);
      if (!numbers || numbers->back() >= seq->frame_stamps_.size())
        throw InputError((numbers ? seq->images_.back() : seq->images_[bad]).string(),
                         "with fewer images than scans, image names must be frame numbers below " +
                             std::to_string(seq->frame_stamps_.size()) + " (times.txt lines)");
      std::vector<std::int64_t> stamps;
      for (const std::size_t n : *numbers) stamps.push_back(seq->frame_stamps_[n]);
      seq->info_.warnings.push_back(cam_dir + "/ has " + std::to_string(seq->images_.size()) + " images for " +
                                    std::to_string(seq->scans_.size()) +
                                    " scans: missing frames are taken as dropped (images paired with times.txt by number)");
      seq->frame_stamps_ = std::move(stamps);
    }
  } else {
    seq->info_.warnings.push_back(times.string() + " missing: using the nominal rate of " +
                                  format_rate(options.nominal_rate_hz) + " Hz for both sensors");
  }
  seq->finish(cam_dir, options.nominal_rate_hz);
  emit_warnings(seq->info_, options);
  return seq;
}

std::unique_ptr<Sequence> open_kitti_raw(const fs::path& drive, const OpenOptions& options) {
  auto seq = std::make_unique<KittiSequence>();
  seq->info_.kind = DatasetKind::kKittiRaw;
  seq->info_.path = drive.string();
  const auto cam_folder = [&](int k) { return drive / ("image_0" + std::to_string(k)); };
  const int cam = pick_camera(options, [&](int k) {
    return !list_files(cam_folder(k) / "data", {".png", ".jpg"}).empty();
  }, drive.string());
  const std::string cam_dir = "image_0" + std::to_string(cam);
  const fs::path calib_dir = find_kitti_raw_calib_dir(drive);
  if (calib_dir.empty())
    throw InputError(drive.string(), "calib_cam_to_cam.txt not found in the drive folder or its parents");
  const KittiCalibFile cam_to_cam = KittiCalibFile::load(calib_dir / "calib_cam_to_cam.txt");
  const std::string k = std::to_string(cam);
  const auto size = cam_to_cam.get("S_rect_0" + k, 2);
  seq->intrinsics_ = decompose_projection(cam_to_cam.matrix3x4("P_rect_0" + k),
                                          static_cast<int>(std::lround(size[0])),
                                          static_cast<int>(std::lround(size[1])), cam_to_cam.where())
                         .intrinsics;
  seq->scans_ = list_files(drive / "velodyne_points" / "data", {".bin"});
  require_nonempty(seq->scans_, drive / "velodyne_points" / "data", ".bin");
  seq->images_ = list_files(cam_folder(cam) / "data", {".png", ".jpg"});

  const fs::path velo_ts = drive / "velodyne_points" / "timestamps.txt";
  const fs::path cam_ts = cam_folder(cam) / "timestamps.txt";
  // timestamps.txt holds one line per frame number, and synced drives pair scan N with image N. A
  // file missing from data/ is a dropped frame: the others take their stamps by number, also when one
  // stream's timestamps.txt is missing and the other's is used for both.
  const auto lines = [](const fs::path& ts) {
    return fs::exists(ts) ? read_kitti_raw_timestamps(ts) : std::vector<std::int64_t>{};
  };
  std::vector<std::int64_t> velo_lines = lines(velo_ts), cam_lines = lines(cam_ts);
  fs::path velo_from = velo_ts, cam_from = cam_ts;
  if (velo_lines.empty() && !cam_lines.empty()) {
    velo_lines = cam_lines;
    velo_from = cam_ts;
    seq->info_.warnings.push_back(velo_ts.string() + " missing: LiDAR stamps taken from " + cam_ts.string());
  }
  if (cam_lines.empty() && !velo_lines.empty()) {
    cam_lines = velo_lines;
    cam_from = velo_ts;
    seq->info_.warnings.push_back(cam_ts.string() + " missing: camera stamps taken from " + velo_ts.string());
  }
  const auto pick = [&](const std::vector<std::int64_t>& all, const std::vector<fs::path>& files,
                        const fs::path& ts, const fs::path& dir, const std::string& what) {
    const auto numbers = frame_numbers(files);
    if (numbers && !numbers->empty()) {
      if (numbers->back() >= all.size())
        throw InputError(ts.string(), "has " + std::to_string(all.size()) + " stamps but " + what + " number " +
                                          std::to_string(numbers->back()) + " exists in " + dir.string() +
                                          " (expected one line per frame number)");
      std::vector<std::int64_t> out;
      for (const std::size_t n : *numbers) out.push_back(all[n]);
      if (numbers->size() != all.size())
        seq->info_.warnings.push_back(dir.string() + ": " + what + " numbers " + missing_numbers(*numbers, all.size()) +
                                      " missing: taken as dropped (stamps paired by number)");
      return out;
    }
    if (all.size() != files.size())
      throw InputError(ts.string(), "has " + std::to_string(all.size()) + " stamps but there are " +
                                        std::to_string(files.size()) + " " + what +
                                        "s whose names are not frame numbers (cannot pair them)");
    return all;
  };
  std::vector<std::int64_t> velo, camt;
  if (!velo_lines.empty())
    velo = pick(velo_lines, seq->scans_, velo_from, drive / "velodyne_points" / "data", "scan");
  if (!cam_lines.empty()) camt = pick(cam_lines, seq->images_, cam_from, cam_folder(cam) / "data", "image");
  if (velo.empty() || camt.empty()) {
    seq->info_.warnings.push_back("no timestamps.txt in " + drive.string() +
                                  ": using the nominal rate of " + format_rate(options.nominal_rate_hz) +
                                  " Hz (scan i starts at i/rate, frame i half a rotation later)");
  } else {
    const double period = median_period_s(velo, 1.0 / options.nominal_rate_hz);
    const auto half = static_cast<std::int64_t>(std::llround(period * 0.5e9));
    for (const auto t : velo) seq->scan_stamps_.push_back(t - half);
    seq->frame_stamps_ = camt;
  }
  seq->finish(cam_dir, options.nominal_rate_hz);
  emit_warnings(seq->info_, options);
  return seq;
}

}  // namespace galibr::drivers
