#pragma once
// The onboard recording written by `galibr sim` for Ouster presets: real Ouster packets
// (drivers/ouster encoder, RNG19_RFL8_SIG16_NIR16) in an Ethernet/IPv4/UDP pcap, the metadata
// JSON, a ROS camera_info YAML and the camera frames with their LiDAR-clock timestamps.
#include "core/sim/lidar.hpp"
#include "core/sim/scenario.hpp"
#include "drivers/io/pcap_writer.hpp"
#include "drivers/ouster/sensor_info.hpp"
#include "drivers/ouster/xyz_lut.hpp"

#include <filesystem>
#include <memory>
#include <string>

namespace galibr::tools {

// Ouster metadata matching the simulated sensor (beam angles, shifts, transforms, mode).
drivers::ouster::SensorInfo sim_sensor_info(const sim::OusterBeams& beams);
// The simulator's ray table taken from the driver's XYZ LUT, so packets decode to its points.
sim::LidarRays rays_from_lut(const drivers::ouster::XyzLut& lut, std::int64_t scan_period_ns);

class RecordingWriter {
 public:
  RecordingWriter(const std::filesystem::path& dir, const sim::Scenario& scenario,
                  const drivers::ouster::SensorInfo& info);
  // Scans must be appended in order (frame_id = index).
  void append_scan(std::size_t index, const sim::SimScan& scan);
  void close();

 private:
  std::filesystem::path dir_;
  drivers::ouster::SensorInfo info_;
  std::unique_ptr<drivers::PcapWriter> pcap_;
};

void write_recording_static(const std::filesystem::path& dir, const sim::Scenario& scenario,
                            const drivers::ouster::SensorInfo& info);

}  // namespace galibr::tools
