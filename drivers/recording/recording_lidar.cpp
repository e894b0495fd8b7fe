#include "drivers/recording/recording_lidar.hpp"

#include "drivers/io/input_error.hpp"
#include "drivers/ouster/ouster_pcap_source.hpp"

#include <cstdio>

namespace galibr::drivers {
namespace {

// Random access over a sequential source: an indexing pass at open records each scan's stamp;
// scan(i) continues the current pass when i is ahead of it, and restarts from the file start otherwise.
class OusterRecordingLidar final : public RecordingLidar {
 public:
  OusterRecordingLidar(std::filesystem::path pcap, std::filesystem::path json)
      : pcap_(std::move(pcap)), json_(std::move(json)) {
    ouster::OusterPcapSource src(pcap_, json_);
    while (auto scan = src.next_scan()) stamps_.push_back(scan->stamp_ns);
    const ouster::SensorInfo& s = src.info();
    const ouster::OusterPcapStats st = src.stats();
    info_.model = s.prod_line;
    info_.profile = ouster::to_string(s.udp_profile_lidar);
    info_.mode = s.lidar_mode;
    info_.rate_hz = s.frames_per_second;
    info_.packets = st.lidar_packets;
    info_.packets_lost = st.lost_packets;
    info_.packets_other = st.imu_packets + st.other_packets;
    for (std::size_t i = 1; i < stamps_.size(); ++i)
      if (stamps_[i] <= stamps_[i - 1])
        throw InputError(pcap_.string(), "scan " + std::to_string(i) + " is not later than scan " +
                                             std::to_string(i - 1) + " (timestamps must increase)");
  }
  const RecordingLidarInfo& info() const override { return info_; }
  const std::vector<std::int64_t>& stamps_ns() const override { return stamps_; }
  LidarScan scan(std::size_t i) override {
    if (i >= stamps_.size()) throw InputError(pcap_.string(), "scan " + std::to_string(i) + " out of range");
    if (!source_ || next_ > i) {
      source_ = std::make_unique<ouster::OusterPcapSource>(pcap_, json_);
      next_ = 0;
    }
    while (true) {
      auto s = source_->next_scan();
      if (!s) throw InputError(pcap_.string(), "changed while reading (scan " + std::to_string(i) + " vanished)");
      const std::size_t index = next_++;
      if (index == i) {
        s->frame_id = static_cast<std::uint32_t>(i);
        return std::move(*s);
      }
    }
  }

 private:
  std::filesystem::path pcap_, json_;
  RecordingLidarInfo info_;
  std::vector<std::int64_t> stamps_;
  std::unique_ptr<ouster::OusterPcapSource> source_;
  std::size_t next_ = 0;
};

}  // namespace

std::unique_ptr<RecordingLidar> open_recording_lidar(const std::filesystem::path& pcap,
                                                     const std::filesystem::path& metadata_json) {
  if (!std::filesystem::is_regular_file(pcap)) throw InputError(pcap.string(), "LiDAR capture not found");
  if (!std::filesystem::is_regular_file(metadata_json))
    throw InputError(metadata_json.string(), "Ouster metadata not found");
  return std::make_unique<OusterRecordingLidar>(pcap, metadata_json);
}

}  // namespace galibr::drivers
