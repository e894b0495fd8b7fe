#pragma once
// Replays the UDP datagrams of a pcap over a socket with their original inter-packet timing:
// datagram k is sent at start + (capture_k - capture_0) / rate, an ABSOLUTE CLOCK_MONOTONIC
// deadline (clock_nanosleep TIMER_ABSTIME), so sleep overshoot and send time never accumulate.
// Lidar packets (to the metadata's lidar port) go to `lidar_to`, IMU packets (to the IMU port) to
// lidar_to's address at `imu_port` when set; other datagrams are skipped and counted.
#include "drivers/net/udp_endpoint.hpp"

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>

namespace galibr::drivers::net {

struct ReplayProgress {
  std::uint64_t lidar_sent = 0, imu_sent = 0, skipped = 0, send_errors = 0, bytes = 0;
  std::int64_t elapsed_ns = 0;        // wall (monotonic) time since the first send
  std::int64_t capture_span_ns = 0;   // capture time covered so far
  std::int64_t max_lateness_ns = 0;   // worst send time after its deadline
};

struct ReplayConfig {
  Endpoint lidar_to;
  int imu_port = -1;                  // -1: IMU datagrams are not sent
  std::uint16_t lidar_port = 0;       // pcap destination port of lidar packets (0 = all datagrams)
  std::uint16_t imu_source_port = 0;  // pcap destination port of IMU packets (0 = none)
  double rate = 1.0;                  // 2 = twice as fast; <= 0 = as fast as possible
  std::int64_t progress_period_ns = 1'000'000'000;
  std::function<void(const ReplayProgress&)> progress;  // called about once per period
  const std::atomic<bool>* stop = nullptr;              // set to end early
  int sndbuf_bytes = 4 << 20;
};

// Throws InputError for an unreadable pcap. Returns the totals.
ReplayProgress replay_pcap(const std::filesystem::path& pcap, const ReplayConfig& config);

}  // namespace galibr::drivers::net
