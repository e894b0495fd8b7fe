#pragma once
// A spinning LiDAR as a table of per-pixel rays (origin + unit direction in the LiDAR frame,
// [row][column] with column = measurement index in time order) plus timing. Column m is measured
// at stamp + column_offset_ns(m): every column is cast from the pose at its own time, so scans
// carry real motion distortion. Ranges are quantised to millimetres as the sensor reports them;
// a point is origin + range·direction in the LiDAR frame at its column's time.
#include "core/sim/motion.hpp"
#include "core/sim/texture.hpp"
#include "core/sim/world.hpp"
#include "core/types.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace galibr::sim {

struct LidarRays {
  int rows = 0, columns = 0;
  std::int64_t scan_period_ns = 100'000'000;
  std::vector<Vec3> origin;     // rows*columns, metres
  std::vector<Vec3> direction;  // rows*columns, unit
  std::size_t index(int row, int column) const { return static_cast<std::size_t>(row) * columns + column; }
  // Offset of column m's measurement time from the scan stamp (integer ns, as in packets).
  std::int64_t column_offset_ns(int m) const { return (static_cast<std::int64_t>(m) * scan_period_ns) / columns; }
};

struct LidarNoise {
  double range_sigma = 0.015;   // m (Gaussian)
  double dropout = 0.01;        // probability that a return is lost
  double min_range = 0.3;       // m
  double max_range = 60.0;      // m
  double max_incidence = 1.48;  // rad: grazing returns beyond this are lost
  double dark_dropout = 0.5;    // extra loss probability scaled by (1 - reflectivity)^4 at max range
};

// One simulated sweep: H x W range image (mm, 0 = no return) and intensity channels.
struct SimScan {
  int rows = 0, columns = 0;
  std::int64_t stamp_ns = 0;
  std::vector<std::uint32_t> range_mm;
  std::vector<std::uint8_t> reflectivity;   // 0..255
  std::vector<std::uint16_t> signal, near_ir;
  std::vector<std::int32_t> object;         // hit primitive (-1 terrain, -2 none): for tests
};

// Simulates the sweep stamped `stamp_ns`; times are converted to trajectory seconds as
// (ns - t0_ns)·1e-9. `seed` selects the noise stream (derive it per scan).
SimScan simulate_scan(const World& world, const Trajectory& trajectory, const LidarRays& rays,
                      const LidarNoise& noise, const Style& style, std::int64_t stamp_ns,
                      std::int64_t t0_ns, std::uint64_t seed);

// Point of pixel (row, column) with range r mm (metres, LiDAR frame at the column's time).
inline Vec3 lidar_point(const LidarRays& rays, int row, int column, std::uint32_t range_mm) {
  const std::size_t k = rays.index(row, column);
  return rays.origin[k] + (0.001 * range_mm) * rays.direction[k];
}

// Ouster-style beam intrinsics (as in the sensor's metadata) and the SDK's XYZ formula.
struct OusterBeams {
  std::string prod_line = "OS-0-128";
  int columns = 1024;
  double frames_per_second = 10;
  std::vector<double> altitude_deg;  // row 0 = top beam
  std::vector<double> azimuth_deg;
  double beam_origin_mm = 27.67;
  Mat4 lidar_to_sensor_mm = Mat4::Identity();
  std::vector<int> pixel_shift_by_row;
};
// An OS0-128-like sensor: 128 beams over +45..-45 deg, 4-beam azimuth stagger.
OusterBeams os0_128_beams(int columns = 1024, double fps = 10);
LidarRays ouster_rays(const OusterBeams& beams);
// A Velodyne HDL-64-like sensor: 64 beams linearly from +2 to -24.8 deg, spin clockwise seen from
// above, column 0 pointing backwards (azimuth pi) like a Velodyne scan's cut.
LidarRays hdl64_rays(int columns = 2048, double fps = 10);

}  // namespace galibr::sim
