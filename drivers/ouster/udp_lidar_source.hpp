#pragma once
// galibrd LiDAR source "udp:HOST:PORT" (factory hook of firmware_host/sources.hpp): the live
// Ouster UDP receiver feeding A's ScanAssembler; finished frames are converted into the daemon's
// preallocated scan slot in place (same result as to_lidar_scan, without allocating). Every valid
// packet advances the process-wide LiDAR clock (drivers/recording/frame_release.hpp) that
// releases recorded frames in hardware-in-the-loop replay.
#include "drivers/ouster/lidar_frame.hpp"
#include "drivers/ouster/scan_assembler.hpp"
#include "drivers/ouster/udp_receiver.hpp"
#include "drivers/ouster/xyz_lut.hpp"
#include "drivers/recording/frame_release.hpp"
#include "firmware_host/sources.hpp"

#include "drivers/ouster/scan_conversion.hpp"

#include <memory>
#include <optional>

namespace galibr::drivers {

std::unique_ptr<galibr::firmware::LidarSource> make_udp_lidar_source(const galibr::firmware::LidarSourceSpec& spec);

namespace ouster {

class UdpLidarSource final : public galibr::firmware::LidarSource, private PacketSink {
 public:
  UdpLidarSource(SensorInfo info, UdpReceiverConfig config, LidarClockFeed* clock = &lidar_clock_feed());
  std::string describe() const override;
  void open() override;
  galibr::firmware::PollResult poll(std::int64_t timeout_ns, galibr::LidarScan* scan,
                                    std::int64_t* host_arrival_ns) override;
  void close() override { receiver_.close(); }
  galibr::firmware::SourceCounters counters() const override;
  const OusterUdpReceiver& receiver() const { return receiver_; }
  std::uint64_t points_over_capacity() const { return over_capacity_; }

 private:
  void on_packet(const ReceivedPacket& packet) override;

  SensorInfo info_;
  OusterUdpReceiver receiver_;
  ScanAssembler assembler_;
  XyzLut lut_;
  LidarClockFeed* clock_;
  std::int64_t last_rx_ns_ = 0;
  std::uint64_t assembler_rejects_ = 0;
  std::uint64_t over_capacity_ = 0;
};

}  // namespace ouster
}  // namespace galibr::drivers
