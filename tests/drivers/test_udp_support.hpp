#pragma once
// Synthetic Ouster metadata and packets for the UDP receiver tests (A's encoder makes the bytes).
#include "drivers/ouster/lidar_packet_encoder.hpp"
#include "drivers/ouster/sensor_info.hpp"

#include <cstdint>
#include <vector>

namespace galibr::test {

// OS0-128-like metadata: H = rows, W = columns, 16 columns per packet, RNG19 single profile,
// initialization_id 4242, serial 992233445566.
drivers::ouster::SensorInfo udp_test_info(int rows = 128, int columns = 1024,
                                          drivers::ouster::LidarProfile profile =
                                              drivers::ouster::LidarProfile::RNG19_RFL8_SIG16_NIR16);

// The packets of `frames` consecutive frames (frame ids first_frame_id, +1, ...), 10 Hz column
// timestamps starting at t0_ns, a few non-zero ranges.
std::vector<std::vector<std::uint8_t>> udp_test_packets(const drivers::ouster::SensorInfo& info, int frames,
                                                        std::uint32_t first_frame_id = 1,
                                                        std::int64_t t0_ns = 1'000'000'000);

}  // namespace galibr::test
