#include "tests/drivers/test_udp_support.hpp"

#include "drivers/ouster/lidar_frame.hpp"

namespace galibr::test {

drivers::ouster::SensorInfo udp_test_info(int rows, int columns, drivers::ouster::LidarProfile profile) {
  drivers::ouster::SensorInfo info;
  info.prod_line = "OS-0-128";
  info.prod_sn = "992233445566";
  info.fw_rev = "v3.0.1";
  info.init_id = 4242;
  info.columns_per_frame = columns;
  info.columns_per_packet = 16;
  info.pixels_per_column = rows;
  info.column_window = {0, columns - 1};
  info.udp_profile_lidar = profile;
  info.lidar_mode = std::to_string(columns) + "x10";
  info.frames_per_second = 10;
  for (int r = 0; r < rows; ++r) {
    info.pixel_shift_by_row.push_back((r % 4) * 4 - 6);
    info.beam_altitude_angles.push_back(45.0 - 90.0 * r / (rows - 1));
    info.beam_azimuth_angles.push_back(0.0);
  }
  info.lidar_origin_to_beam_origin_mm = 27.67;
  info.beam_to_lidar_transform[3] = 27.67;
  return info;
}

std::vector<std::vector<std::uint8_t>> udp_test_packets(const drivers::ouster::SensorInfo& info, int frames,
                                                        std::uint32_t first_frame_id, std::int64_t t0_ns) {
  namespace ou = drivers::ouster;
  std::vector<std::vector<std::uint8_t>> out;
  ou::LidarFrame f = ou::make_frame(info);
  const int w = info.columns_per_frame, h = info.pixels_per_column;
  const std::int64_t frame_ns = static_cast<std::int64_t>(1e9 / info.frames_per_second);
  for (int k = 0; k < frames; ++k) {
    ou::clear_frame(f);
    f.frame_id = (first_frame_id + static_cast<std::uint32_t>(k)) & 0xFFFF;
    for (int m = 0; m < w; ++m) {
      f.timestamp[static_cast<std::size_t>(m)] =
          static_cast<std::uint64_t>(t0_ns + k * frame_ns + m * frame_ns / w);
      f.measurement_id[static_cast<std::size_t>(m)] = static_cast<std::uint16_t>(m);
    }
    for (int r = 0; r < h; r += 7)
      for (int m = 0; m < w; m += 5)
        f.range[static_cast<std::size_t>(r) * w + m] = 1000u + static_cast<std::uint32_t>(r * 10 + m);
    auto packets = ou::encode_lidar_packets(info, f);
    for (auto& p : packets) out.push_back(std::move(p));
  }
  return out;
}

}  // namespace galibr::test
