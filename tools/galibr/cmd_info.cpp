// `galibr info PATH`: summary of any supported input — a dataset folder (KITTI odometry, KITTI raw,
// recording), a result file, a truth file, a camera.yaml, or an Ouster pcap + metadata pair.
#include "core/geometry/se3.hpp"
#include "drivers/dataset.hpp"
#include "drivers/io/input_error.hpp"
#include "drivers/io/camera_info_yaml.hpp"
#include "drivers/io/result_file.hpp"
#include "drivers/ouster/ouster_pcap_source.hpp"
#include "drivers/recording/recording_lidar.hpp"
#include "drivers/truth.hpp"
#include "tools/galibr/command.hpp"

#include <cstdio>
#include <iostream>
#include <memory>

namespace galibr::tools {
namespace {
namespace fs = std::filesystem;

struct InfoArgs {
  std::string path;
  std::string metadata;
  int camera = -1;
  double rate = 10.0;
};

void print_transform(const char* name, const Isometry3& T) {
  const Vec3 rpy = geometry::rotation_to_rpy(T.linear()) * (180.0 / geometry::kPi);
  std::printf("%s: t = [%.4f %.4f %.4f] m, rpy = [%.3f %.3f %.3f] deg\n", name, T.translation().x(),
              T.translation().y(), T.translation().z(), rpy.x(), rpy.y(), rpy.z());
}

void print_intrinsics(const CameraIntrinsics& K) {
  std::printf("camera: %dx%d fx %.3f fy %.3f cx %.3f cy %.3f, distortion %s (%zu coefficients)\n", K.width,
              K.height, K.fx, K.fy, K.cx, K.cy, K.distortion_model.c_str(), K.distortion.size());
}

int info_sequence(const InfoArgs& a) {
  drivers::OpenOptions opt;
  opt.camera = a.camera;
  opt.nominal_rate_hz = a.rate;
  opt.quiet = true;
  auto seq = drivers::open_sequence(a.path, opt);
  const drivers::SequenceInfo& i = seq->info();
  std::printf("layout: %s\npath: %s\n", drivers::to_string(i.kind), i.path.c_str());
  std::printf("lidar: %s, %zu scans, %.3f Hz\n", i.lidar_model.c_str(), i.lidar_count, i.lidar_rate_hz);
  if (!i.profile.empty()) std::printf("profile: %s\n", i.profile.c_str());
  if (i.kind == drivers::DatasetKind::kRecording)
    std::printf("packets: %llu, lost: %llu\n", static_cast<unsigned long long>(i.packets),
                static_cast<unsigned long long>(i.packets_lost));
  std::printf("frames: %s, %zu frames, %.3f Hz\n", i.camera_name.c_str(), i.frame_count, i.camera_rate_hz);
  print_intrinsics(seq->intrinsics());
  if (i.frame_count > 0 && i.lidar_count > 0) {
    const double span = static_cast<double>(seq->lidar_stamp_ns(i.lidar_count - 1) - seq->lidar_stamp_ns(0)) * 1e-9;
    std::printf("timestamps: %s, LiDAR span %.3f s, first scan %lld ns, first frame %lld ns\n",
                i.nominal_timestamps ? "nominal (synthesised)" : "from files", span,
                static_cast<long long>(seq->lidar_stamp_ns(0)), static_cast<long long>(seq->frame_stamp_ns(0)));
  }
  std::printf("warnings: %zu\n", i.warnings.size());
  for (const auto& w : i.warnings) std::printf("  - %s\n", w.c_str());
  return 0;
}

// IMU packets of an Ouster pcap: sample count, rate, mean |accel| (≈ 9.81 m/s² when the sensor is
// level or still) and mean |gyro|, plus the first packet that failed to decode.
void print_imu_summary(const fs::path& pcap, const fs::path& meta) {
  drivers::ouster::OusterPcapSource src(pcap, meta);
  std::size_t n = 0;
  double accel = 0, gyro = 0;
  std::int64_t first = 0, last = 0;
  const auto take = [&] {
    for (const auto& s : src.take_imu_samples()) {
      if (n == 0) first = s.stamp_ns;
      last = s.stamp_ns;
      accel += s.accel_mps2.norm();
      gyro += s.gyro_radps.norm();
      ++n;
    }
  };
  while (src.next_frame()) take();
  take();
  const auto st = src.stats();
  std::printf("imu: %llu packets (%s), %zu samples", static_cast<unsigned long long>(st.imu_packets),
              src.info().udp_profile_imu.c_str(), n);
  if (n > 1 && last > first)
    std::printf(", %.1f Hz", static_cast<double>(n - 1) / (static_cast<double>(last - first) * 1e-9));
  if (n > 0) std::printf(", mean |accel| %.3f m/s^2, mean |gyro| %.4f rad/s", accel / n, gyro / n);
  std::printf("\n");
  if (st.imu_bad_packets > 0)
    std::printf("imu: %llu packets failed to decode; first: %s\n",
                static_cast<unsigned long long>(st.imu_bad_packets), src.imu_first_error().c_str());
}

int info_file(const InfoArgs& a) {
  const fs::path p = a.path;
  const std::string ext = p.extension().string();
  if (ext == ".pcap") {
    const fs::path meta = a.metadata.empty() ? p.parent_path() / (p.stem().string() + ".json") : fs::path(a.metadata);
    auto lidar = drivers::open_recording_lidar(p, fs::exists(meta) ? meta : p.parent_path() / "lidar.json");
    const auto& li = lidar->info();
    std::printf("pcap: %s\nsensor: %s, mode %s, profile %s\npackets: %llu (other %llu), frames: %zu, lost: %llu\n",
                p.string().c_str(), li.model.c_str(), li.mode.c_str(), li.profile.c_str(),
                static_cast<unsigned long long>(li.packets), static_cast<unsigned long long>(li.packets_other),
                lidar->stamps_ns().size(), static_cast<unsigned long long>(li.packets_lost));
    print_imu_summary(p, fs::exists(meta) ? meta : p.parent_path() / "lidar.json");
    return 0;
  }
  const std::string text_head = [&] {
    FILE* f = std::fopen(p.c_str(), "rb");
    if (!f) return std::string();
    char buf[4096];
    const std::size_t n = std::fread(buf, 1, sizeof buf, f);
    std::fclose(f);
    return std::string(buf, n);
  }();
  if (text_head.find("camera_matrix") != std::string::npos) {
    std::printf("camera_info: %s\n", p.string().c_str());
    print_intrinsics(drivers::read_camera_info_yaml(p));
    return 0;
  }
  if (text_head.find("status:") != std::string::npos) {
    const CalibrationResult r = drivers::read_result_file(p);
    std::printf("result: %s\nstatus: %s (%s)\nreason: %s\nstage: %s\n", p.string().c_str(), to_string(r.status),
                to_string(r.reason_code), r.reason.c_str(), r.stage.c_str());
    print_transform("T_camera_lidar", r.T_camera_lidar);
    if (r.has_init) print_transform("T_camera_lidar_init", r.T_camera_lidar_init);
    std::printf("frames used: lidar %d, camera %d\n", r.lidar_frames_used, r.camera_frames_used);
    return 0;
  }
  drivers::TruthOptions topt;
  topt.camera = a.camera;
  const drivers::Truth t = drivers::load_truth(p, topt);
  std::printf("truth: %s\n", t.source.c_str());
  print_transform("T_camera_lidar", t.T_camera_lidar);
  if (!t.preset.empty()) std::printf("preset: %s, seed %lld\n", t.preset.c_str(), static_cast<long long>(t.seed));
  std::printf("lidar poses: %zu, camera poses: %zu, ground samples: %zu\n", t.lidar_poses.size(),
              t.camera_poses.size(), t.ground.size());
  return 0;
}

int run_info(const InfoArgs& a) {
  if (fs::is_directory(a.path)) return info_sequence(a);
  if (!fs::exists(a.path)) throw drivers::InputError(a.path, "not found");
  return info_file(a);
}

const bool registered = register_command({"info", "Summarise a dataset, recording, pcap, result or truth file",
  [](CLI::App& app) {
    auto a = std::make_shared<InfoArgs>();
    app.add_option("path", a->path, "Dataset folder, .pcap (+ --metadata), result/truth/camera YAML")->required();
    app.add_option("--metadata", a->metadata, "Ouster metadata JSON for a .pcap (default: <stem>.json or lidar.json)");
    app.add_option("--camera", a->camera, "KITTI camera index (-1 = auto)");
    app.add_option("--rate", a->rate, "Nominal rate (Hz) for KITTI raw drives without timestamps");
    return [a] { return run_info(*a); };
  }});

}  // namespace
}  // namespace galibr::tools
