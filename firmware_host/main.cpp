// galibrd: the onboard daemon (see firmware_host/daemon.hpp and README "Onboard runtime").
//   galibrd --config FILE [--lidar udp:HOST:PORT --metadata FILE] [--camera v4l2:/dev/videoN | frames:DIR]
//           [--can socketcan:IFACE | gs_usb[:SERIAL] | log:FILE | udp:HOST:PORT] [--state-dir DIR]
//           [--exit-after-seconds S] [--exit-when-done] [--end-when-idle S] [--engine calibrator|scripted|idle]
// Exit codes: 0 clean shutdown, 2 bad configuration/arguments, 3 CAN backend unavailable,
// 4 sensor source unavailable.
#include "drivers/can/can_backend.hpp"
#include "drivers/can/can_layout.hpp"
#include "firmware_host/daemon.hpp"
#include "firmware_host/engine_factory.hpp"
#include "firmware_host/source_factory.hpp"

#include <CLI/CLI.hpp>
#include <opencv2/core/utility.hpp>

#include <sys/resource.h>

#include <atomic>
#include <csignal>
#include <iostream>

namespace {

std::atomic<bool> g_stop{false};

extern "C" void on_signal(int) { g_stop.store(true); }

void install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace galibr;
  CLI::App app{"galibrd: onboard LiDAR-camera calibration daemon"};
  std::string config_path, lidar_spec, metadata, camera_spec, can_spec, state_dir, engine_name = "calibrator";
  double exit_after = 0, end_when_idle = 0;
  bool exit_when_done = false;
  app.add_option("--config", config_path, "rig configuration YAML (config/*.yaml)")->required();
  app.add_option("--lidar", lidar_spec, "LiDAR source: udp:HOST:PORT (default: lidar.source of the config)");
  app.add_option("--metadata", metadata, "Ouster sensor metadata JSON (with --lidar udp:...)");
  app.add_option("--camera", camera_spec, "camera source: v4l2:/dev/videoN | frames:DIR");
  app.add_option("--can", can_spec, "CAN backend: socketcan:IFACE | gs_usb[:SERIAL] | log:FILE | udp:HOST:PORT");
  app.add_option("--state-dir", state_dir, "directory of the persisted calibration");
  app.add_option("--exit-after-seconds", exit_after, "stop after this many seconds (tests)")->check(CLI::NonNegativeNumber);
  app.add_flag("--exit-when-done", exit_when_done, "stop once the calibration has concluded");
  app.add_option("--end-when-idle", end_when_idle,
                 "replay (HIL): a sensor stream silent this many seconds after its first item has ended, and the "
                 "calibration concludes on the data it has (0 = live: streams never end)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--engine", engine_name, "calibrator (default) | scripted (test harness: canned result) | idle")
      ->check(CLI::IsMember({"calibrator", "scripted", "idle"}));
  CLI11_PARSE(app, argc, argv);
  install_signal_handlers();
  // No OpenCV worker pool: galibrd's threads are its stages, each with its own priority and CPU;
  // cv::parallel_for_ would otherwise start unmanaged workers (seen: one from the camera thread, with
  // its name and priority) that compete with the stages and allocate on first use.
  cv::setNumThreads(0);

  firmware::DaemonConfig config;
  try {
    config = firmware::load_daemon_config(config_path);
  } catch (const std::exception& e) {
    std::cerr << "galibrd: error: " << e.what() << "\n";
    return 2;
  }
  if (!lidar_spec.empty()) config.lidar_source = lidar_spec;
  if (!metadata.empty()) config.lidar_metadata = metadata;
  if (!camera_spec.empty()) config.camera_source = camera_spec;
  if (!can_spec.empty()) config.can_backend = can_spec;
  if (!state_dir.empty()) config.state_dir = state_dir;
  config.end_when_idle_ms = static_cast<int>(end_when_idle * 1000);
  // Sources are only used when given on the command line (the config's are defaults for docs and
  // systemd units which pass them explicitly).
  std::unique_ptr<firmware::LidarSource> lidar;
  std::unique_ptr<firmware::CameraSource> camera;
  try {
    if (!lidar_spec.empty())
      lidar = firmware::make_lidar_source(firmware::parse_lidar_spec(config.lidar_source, config.lidar_metadata, config.max_points));
    if (!camera_spec.empty())
      camera = firmware::make_camera_source(firmware::parse_camera_spec(
          config.camera_source, config.camera_width, config.camera_height, config.camera_fps, config.camera_gray));
  } catch (const std::invalid_argument& e) {
    std::cerr << "galibrd: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "galibrd: error: " << e.what() << "\n";
    return 4;
  }
  // Recorded frames (frames:DIR) carry stamps on the LiDAR clock already: never re-map them.
  if (camera_spec.rfind("frames:", 0) == 0 && config.estimate_clock_offset) {
    config.estimate_clock_offset = false;
    std::cerr << "galibrd: camera frames:DIR stamps are on the LiDAR clock; time_sync mode 'none' used\n";
  }
  // A source that knows its camera (a recording's camera.yaml) overrides the rig config's model:
  // the frames were taken with that camera. The frame slots take its image size.
  CameraIntrinsics intrinsics = config.intrinsics;
  if (camera && camera->intrinsics(&intrinsics)) {
    if (intrinsics.width != config.camera_width || intrinsics.height != config.camera_height ||
        intrinsics.fx != config.intrinsics.fx || intrinsics.fy != config.intrinsics.fy)
      std::cerr << "galibrd: camera model from the source (" << intrinsics.width << "x" << intrinsics.height
                << ", fx " << intrinsics.fx << ") replaces the config's (" << config.camera_width << "x"
                << config.camera_height << ", fx " << config.intrinsics.fx << ")\n";
    config.camera_width = intrinsics.width;
    config.camera_height = intrinsics.height;
  }

  std::unique_ptr<drivers::can::CanBus> bus;
  try {
    bus = drivers::can::open_can_backend(drivers::can::parse_can_backend(config.can_backend),
                                         {drivers::can::kCommandId}, config.can_bitrate);
  } catch (const std::invalid_argument& e) {
    std::cerr << "galibrd: error: --can: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "galibrd: error: CAN backend unavailable: " << e.what() << "\n";
    return 3;
  }

  std::unique_ptr<firmware::CalibrationEngine> engine = firmware::make_engine(engine_name, intrinsics, std::cerr);
  firmware::DaemonSummary summary;
  {
    firmware::Daemon daemon(config, std::move(bus), std::move(lidar), std::move(camera), std::move(engine), std::cerr);
    firmware::DaemonRunOptions options;
    options.exit_after_s = exit_after;
    options.exit_when_done = exit_when_done;
    summary = daemon.run(g_stop, options);
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  std::cerr << "galibrd: stopped in state " << summary.final_state << "; CAN cycles " << summary.can_ticks
            << ", frames sent " << summary.can_frames_sent << ", commands " << summary.commands_accepted << "; scans "
            << summary.scans << " (dropped " << summary.scans_dropped << ", front end " << summary.scans_processed
            << " processed, " << summary.frontend_mean_ms << " ms mean, " << summary.frontend_max_ms << " ms max, " << summary.samples_dropped << " samples dropped), frames " << summary.frames << " (dropped "
            << summary.frames_dropped << ")" << (summary.persisted ? "; result persisted" : "") << "\n";
  std::cerr << "galibrd: peak RSS " << static_cast<double>(usage.ru_maxrss) / 1024.0 << " MB\n";
  return 0;
}
