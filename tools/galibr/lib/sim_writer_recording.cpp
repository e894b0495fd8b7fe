#include "tools/galibr/lib/sim_writer_recording.hpp"

#include "drivers/io/camera_info_yaml.hpp"
#include "drivers/io/text_file.hpp"
#include "drivers/ouster/lidar_frame.hpp"
#include "drivers/ouster/lidar_packet_encoder.hpp"

#include <cstdio>

namespace galibr::tools {
namespace fs = std::filesystem;
namespace ouster = drivers::ouster;

ouster::SensorInfo sim_sensor_info(const sim::OusterBeams& beams) {
  ouster::SensorInfo info;
  info.prod_line = beams.prod_line;
  info.prod_sn = "992100000001";
  info.prod_pn = "840-102144-D";
  info.fw_rev = "v2.5.3";
  info.init_id = 7357;
  info.status = "RUNNING";
  info.columns_per_frame = beams.columns;
  info.columns_per_packet = 16;
  info.pixels_per_column = static_cast<int>(beams.altitude_deg.size());
  info.column_window = {0, beams.columns - 1};
  info.pixel_shift_by_row = beams.pixel_shift_by_row;
  info.udp_profile_lidar = ouster::LidarProfile::RNG19_RFL8_SIG16_NIR16;
  info.udp_profile_imu = "LEGACY";
  info.header_type = ouster::HeaderType::STANDARD;
  char mode[32];
  std::snprintf(mode, sizeof mode, "%dx%d", beams.columns, static_cast<int>(beams.frames_per_second + 0.5));
  info.lidar_mode = mode;
  info.frames_per_second = beams.frames_per_second;
  info.udp_dest = "169.254.10.2";
  info.beam_altitude_angles = beams.altitude_deg;
  info.beam_azimuth_angles = beams.azimuth_deg;
  info.lidar_origin_to_beam_origin_mm = beams.beam_origin_mm;
  info.beam_to_lidar_transform = ouster::kIdentity4;
  info.beam_to_lidar_transform[3] = beams.beam_origin_mm;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) info.lidar_to_sensor_transform[static_cast<std::size_t>(4 * r + c)] = beams.lidar_to_sensor_mm(r, c);
  info.imu_to_sensor_transform = {1, 0, 0, 6.253, 0, 1, 0, -11.775, 0, 0, 1, 7.645, 0, 0, 0, 1};
  return info;
}

sim::LidarRays rays_from_lut(const ouster::XyzLut& lut, std::int64_t scan_period_ns) {
  sim::LidarRays rays;
  rays.rows = lut.rows();
  rays.columns = lut.columns();
  rays.scan_period_ns = scan_period_ns;
  rays.origin.resize(static_cast<std::size_t>(rays.rows) * rays.columns);
  rays.direction.resize(rays.origin.size());
  for (int u = 0; u < rays.rows; ++u)
    for (int m = 0; m < rays.columns; ++m) {
      rays.origin[rays.index(u, m)] = lut.origin(u, m).cast<double>();
      rays.direction[rays.index(u, m)] = lut.direction(u, m).cast<double>().normalized();
    }
  return rays;
}

void write_recording_static(const fs::path& dir, const sim::Scenario& s, const ouster::SensorInfo& info) {
  fs::create_directories(dir / "frames");
  drivers::write_file_atomic(dir / "lidar.json", ouster::to_json(info));
  drivers::write_camera_info_yaml(dir / "camera.yaml", s.camera.intrinsics, "sim_color");
  std::string ts;
  char buf[32];
  for (std::int64_t ns : s.frame_stamps_ns) {
    std::snprintf(buf, sizeof buf, "%lld\n", static_cast<long long>(ns));
    ts += buf;
  }
  drivers::write_file_atomic(dir / "frames" / "timestamps.txt", ts);
}

RecordingWriter::RecordingWriter(const fs::path& dir, const sim::Scenario&, const ouster::SensorInfo& info)
    : dir_(dir), info_(info) {
  fs::create_directories(dir);
  pcap_ = std::make_unique<drivers::PcapWriter>(dir / "lidar.pcap");
}

void RecordingWriter::append_scan(std::size_t index, const sim::SimScan& scan) {
  ouster::LidarFrame frame = ouster::make_frame(info_);
  frame.frame_id = static_cast<std::uint32_t>(index & 0xFFFF);
  const int W = scan.columns, H = scan.rows;
  const std::int64_t period = static_cast<std::int64_t>(1e9 / info_.frames_per_second + 0.5);
  for (int m = 0; m < W; ++m) {
    frame.timestamp[static_cast<std::size_t>(m)] =
        static_cast<std::uint64_t>(scan.stamp_ns + (static_cast<std::int64_t>(m) * period) / W);
    frame.measurement_id[static_cast<std::size_t>(m)] = static_cast<std::uint16_t>(m);
    frame.status[static_cast<std::size_t>(m)] = 1;
  }
  for (int u = 0; u < H; ++u)
    for (int m = 0; m < W; ++m) {
      const std::size_t k = static_cast<std::size_t>(u) * W + m;
      frame.range[k] = scan.range_mm[k];
      frame.reflectivity[k] = scan.reflectivity[k];
      frame.signal[k] = scan.signal[k];
      frame.near_ir[k] = scan.near_ir[k];
    }
  const auto packets = ouster::encode_lidar_packets(info_, frame);
  const int cpp = info_.columns_per_packet;
  for (std::size_t p = 0; p < packets.size(); ++p) {
    // Capture time: just after the packet's last column was measured.
    const int last = std::min(W - 1, static_cast<int>(p + 1) * cpp - 1);
    const std::int64_t capture = static_cast<std::int64_t>(frame.timestamp[static_cast<std::size_t>(last)]) + 150'000;
    pcap_->write_udp(capture, 7502, static_cast<std::uint16_t>(info_.udp_port_lidar), packets[p]);
  }
}

void RecordingWriter::close() { pcap_->close(); }

}  // namespace galibr::tools
