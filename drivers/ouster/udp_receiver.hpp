#pragma once
// Live Ouster UDP receiver: binds the lidar (and optionally IMU) port, sizes SO_RCVBUF, receives
// in batches with recvmmsg into preallocated buffers, filters by source address, validates each
// datagram against the metadata (size per profile via PacketFormat, packet type, init_id and
// prod_sn), tracks frame ids / measurement ids to count lost packets, estimates the LiDAR-clock
// to host-monotonic offset, and hands every valid packet to a sink (a callback into the scan
// assembler, or a copy into an rt ring). Nothing is allocated in poll() after open(); bad packets
// are counted, never thrown.
#include "drivers/net/udp_batch_receiver.hpp"
#include "drivers/net/udp_socket.hpp"
#include "drivers/ouster/packet_format.hpp"
#include "drivers/ouster/sensor_info.hpp"
#include "drivers/ouster/udp_clock_offset.hpp"
#include "drivers/ouster/udp_loss_tracker.hpp"
#include "rt/counter.hpp"

#include <cstddef>
#include <cstdint>
#include <string>

namespace galibr::drivers::ouster {

struct UdpReceiverConfig {
  std::string bind_host = "0.0.0.0";
  int lidar_port = 7502;     // 0 = any free port (tests; see lidar_port())
  int imu_port = -1;         // -1 = no IMU socket, 0 = any free port
  std::string sensor_host;   // "" = accept any source address, else only this IPv4 address
  int rcvbuf_bytes = 16 << 20;  // asked; the kernel caps it at net.core.rmem_max (see granted)
  int batch = 32;            // datagrams per recvmmsg
  bool check_init_id = true;   // when the metadata knows it (initialization_id != 0)
  bool check_prod_sn = true;   // when the metadata knows it
};

enum class PacketKind { Lidar, Imu };

struct ReceivedPacket {
  PacketKind kind = PacketKind::Lidar;
  const std::uint8_t* data = nullptr;  // valid only during the sink call
  std::size_t size = 0;
  std::int64_t host_rx_ns = 0;     // CLOCK_MONOTONIC right after the batch was received
  std::uint32_t frame_id = 0;      // lidar only
  std::int64_t sensor_ns = 0;      // lidar: first valid column's timestamp (0 if none)
};

class PacketSink {
 public:
  virtual ~PacketSink() = default;
  virtual void on_packet(const ReceivedPacket& packet) = 0;
};

struct UdpReceiverStats {
  std::uint64_t datagrams = 0;        // everything received on both sockets
  std::uint64_t lidar_packets = 0;    // valid lidar packets delivered
  std::uint64_t imu_packets = 0;      // valid IMU packets delivered
  std::uint64_t size_errors = 0;      // wrong size for the profile
  std::uint64_t type_errors = 0;      // wrong packet_type in the header
  std::uint64_t init_id_mismatch = 0;
  std::uint64_t prod_sn_mismatch = 0;
  std::uint64_t wrong_source = 0;     // from an address other than sensor_host
  std::uint64_t lost_packets = 0;     // from frame-id / measurement-id gaps
  std::uint64_t out_of_order = 0;     // duplicates / late packets (delivered, not lost)
  std::uint64_t frames = 0;           // frame ids spanned
  std::uint64_t resyncs = 0;          // frame-id jumps too large to be loss (restart)
  std::uint64_t socket_errors = 0;
  std::uint64_t bad_packets() const {
    return size_errors + type_errors + init_id_mismatch + prod_sn_mismatch;
  }
};

class OusterUdpReceiver {
 public:
  OusterUdpReceiver(const SensorInfo& info, UdpReceiverConfig config);

  // Binds the sockets and preallocates everything. Throws InputError (address, port in use ...).
  void open();
  void close();
  bool is_open() const { return lidar_.is_open(); }

  // Waits at most timeout_ns for datagrams on the sockets, then drains one batch per socket:
  // validates and delivers each valid packet to `sink`. Returns the packets delivered.
  int poll(std::int64_t timeout_ns, PacketSink& sink);

  UdpReceiverStats stats() const;
  const PacketFormat& format() const { return format_; }
  const UdpClockOffset& clock_offset() const { return clock_; }
  int lidar_port() const { return lidar_port_; }
  int imu_port() const { return imu_port_; }
  int requested_rcvbuf_bytes() const { return config_.rcvbuf_bytes; }
  int granted_rcvbuf_bytes() const { return lidar_.granted_rcvbuf_bytes(); }
  std::size_t imu_packet_bytes() const { return imu_bytes_; }

 private:
  void handle_lidar(const net::ReceivedDatagram& d, std::int64_t rx_ns, PacketSink& sink, int& delivered);
  void handle_imu(const net::ReceivedDatagram& d, std::int64_t rx_ns, PacketSink& sink, int& delivered);
  bool source_ok(const net::ReceivedDatagram& d);

  SensorInfo info_;
  UdpReceiverConfig config_;
  PacketFormat format_;
  std::uint32_t expected_init_id_ = 0;
  std::uint64_t expected_sn_ = 0;
  bool filter_source_ = false;
  std::uint32_t sensor_addr_ = 0;
  std::size_t imu_bytes_ = 0;
  net::UdpSocket lidar_, imu_;
  int lidar_port_ = 0, imu_port_ = 0;
  net::UdpBatchReceiver batch_;
  UdpLossTracker loss_;
  UdpClockOffset clock_;
  rt::Counter datagrams_, lidar_ok_, imu_ok_, size_errors_, type_errors_, init_mismatch_, sn_mismatch_,
      wrong_source_, lost_, out_of_order_, frames_, resyncs_, socket_errors_;
};

}  // namespace galibr::drivers::ouster
