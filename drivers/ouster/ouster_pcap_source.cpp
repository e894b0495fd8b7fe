#include "drivers/ouster/ouster_pcap_source.hpp"

namespace galibr::drivers::ouster {

OusterPcapSource::OusterPcapSource(const std::filesystem::path& pcap, const std::filesystem::path& metadata,
                                   OusterPcapSourceConfig config)
    : OusterPcapSource(pcap, read_sensor_info(metadata), config) {}

OusterPcapSource::OusterPcapSource(const std::filesystem::path& pcap, SensorInfo info, OusterPcapSourceConfig config)
    : info_(std::move(info)),
      config_(config),
      reader_(pcap, config.pcap),
      assembler_(info_, config.assembler),
      lut_(info_),
      imu_decoder_(info_),
      imu_scratch_(imu_decoder_.samples_per_packet()),
      source_(pcap.string()) {}

void OusterPcapSource::pump() {
  const std::size_t lidar_size = assembler_.format().packet_bytes();
  const int lidar_port = info_.udp_port_lidar, imu_port = info_.udp_port_imu;
  while (!eof_) {
    std::optional<UdpDatagram> d = reader_.next();
    if (!d) {
      eof_ = true;
      assembler_.flush();
      return;
    }
    ++udp_;
    const bool shared = lidar_port == imu_port;
    const bool imu = d->dst_port == imu_port && (!shared || d->payload.size() != lidar_size);
    const bool lidar = !imu && (lidar_port == 0 ? d->payload.size() == lidar_size : d->dst_port == lidar_port);
    if (imu) {
      ++imu_;
      const char* error = nullptr;
      const int n = imu_decoder_.decode(d->payload.data(), d->payload.size(), imu_scratch_, &error);
      if (n < 0) {
        if (imu_bad_++ == 0)
          imu_first_error_ = source_ + ": UDP datagram " + std::to_string(udp_) + " (IMU port " +
                             std::to_string(d->dst_port) + ", " + std::to_string(d->payload.size()) +
                             " bytes): " + error;
        continue;
      }
      // Pending samples are bounded: readers that never take them (the calibrator) do not grow.
      if (imu_samples_.size() + static_cast<std::size_t>(n) <= kMaxPendingImuSamples)
        imu_samples_.insert(imu_samples_.end(), imu_scratch_.begin(), imu_scratch_.begin() + n);
      imu_decoded_ += static_cast<std::uint64_t>(n);
      continue;
    }
    if (!lidar) {
      ++other_;
      continue;
    }
    assembler_.add_packet(d->payload, source_, lidar_);
    ++lidar_;
    if (assembler_.stats().frames > emitted_) return;
  }
}

std::optional<LidarFrame> OusterPcapSource::next_frame() {
  for (;;) {
    if (auto f = assembler_.take_frame()) {
      ++emitted_;
      lost_ += f->missing_packets();
      return f;
    }
    if (eof_) return std::nullopt;
    pump();
  }
}

std::optional<galibr::LidarScan> OusterPcapSource::next_scan() {
  std::optional<LidarFrame> f = next_frame();
  if (!f) return std::nullopt;
  galibr::LidarScan scan = to_lidar_scan(*f, info_, lut_, config_.conversion);
  assembler_.recycle(std::move(*f));
  return scan;
}

OusterPcapStats OusterPcapSource::stats() const {
  OusterPcapStats s;
  s.udp_packets = udp_;
  s.lidar_packets = assembler_.stats().packets;
  s.imu_packets = imu_;
  s.imu_samples = imu_decoded_;
  s.imu_bad_packets = imu_bad_;
  s.other_packets = other_;
  s.late_packets = assembler_.stats().late_packets;
  s.lost_packets = lost_;
  s.frames = emitted_;
  s.fragments = reader_.stats().fragments;
  s.fragments_reassembled = reader_.stats().reassembled;
  s.fragments_discarded = reader_.stats().discarded_fragments;
  return s;
}

}  // namespace galibr::drivers::ouster
