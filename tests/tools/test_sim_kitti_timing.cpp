// The simulator's KITTI layout, read back by the KITTI reader, must give every LiDAR point and every
// image the instant the simulator cast or rendered it. A half-period slip here (LiDAR stamped 50 ms
// early against the images) once made a car run converge 30 cm off: on straight motion a time
// offset looks exactly like a lever arm.
#include "core/sim/lidar.hpp"
#include "core/sim/presets.hpp"
#include "core/sim/scenario.hpp"
#include "drivers/dataset.hpp"
#include "tests/test_support.hpp"
#include "tools/galibr/lib/sim_run.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

namespace {

void check_timing(const std::string& preset, std::uint64_t seed) {
  constexpr int kScans = 3;
  const auto dir = galibr::test::temp_dir("sim_kitti_timing_" + preset);
  galibr::tools::SimOptions opt;
  opt.preset = preset;
  opt.seed = seed;
  opt.frames = kScans;
  opt.out = dir;
  opt.recording = false;
  std::ostringstream log;
  galibr::tools::run_sim(opt, log);

  // The same scenario in-process: the stamps the simulator used.
  const auto s = galibr::sim::make_scenario(galibr::sim::make_preset(preset), seed, kScans);
  galibr::drivers::OpenOptions open;
  open.quiet = true;
  const auto seq = galibr::drivers::open_sequence(dir / "kitti", open);
  ASSERT_EQ(seq->info().lidar_count, static_cast<std::size_t>(kScans));
  ASSERT_EQ(seq->info().frame_count, static_cast<std::size_t>(kScans));

  // The reader's clock starts at the first times.txt line; the simulator's at t0 + its offset.
  const std::int64_t origin = s->scan_stamps_ns.front();
  // The reader derives each point's time from its azimuth. Ouster beams are staggered by up to
  // 4.2 deg and offset from the axis, so 5 deg of sweep is allowed; the staggered points at the rear
  // seam land at the other end of the sweep (the KITTI format keeps no column). The slip this test
  // guards against is half a period for every point.
  const double tolerance_s = 5.0 / 360.0 * 1e-9 * static_cast<double>(s->rays.scan_period_ns);
  for (std::size_t k = 0; k < kScans; ++k) {
    EXPECT_EQ(seq->frame_stamp_ns(k) + origin, s->image_stamps_ns[k]) << preset << " image " << k;
    const galibr::LidarScan scan = seq->lidar(k);
    const double start_s = 1e-9 * static_cast<double>(seq->lidar_stamp_ns(k) + origin - s->scan_stamps_ns[k]);
    // The file holds the valid returns column by column in time order, so the i-th point read is
    // the i-th valid (column, beam) of the same simulated scan, cast at its column's instant.
    const galibr::sim::SimScan sim_scan =
        galibr::sim::simulate_scan(s->world, s->trajectory, s->rays, s->preset.lidar_noise, s->preset.style,
                                   s->scan_stamps_ns[k], s->t0_ns, s->scan_seed(k));
    std::size_t i = 0, off = 0;
    std::vector<double> err_s;
    for (int m = 0; m < sim_scan.columns; ++m)
      for (int u = 0; u < sim_scan.rows; ++u) {
        if (sim_scan.range_mm[s->rays.index(u, m)] == 0) continue;
        ASSERT_LT(i, scan.points.size());
        const double cast_s = 1e-9 * static_cast<double>(s->rays.column_offset_ns(m));
        err_s.push_back(std::abs(start_s + scan.points[i].time_s - cast_s));
        if (err_s.back() > tolerance_s) ++off;
        ++i;
      }
    ASSERT_EQ(i, scan.points.size());
    std::nth_element(err_s.begin(), err_s.begin() + static_cast<std::ptrdiff_t>(err_s.size() / 2), err_s.end());
    EXPECT_LT(err_s[err_s.size() / 2], tolerance_s) << preset << " scan " << k << ": median point time off by "
                                                     << err_s[err_s.size() / 2] * 1e3 << " ms";
    EXPECT_LT(static_cast<double>(off), 0.02 * static_cast<double>(err_s.size()))
        << preset << " scan " << k << ": " << off << " of " << err_s.size() << " points off by more than 5 deg of sweep";
    EXPECT_LT(std::abs(start_s), 1e-6) << preset << " scan " << k << ": reader scan start " << start_s * 1e3
                                       << " ms from the simulated first column";
  }
}

TEST(SimKittiTiming, CarImagesAndLidarPointsCarryTheInstantsTheyWereMadeAt) { check_timing("car_urban", 2); }
TEST(SimKittiTiming, QuadrupedImagesAndLidarPointsCarryTheInstantsTheyWereMadeAt) {
  check_timing("quadruped_forest", 1);
}

}  // namespace
