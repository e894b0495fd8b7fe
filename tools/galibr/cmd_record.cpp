// `galibr record --lidar udp:HOST:PORT --metadata FILE --camera v4l2:/dev/videoN -o DIR [--seconds S]`
// writes an onboard recording: lidar.pcap (every valid lidar/IMU packet, A's pcap writer),
// lidar.json (copy of the metadata), camera.yaml (from --camera-info, or the source's own
// intrinsics), frames/%06d.png + frames/timestamps.txt on the LiDAR clock.
//
// Camera stamps -> LiDAR clock: V4L2 stamps are CLOCK_MONOTONIC (start of exposure as uvcvideo
// reports it). The LiDAR thread records, per packet, host CLOCK_MONOTONIC right after recvmmsg and
// the packet's column timestamp; the lower envelope of (host - sensor) over the last 8 s
// (drivers/ouster/udp_clock_offset.hpp) is the offset, and t_lidar = t_camera - offset. The floor
// of the network + IP-reassembly delay stays in the offset as a small bias (it makes camera
// frames look slightly early); the UVC transfer latency is not corrected. Frames that arrive before
// the first LiDAR packet (no offset yet) are skipped and counted. `frames:` sources already carry
// LiDAR-clock stamps and are written unchanged.
#include "drivers/io/camera_info_yaml.hpp"
#include "drivers/io/input_error.hpp"
#include "drivers/io/pcap_writer.hpp"
#include "drivers/io/png_encoder.hpp"
#include "drivers/net/udp_endpoint.hpp"
#include "drivers/ouster/udp_receiver.hpp"
#include "drivers/recording/frame_log.hpp"
#include "drivers/recording/frame_release.hpp"
#include "drivers/v4l2/camera_sources.hpp"
#include "rt/counter.hpp"
#include "rt/monotonic_time.hpp"
#include "tools/galibr/command.hpp"


#include <atomic>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>
#include <thread>

namespace {

namespace fs = std::filesystem;
namespace ou = galibr::drivers::ouster;
using galibr::drivers::InputError;

struct RecordOptions {
  std::string lidar, metadata, camera, camera_info, out;
  double seconds = 10;
  int width = 640, height = 480;
  double fps = 30;
};

std::atomic<bool> g_stop{false};

std::int64_t realtime_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000LL + ts.tv_nsec;
}

struct PcapSink : ou::PacketSink {
  galibr::drivers::PcapWriter* writer;
  std::uint16_t lidar_port, imu_port;
  void on_packet(const ou::ReceivedPacket& p) override {
    const std::uint16_t port = p.kind == ou::PacketKind::Lidar ? lidar_port : imu_port;
    writer->write_udp(realtime_ns(), port, port, {p.data, p.size});
    // The LiDAR clock releases the frames of a `frames:` camera source (re-recording a replay).
    if (p.kind == ou::PacketKind::Lidar && p.sensor_ns > 0) galibr::drivers::lidar_clock_feed().advance(p.sensor_ns);
  }
};

int run(const RecordOptions& o) {
  const fs::path out = o.out;
  fs::create_directories(out / "frames");
  const ou::SensorInfo info = ou::read_sensor_info(o.metadata);
  fs::copy_file(o.metadata, out / "lidar.json", fs::copy_options::overwrite_existing);
  const auto ep = galibr::drivers::net::parse_endpoint(o.lidar, "--lidar");
  ou::UdpReceiverConfig rc;
  rc.bind_host = galibr::drivers::net::ipv4_to_string(ep.address);
  rc.lidar_port = ep.port;
  rc.imu_port = info.udp_port_imu > 0 && info.udp_port_imu != ep.port ? info.udp_port_imu : -1;
  ou::OusterUdpReceiver rx(info, rc);
  rx.open();
  std::printf("record: lidar %s (SO_RCVBUF granted %d of %d B asked), imu port %d\n", o.lidar.c_str(),
              rx.granted_rcvbuf_bytes(), rx.requested_rcvbuf_bytes(), rx.imu_port());

  std::unique_ptr<galibr::firmware::CameraSource> camera;
  bool lidar_clock_stamps = false;
  if (!o.camera.empty() && o.camera != "none") {
    galibr::firmware::CameraSourceSpec spec;
    const auto colon = o.camera.find(':');
    if (colon == std::string::npos) throw InputError("--camera", "expected v4l2:/dev/videoN or frames:DIR");
    spec.scheme = o.camera.substr(0, colon);
    spec.location = o.camera.substr(colon + 1);
    spec.width = o.width;
    spec.height = o.height;
    spec.fps = o.fps;
    spec.gray = false;
    lidar_clock_stamps = spec.scheme == "frames";
    camera = galibr::drivers::make_camera_source(spec);
    camera->open();
    galibr::CameraIntrinsics k;
    if (!o.camera_info.empty()) k = galibr::drivers::read_camera_info_yaml(o.camera_info);
    else if (!camera->intrinsics(&k))
      throw InputError("--camera-info", "needed: the camera source does not know its intrinsics");
    galibr::drivers::write_camera_info_yaml(out / "camera.yaml", k, "camera");
    std::printf("record: camera %s\n", camera->describe().c_str());
  }

  galibr::drivers::PcapWriter writer(out / "lidar.pcap");
  PcapSink sink;
  sink.writer = &writer;
  sink.lidar_port = static_cast<std::uint16_t>(info.udp_port_lidar > 0 ? info.udp_port_lidar : ep.port);
  sink.imu_port = static_cast<std::uint16_t>(info.udp_port_imu > 0 ? info.udp_port_imu : 7503);
  galibr::rt::Gauge offset;
  std::atomic<bool> offset_valid{false};
  std::thread lidar([&] {
    while (!g_stop.load()) {
      rx.poll(50'000'000, sink);
      if (rx.clock_offset().valid()) {
        offset.set(rx.clock_offset().offset_ns());
        offset_valid = true;
      }
    }
  });

  std::signal(SIGINT, [](int) { g_stop = true; });
  std::signal(SIGTERM, [](int) { g_stop = true; });
  const std::int64_t end = galibr::rt::monotonic_ns() + static_cast<std::int64_t>(o.seconds * 1e9);
  std::vector<std::int64_t> stamps;
  std::uint64_t before_lidar = 0, not_increasing = 0;
  galibr::CameraFrame frame;
  frame.image.create(o.height, o.width, CV_8UC3);
  while (!g_stop.load() && galibr::rt::monotonic_ns() < end) {
    if (!camera) {
      galibr::rt::sleep_until_ns(std::min(end, galibr::rt::monotonic_ns() + 100'000'000));
      continue;
    }
    std::int64_t arrival = 0;
    const auto r = camera->poll(100'000'000, &frame, &arrival);
    if (r == galibr::firmware::PollResult::kEnd) {  // a finite source (frames:); the LiDAR goes on
      camera.reset();
      continue;
    }
    if (r != galibr::firmware::PollResult::kData) continue;
    std::int64_t t = frame.stamp_ns;
    if (!lidar_clock_stamps) {
      if (!offset_valid) {
        ++before_lidar;
        continue;
      }
      t -= offset.get();
    }
    if (!stamps.empty() && t <= stamps.back()) {
      ++not_increasing;
      continue;
    }
    galibr::drivers::write_png_file(out / "frames" / galibr::drivers::frame_file_name(stamps.size()), frame.image);
    stamps.push_back(t);
  }
  g_stop = true;
  lidar.join();
  writer.close();
  std::ofstream(out / "frames" / "timestamps.txt") << galibr::drivers::format_ns_stamps(stamps);
  const auto s = rx.stats();
  std::printf("record: %llu lidar + %llu imu packets, lost %llu, bad %llu, wrong source %llu; %zu frames "
              "(%llu before the first LiDAR packet, %llu not increasing); offset host-lidar %.3f ms -> %s\n",
              static_cast<unsigned long long>(s.lidar_packets), static_cast<unsigned long long>(s.imu_packets),
              static_cast<unsigned long long>(s.lost_packets), static_cast<unsigned long long>(s.bad_packets()),
              static_cast<unsigned long long>(s.wrong_source), stamps.size(),
              static_cast<unsigned long long>(before_lidar), static_cast<unsigned long long>(not_increasing),
              offset.get() * 1e-6, out.string().c_str());
  return s.lidar_packets > 0 ? 0 : 1;
}

const bool registered = galibr::tools::register_command(
    {"record", "record live Ouster UDP + camera into the onboard recording format", [](CLI::App& app) {
       auto o = std::make_shared<RecordOptions>();
       app.add_option("--lidar", o->lidar, "udp:HOST:PORT to bind (e.g. udp:0.0.0.0:7502)")->required();
       app.add_option("--metadata", o->metadata, "the sensor's metadata JSON (copied to lidar.json)")->required();
       app.add_option("--camera", o->camera, "v4l2:/dev/videoN[@mjpeg] | frames:DIR | none");
       app.add_option("--camera-info", o->camera_info, "ROS camera_info YAML written as camera.yaml");
       app.add_option("-o,--out", o->out, "recording directory to write")->required();
       app.add_option("--seconds", o->seconds, "stop after this many seconds (or Ctrl-C)");
       app.add_option("--width", o->width, "camera width");
       app.add_option("--height", o->height, "camera height");
       app.add_option("--fps", o->fps, "camera frame rate");
       return [o] { return run(*o); };
     }});

}  // namespace
