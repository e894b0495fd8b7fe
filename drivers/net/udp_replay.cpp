#include "drivers/net/udp_replay.hpp"

#include "drivers/io/pcap_reader.hpp"
#include "drivers/net/udp_socket.hpp"
#include "rt/monotonic_time.hpp"

#include <algorithm>

namespace galibr::drivers::net {

ReplayProgress replay_pcap(const std::filesystem::path& pcap, const ReplayConfig& config) {
  PcapReader reader(pcap);
  UdpSocket tx = UdpSocket::sender(config.sndbuf_bytes);
  const Endpoint imu_to{config.lidar_to.address, static_cast<std::uint16_t>(config.imu_port < 0 ? 0 : config.imu_port)};
  ReplayProgress p;
  bool started = false;
  std::int64_t first_capture = 0, start = 0, next_progress = 0;
  while (auto d = reader.next()) {
    if (config.stop && config.stop->load(std::memory_order_relaxed)) break;
    const bool lidar = config.lidar_port == 0 || d->dst_port == config.lidar_port;
    const bool imu = !lidar && config.imu_source_port != 0 && d->dst_port == config.imu_source_port;
    if (!lidar && !(imu && config.imu_port >= 0)) {
      ++p.skipped;
      continue;
    }
    if (!started) {
      started = true;
      first_capture = d->capture_ns;
      start = rt::monotonic_ns();
      next_progress = start + config.progress_period_ns;
    }
    const std::int64_t span = std::max<std::int64_t>(0, d->capture_ns - first_capture);
    if (config.rate > 0) {
      const auto deadline = start + static_cast<std::int64_t>(static_cast<double>(span) / config.rate);
      rt::sleep_until_ns(deadline);
      p.max_lateness_ns = std::max(p.max_lateness_ns, rt::monotonic_ns() - deadline);
    }
    const bool ok = tx.send_to(lidar ? config.lidar_to : imu_to, d->payload.data(), d->payload.size());
    if (!ok) ++p.send_errors;
    else if (lidar) ++p.lidar_sent;
    else ++p.imu_sent;
    if (ok) p.bytes += d->payload.size();
    p.capture_span_ns = span;
    const std::int64_t now = rt::monotonic_ns();
    p.elapsed_ns = now - start;
    if (config.progress && now >= next_progress) {
      config.progress(p);
      next_progress = now + config.progress_period_ns;
    }
  }
  if (started) p.elapsed_ns = rt::monotonic_ns() - start;
  return p;
}

}  // namespace galibr::drivers::net
