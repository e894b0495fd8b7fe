#pragma once
// Reads an Ouster pcap + its metadata JSON and yields assembled frames / core LidarScans one at
// a time (for `galibr info`, the recording reader, replay). Lidar packets are the UDP datagrams
// to the metadata's lidar port (any port when it is 0); when lidar and IMU share a port they are
// told apart by size. Bad packets on the lidar port throw InputError naming file and packet.
#include "core/types.hpp"
#include "drivers/io/pcap_reader.hpp"
#include "drivers/ouster/imu_packet.hpp"
#include "drivers/ouster/lidar_frame.hpp"
#include "drivers/ouster/scan_assembler.hpp"
#include "drivers/ouster/scan_conversion.hpp"
#include "drivers/ouster/sensor_info.hpp"
#include "drivers/ouster/xyz_lut.hpp"

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace galibr::drivers::ouster {

struct OusterPcapSourceConfig {
  AssemblerConfig assembler;
  PcapReaderConfig pcap;
  ScanConversionConfig conversion;
};

struct OusterPcapStats {
  std::uint64_t udp_packets = 0;    // datagrams read from the pcap
  std::uint64_t lidar_packets = 0;  // accepted lidar packets
  std::uint64_t imu_packets = 0;
  std::uint64_t imu_samples = 0;         // decoded IMU measurements
  std::uint64_t imu_bad_packets = 0;     // IMU packets that failed to decode (see imu_first_error)
  std::uint64_t other_packets = 0;  // other ports
  std::uint64_t late_packets = 0;   // lidar packets of an already finished frame (dropped)
  std::uint64_t lost_packets = 0;   // lidar packets missing from emitted frames
  std::uint64_t frames = 0;         // frames emitted
  std::uint64_t fragments = 0;      // IPv4 fragments seen
  std::uint64_t fragments_reassembled = 0;  // datagrams rebuilt
  std::uint64_t fragments_discarded = 0;    // stale / expired / duplicate fragments
};

class OusterPcapSource {
 public:
  OusterPcapSource(const std::filesystem::path& pcap, const std::filesystem::path& metadata,
                   OusterPcapSourceConfig config = {});
  OusterPcapSource(const std::filesystem::path& pcap, SensorInfo info, OusterPcapSourceConfig config = {});

  // Next frame in capture order (the last, possibly incomplete, one at the end), or nullopt.
  std::optional<LidarFrame> next_frame();
  // next_frame() converted with the source's XyzLut (points in the sensor frame).
  std::optional<galibr::LidarScan> next_scan();

  const SensorInfo& info() const { return info_; }
  const XyzLut& lut() const { return lut_; }
  OusterPcapStats stats() const;
  // IMU samples decoded since the last call, in capture order (the calibrator does not use them;
  // `galibr info` and health checks do). The first IMU decode error, with its packet, or "".
  static constexpr std::size_t kMaxPendingImuSamples = 1 << 16;  // ~11 min at 100 Hz; later ones are counted only
  std::vector<ImuSample> take_imu_samples() { return std::exchange(imu_samples_, {}); }
  const std::string& imu_first_error() const { return imu_first_error_; }

 private:
  void pump();  // reads datagrams until a frame is ready or the file ends

  SensorInfo info_;
  OusterPcapSourceConfig config_;
  PcapReader reader_;
  ScanAssembler assembler_;
  XyzLut lut_;
  ImuPacketDecoder imu_decoder_;
  std::vector<ImuSample> imu_samples_;
  std::vector<ImuSample> imu_scratch_;
  std::string imu_first_error_;
  std::uint64_t imu_decoded_ = 0, imu_bad_ = 0;
  std::string source_;
  std::uint64_t udp_ = 0, lidar_ = 0, imu_ = 0, other_ = 0, emitted_ = 0, lost_ = 0;
  bool eof_ = false;
};

}  // namespace galibr::drivers::ouster
