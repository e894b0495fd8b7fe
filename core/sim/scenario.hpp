#pragma once
// One simulated sequence, fully determined by (preset, seed, frames): the world, the trajectory,
// the rig (LiDAR rays, camera, true extrinsic) and every timestamp. Pure data + pure functions;
// the tools layer renders and writes it (and may split the work across threads).
//
// Timeline (int64 ns on the LiDAR clock): scan k is stamped t0 + k·period (first column's time);
// the KITTI-layout image k is triggered at the scan stamp; the recording camera runs at its own
// rate with a random phase. Trajectory time t (s) = (ns - t0)·1e-9. World frame for all outputs:
// the LiDAR frame at scan 0 (poses are written relative to it).
#include "core/sim/camera.hpp"
#include "core/sim/degradation.hpp"
#include "core/sim/lidar.hpp"
#include "core/sim/motion.hpp"
#include "core/sim/presets.hpp"
#include "core/sim/world.hpp"
#include "core/types.hpp"

#include <cstdint>
#include <memory>
#include <vector>

namespace galibr::sim {

struct Scenario {
  SimPreset preset;
  std::uint64_t seed = 0;
  std::int64_t t0_ns = 10'000'000'000;
  std::vector<std::int64_t> scan_stamps_ns;   // first column of each scan (at the rear)
  std::vector<std::int64_t> image_stamps_ns;  // KITTI layout, one per scan: scan stamp + period/2 (LiDAR facing forward)
  std::vector<std::int64_t> frame_stamps_ns;  // recording camera (dropped frames are left out)
  std::vector<bool> image_dropped;            // per KITTI image: dropped (no image_2 file)
  Degradation degradation;
  World world;
  Trajectory trajectory;  // points into world.terrain(): Scenario is neither copied nor moved
  LidarRays rays;
  OusterBeams beams;      // Ouster presets
  CameraModel camera;
  Isometry3 T_camera_lidar = Isometry3::Identity();
  Isometry3 T_origin = Isometry3::Identity();  // T_sim_lidar at scan 0 (sim = internal world)

  Scenario() = default;
  Scenario(const Scenario&) = delete;
  Scenario& operator=(const Scenario&) = delete;

  double seconds(std::int64_t ns) const { return static_cast<double>(ns - t0_ns) * 1e-9; }
  // Internal world frame (what the ray caster uses).
  Isometry3 sim_T_lidar(std::int64_t ns) const { return trajectory.pose(seconds(ns)); }
  Isometry3 sim_T_camera(std::int64_t ns) const { return sim_T_lidar(ns) * T_camera_lidar_at(ns).inverse(); }
  // The true extrinsic at `ns`: T_camera_lidar, or after a bump the bumped one.
  Isometry3 T_camera_lidar_at(std::int64_t ns) const;
  bool bumped_at(std::int64_t ns) const { return degradation.bumps() && seconds(ns) >= degradation.bump_time_s; }
  // Camera poses (internal world) over the exposure of the frame stamped `ns` (one without blur),
  // exposed at ns + degradation.camera_time_offset_s.
  std::vector<Isometry3> sim_T_camera_exposure(std::int64_t ns) const;
  // Output world frame (LiDAR frame at scan 0).
  Isometry3 T_world_lidar(std::int64_t ns) const { return T_origin.inverse() * sim_T_lidar(ns); }
  Isometry3 T_world_camera(std::int64_t ns) const { return T_origin.inverse() * sim_T_camera(ns); }

  std::uint64_t scan_seed(std::size_t k) const;
  std::uint64_t image_seed(std::size_t k) const;
  std::uint64_t frame_seed(std::size_t k) const;
};

// frames <= 0: the preset's default. `degradation` must pass validate() (else std::invalid_argument).
std::unique_ptr<Scenario> make_scenario(const SimPreset& preset, std::uint64_t seed, int frames,
                                        const Degradation& degradation = {});

}  // namespace galibr::sim
