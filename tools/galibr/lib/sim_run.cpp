#include "tools/galibr/lib/sim_run.hpp"

#include "core/sim/camera.hpp"
#include "core/sim/scenario.hpp"
#include "tools/galibr/lib/sim_parallel.hpp"
#include "tools/galibr/lib/sim_writer.hpp"
#include "drivers/io/text_file.hpp"

// The Ouster recording needs the drivers/ouster encoder + pcap writer; builds without them
// write the KITTI layout and the truth only.
#if __has_include("tools/galibr/lib/sim_writer_recording.hpp") && __has_include("drivers/io/pcap_writer.hpp")
#define GALIBR_SIM_RECORDING 1
#include "tools/galibr/lib/sim_writer_recording.hpp"
#else
#define GALIBR_SIM_RECORDING 0
#endif

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <mutex>
#include <ostream>

namespace galibr::tools {
namespace fs = std::filesystem;

namespace {

class Progress {
 public:
  Progress(std::ostream& out, std::size_t total) : out_(out), total_(total), start_(std::chrono::steady_clock::now()) {}
  double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  void tick(const char* what, std::size_t index, std::size_t count) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++done_;
    if (done_ % 10 == 0 || done_ == total_) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "sim: %s %zu/%zu (%zu/%zu jobs), %.1f s\n", what, index + 1, count, done_, total_,
                    elapsed());
      out_ << buf << std::flush;
    }
  }

 private:
  std::ostream& out_;
  std::size_t total_, done_ = 0;
  std::chrono::steady_clock::time_point start_;
  std::mutex mutex_;
};

std::string numbered(const char* fmt, std::size_t k) {
  char name[32];
  std::snprintf(name, sizeof name, fmt, k);
  return name;
}

}  // namespace

SimSummary run_sim(const SimOptions& opt, std::ostream& log) {
  sim::SimPreset preset = sim::make_preset(opt.preset);
  preset.motion.lidar_pitch = opt.lidar_pitch_deg * (3.14159265358979323846 / 180.0);
  preset.motion.lidar_roll = opt.lidar_roll_deg * (3.14159265358979323846 / 180.0);
  preset.mount.position += opt.camera_offset_m;
  auto scenario = sim::make_scenario(preset, opt.seed, opt.frames, opt.degradation);
  sim::Scenario& s = *scenario;
  const bool ouster = preset.lidar == sim::LidarKind::kOusterOs0_128;
#if GALIBR_SIM_RECORDING
  drivers::ouster::SensorInfo info;
  std::unique_ptr<drivers::ouster::XyzLut> lut;
  if (ouster) {
    info = sim_sensor_info(s.beams);
    lut = std::make_unique<drivers::ouster::XyzLut>(info);
    s.rays = rays_from_lut(*lut, s.rays.scan_period_ns);
  }
  const bool recording = opt.recording && ouster;
#else
  const bool recording = false;
  if (opt.recording && ouster) log << "sim: this build has no Ouster recording writer; writing KITTI + truth only\n";
#endif
  const fs::path kitti = opt.out / "kitti", rec = opt.out / "recording";
  fs::create_directories(opt.out);
  if (opt.kitti) write_kitti_static(kitti, s);
#if GALIBR_SIM_RECORDING
  if (recording) write_recording_static(rec, s, info);
#endif
  write_truth(opt.out, s);

  const std::size_t n_scans = s.scan_stamps_ns.size();
  const std::size_t n_images = opt.kitti ? s.image_stamps_ns.size() : 0;
  const std::size_t n_frames = recording ? s.frame_stamps_ns.size() : 0;
  Progress progress(log, n_scans + n_images + n_frames);
  const int threads = std::max(1, opt.threads);

  // Scans: simulated in parallel batches, appended to the pcap in order.
#if GALIBR_SIM_RECORDING
  std::unique_ptr<RecordingWriter> writer;
  if (recording) writer = std::make_unique<RecordingWriter>(rec, s, info);
  PointFn point_fn;
  if (lut) point_fn = [&lut](int u, int m, std::uint32_t r) { return lut->point(u, m, r); };
#else
  const PointFn point_fn;
#endif
  const std::size_t batch = static_cast<std::size_t>(4 * threads);
  for (std::size_t b0 = 0; b0 < n_scans; b0 += batch) {
    const std::size_t nb = std::min(batch, n_scans - b0);
    std::vector<sim::SimScan> scans(nb);
    parallel_for(static_cast<int>(nb), threads, [&](int i) {
      const std::size_t k = b0 + static_cast<std::size_t>(i);
      scans[static_cast<std::size_t>(i)] = sim::simulate_scan(s.world, s.trajectory, s.rays, preset.lidar_noise, preset.style,
                                                              s.scan_stamps_ns[k], s.t0_ns, s.scan_seed(k));
      if (opt.kitti) {
        const std::string bytes = kitti_scan_bytes(scans[static_cast<std::size_t>(i)], s.rays, point_fn);
        drivers::write_file_atomic(kitti / "velodyne" / numbered("%06zu.bin", k), bytes);
      }
      progress.tick("scan", k, n_scans);
    });
#if GALIBR_SIM_RECORDING
    if (writer)
      for (std::size_t i = 0; i < nb; ++i) writer->append_scan(b0 + i, scans[i]);
#endif
  }
#if GALIBR_SIM_RECORDING
  if (writer) writer->close();
#endif

  // Images: whole frames per job (rendered and written by the worker).
  const std::size_t n_jobs = n_images + n_frames;
  parallel_for(static_cast<int>(n_jobs), threads, [&](int j) {
    const auto k = static_cast<std::size_t>(j);
    const bool kitti_image = k < n_images;
    const std::size_t idx = kitti_image ? k : k - n_images;
    if (kitti_image && s.image_dropped[idx]) {  // a dropped frame: no file
      progress.tick("image (dropped)", idx, n_images);
      return;
    }
    const std::int64_t ns = kitti_image ? s.image_stamps_ns[idx] : s.frame_stamps_ns[idx];
    const double gain = sim::frame_gain(s.degradation, s.seed, kitti_image ? 0 : 1, idx);
    const cv::Mat image = sim::render(s.world, preset.style, s.camera, s.sim_T_camera_exposure(ns), gain,
                                      kitti_image ? s.image_seed(idx) : s.frame_seed(idx));
    write_png(kitti_image ? kitti / "image_2" / numbered("%06zu.png", idx) : rec / "frames" / numbered("%06zu.png", idx),
              image);
    progress.tick(kitti_image ? "image" : "frame", idx, kitti_image ? n_images : n_frames);
  });

  SimSummary summary;
  summary.scans = static_cast<int>(n_scans);
  summary.images = static_cast<int>(
      std::count(s.image_dropped.begin(), s.image_dropped.begin() + static_cast<std::ptrdiff_t>(n_images), false));
  summary.frames = static_cast<int>(n_frames);
  summary.seconds = progress.elapsed();
  return summary;
}

}  // namespace galibr::tools
