// Ground window: holds on flat straight motion, stays open with the right reason otherwise.
#include "core/geometry/se3.hpp"
#include "core/gpinit/ground_window.hpp"
#include "core/gpinit/lidar_frontend.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace galibr {
namespace {

using geometry::deg2rad;
using gpinit::GroundSample;
using gpinit::GroundWindow;
using gpinit::WindowReason;

// A sensor mounted with roll/pitch (rad) at height h driving along world x on flat ground z = 0.
struct Rig {
  double roll = deg2rad(1.5), pitch = deg2rad(-3.0), yaw = deg2rad(4.0), height = 0.8;
  Mat3 R_body_sensor() const { return geometry::rpy_to_rotation(Vec3(roll, pitch, yaw)); }
};

GroundSample sample_at(const Rig& rig, double x, double t, std::mt19937* rng = nullptr, double noise_deg = 0.0,
                       double noise_h = 0.0) {
  GroundSample s;
  s.stamp_ns = static_cast<std::int64_t>(t * 1e9);
  s.R_world_sensor = rig.R_body_sensor();
  s.p_world_sensor = Vec3(x, 0, rig.height);
  s.has_ground = true;
  Vec3 n = s.R_world_sensor.transpose() * Vec3::UnitZ();
  double h = rig.height;
  if (rng) {
    std::normal_distribution<double> g(0, 1);
    n = (n + deg2rad(noise_deg) * Vec3(g(*rng), g(*rng), g(*rng))).normalized();
    h += noise_h * g(*rng);
  }
  s.normal = n;
  s.offset = h;
  return s;
}

TEST(GroundWindow, HoldsOnFlatStraightMotionAndRecoversThePose) {
  Rig rig;
  GroundWindow w;
  std::mt19937 rng(1);
  gpinit::GroundWindowStatus st;
  for (int k = 0; k < 30; ++k) st = w.add(sample_at(rig, 0.1 * k, 0.1 * k, &rng, 0.1, 0.003));
  ASSERT_TRUE(st.holding) << gpinit::to_string(st.reason);
  EXPECT_EQ(st.reason, WindowReason::kNone);
  EXPECT_NEAR(st.height, rig.height, 0.005);
  EXPECT_NEAR(st.roll, rig.roll, deg2rad(0.1));
  EXPECT_NEAR(st.pitch, rig.pitch, deg2rad(0.1));
  // Heading from the motion direction: the ground x axis is the world x axis.
  EXPECT_NEAR(st.heading, rig.yaw, deg2rad(0.2));
  EXPECT_LT(st.height_std, 0.01);
  EXPECT_GT(st.height_std, 0.0);
  // T_sensor_ground maps the ground origin to the foot point below the sensor.
  const Vec3 foot = st.T_sensor_ground.translation();
  EXPECT_NEAR(foot.norm(), rig.height, 0.005);
}

TEST(GroundWindow, FillingBeforeNSamples) {
  Rig rig;
  GroundWindow w;
  gpinit::GroundWindowStatus st;
  for (int k = 0; k < w.config().size - 1; ++k) st = w.add(sample_at(rig, 0.1 * k, 0.1 * k));
  EXPECT_FALSE(st.holding);
  EXPECT_EQ(st.reason, WindowReason::kFilling);
}

TEST(GroundWindow, StandingStillStaysOpen) {
  Rig rig;
  GroundWindow w;
  gpinit::GroundWindowStatus st;
  for (int k = 0; k < 20; ++k) st = w.add(sample_at(rig, 0.1 * k, 0.1 * k));
  ASSERT_TRUE(st.holding);
  for (int k = 0; k < 30; ++k) st = w.add(sample_at(rig, 2.0 + 0.001 * k, 2.0 + 0.1 * k));
  EXPECT_FALSE(st.holding);
  EXPECT_EQ(st.reason, WindowReason::kStandingStill);
}

TEST(GroundWindow, NoGroundStaysOpen) {
  Rig rig;
  GroundWindow w;
  gpinit::GroundWindowStatus st;
  for (int k = 0; k < 30; ++k) {
    GroundSample s = sample_at(rig, 0.1 * k, 0.1 * k);
    if (k == 25) s.has_ground = false;
    st = w.add(s);
  }
  EXPECT_FALSE(st.holding);
  EXPECT_EQ(st.reason, WindowReason::kNoGround);
  // ... until the bad sample has left the window.
  for (int k = 30; k < 36; ++k) st = w.add(sample_at(rig, 0.1 * k, 0.1 * k));
  EXPECT_TRUE(st.holding) << gpinit::to_string(st.reason);
}

TEST(GroundWindow, SteepPlaneStaysOpen) {
  Rig rig;
  rig.pitch = deg2rad(-40.0);  // the plane seen by the sensor is tilted 40 deg from its up axis
  GroundWindow w;
  gpinit::GroundWindowStatus st;
  for (int k = 0; k < 30; ++k) st = w.add(sample_at(rig, 0.1 * k, 0.1 * k));
  EXPECT_FALSE(st.holding);
  EXPECT_EQ(st.reason, WindowReason::kPlaneTooSteep);
}

TEST(GroundWindow, MotionIntoTheGroundStaysOpen) {
  // Climbing a 6 deg ramp while the sensor still sees the flat plane (e.g. the plane ahead differs).
  Rig rig;
  GroundWindow w;
  gpinit::GroundWindowStatus st;
  for (int k = 0; k < 30; ++k) {
    GroundSample s = sample_at(rig, 0.1 * k, 0.1 * k);
    s.p_world_sensor.z() += 0.1 * k * std::tan(deg2rad(6.0));
    st = w.add(s);
  }
  EXPECT_FALSE(st.holding);
  EXPECT_EQ(st.reason, WindowReason::kMotionNotParallel);
  EXPECT_GT(std::abs(st.sum_vn), w.config().epsilon);
}

TEST(GroundWindow, DegenerateOdometryStaysOpen) {
  Rig rig;
  GroundWindow w;
  gpinit::GroundWindowStatus st;
  for (int k = 0; k < 30; ++k) {
    GroundSample s = sample_at(rig, 0.1 * k, 0.1 * k);
    s.degenerate = (k % 7 == 3);
    st = w.add(s);
  }
  EXPECT_FALSE(st.holding);
  EXPECT_EQ(st.reason, WindowReason::kOdometryDegenerate);
}

TEST(GroundWindow, BumpedMountIsNotAveraged) {
  Rig rig;
  GroundWindow w;
  gpinit::GroundWindowStatus st;
  for (int k = 0; k < 20; ++k) st = w.add(sample_at(rig, 0.1 * k, 0.1 * k));
  ASSERT_TRUE(st.holding);
  Rig bumped = rig;
  bumped.pitch += deg2rad(2.0);
  int open_after = 0;
  bool reholds = false;
  for (int k = 20; k < 40; ++k) {
    st = w.add(sample_at(bumped, 0.1 * k, 0.1 * k));
    if (!st.holding) {
      ++open_after;
      EXPECT_EQ(st.reason, WindowReason::kSpreadTooLarge);
    } else if (open_after > 0) {
      reholds = true;
      // Once holding again, the answer is the new mount, not a blend.
      EXPECT_NEAR(st.pitch, bumped.pitch, deg2rad(0.05));
    }
  }
  EXPECT_GE(open_after, w.config().size - 2);
  EXPECT_TRUE(reholds);
}

// A legged robot's gait at 0.8 m/s: 2 cm bob at 4 Hz, +-2 deg roll / pitch at 2 Hz, on flat ground.
// Its per-sample step is tilted up to ~10 deg off the ground; over a 0.5 s chord the bob cancels.
GroundSample gait_sample(const Rig& rig, double t, double ramp_deg = 0.0, double ground_tilt_deg = 0.0) {
  const double ph = 2 * geometry::kPi * 2.0 * t + 0.3;
  const double x = 0.8 * t;
  GroundSample s;
  s.stamp_ns = static_cast<std::int64_t>(std::llround(t * 1e9));
  const Mat3 R_gait = geometry::rpy_to_rotation(Vec3(deg2rad(2.0) * std::sin(ph), deg2rad(2.0) * std::cos(ph), 0.0));
  s.R_world_sensor = R_gait * rig.R_body_sensor();
  const double bob = 0.02 * std::sin(2 * ph);
  s.p_world_sensor = Vec3(x, 0, rig.height + bob + x * std::tan(deg2rad(ramp_deg)));
  s.has_ground = true;
  // The plane seen: flat world ground, or (ground_tilt_deg) a ground rolled about the driving axis.
  const Vec3 n_world = geometry::rpy_to_rotation(Vec3(deg2rad(ground_tilt_deg), 0, 0)) * Vec3::UnitZ();
  s.normal = s.R_world_sensor.transpose() * n_world;
  s.offset = rig.height + bob;
  return s;
}

// A window for a legged robot: the LiDAR front end's (motion over a gait cycle, world-frame planes with a
// stationary mean attitude as the alternative to the sensor-frame spread gate).
gpinit::GroundWindowConfig gait_window_config() { return gpinit::lidar_window_config(); }

TEST(GroundWindow, GaitHoldsWithTheMotionOverACycleAndGivesTheMeanAttitude) {
  Rig rig;
  // One-step motion and the sensor-frame spread gate: a gait never holds.
  GroundWindow per_step;
  gpinit::GroundWindowStatus st;
  int held = 0;
  for (int k = 0; k < 60; ++k) held += per_step.add(gait_sample(rig, 0.1 * k)).holding;
  EXPECT_EQ(held, 0);
  // Motion over 0.5 s but only the sensor-frame spread gate (0.5 deg): the motion check passes, the
  // gait's own attitude swing (+-2 deg) keeps it open.
  gpinit::GroundWindowConfig sensor_only = gpinit::lidar_window_config();
  sensor_only.world_frame_planes = false;
  sensor_only.max_plane_std_deg = 0.0;
  GroundWindow sensor_frame(sensor_only);
  held = 0;
  int spread = 0;
  for (int k = 0; k < 60; ++k) {
    st = sensor_frame.add(gait_sample(rig, 0.1 * k));
    held += st.holding;
    spread += st.reason == WindowReason::kSpreadTooLarge;
  }
  EXPECT_EQ(held, 0);
  EXPECT_GE(spread, 40);
  // The LiDAR default: one world-frame plane, stationary mean attitude: holds, and the answer is the mean
  // attitude over the window (the gait's roll / pitch average out over its two cycles); the std fields
  // give the gait's swing.
  GroundWindow cycle(gait_window_config());
  held = 0;
  for (int k = 0; k < 60; ++k) {
    st = cycle.add(gait_sample(rig, 0.1 * k));
    held += st.holding;
  }
  EXPECT_GE(held, 40);
  ASSERT_TRUE(st.holding) << gpinit::to_string(st.reason);
  EXPECT_FALSE(st.sensor_frame_consistent);
  EXPECT_NEAR(st.height, rig.height, 0.002);
  EXPECT_NEAR(st.roll, rig.roll, deg2rad(0.1));
  EXPECT_NEAR(st.pitch, rig.pitch, deg2rad(0.1));
  EXPECT_LT(st.plane_std, deg2rad(0.01));
  EXPECT_GT(std::max(st.roll_std, st.pitch_std), deg2rad(1.0));
}

TEST(GroundWindow, GaitWithAMovedMountIsNotAveraged) {
  // The LiDAR's mount pitches by 2 deg at scan 30 while the robot trots. The odometry follows the sensor,
  // so its world-frame planes still agree; the shift of the mean sensor attitude between the window's
  // halves opens it, and once the move has left the window it holds again at the new mount.
  Rig rig;
  Rig moved = rig;
  moved.pitch += deg2rad(2.0);
  GroundWindow w(gait_window_config());
  gpinit::GroundWindowStatus st;
  int mixed_open = 0;
  for (int k = 0; k < 60; ++k) {
    st = w.add(gait_sample(k < 30 ? rig : moved, 0.1 * k));
    const bool mixed = k >= 30 && k < 39;  // windows holding both mounts
    if (mixed && !st.holding) {
      ++mixed_open;
      EXPECT_EQ(st.reason, WindowReason::kSpreadTooLarge) << k;
    }
    // A window that holds while mixing may blend at most the 2 samples nearest either end (0.4 deg).
    if (st.holding) {
      EXPECT_LT(std::min(std::abs(st.pitch - rig.pitch), std::abs(st.pitch - moved.pitch)), deg2rad(0.45)) << k;
    }
  }
  EXPECT_GE(mixed_open, 4);
  ASSERT_TRUE(st.holding) << gpinit::to_string(st.reason);
  EXPECT_NEAR(st.pitch, moved.pitch, deg2rad(0.1));
}

TEST(GroundWindow, GaitOnARampOrOnChangingGroundStaysOpen) {
  Rig rig;
  // Climbing a 4 deg ramp while the plane seen stays flat: the summed motion check refuses it.
  GroundWindow ramp(gait_window_config());
  gpinit::GroundWindowStatus st;
  int held = 0;
  for (int k = 0; k < 60; ++k) {
    st = ramp.add(gait_sample(rig, 0.1 * k, 4.0));
    held += st.holding;
  }
  EXPECT_EQ(held, 0);
  EXPECT_EQ(st.reason, WindowReason::kMotionNotParallel);
  // The ground under the robot rolls from 0 to 3 deg and back (a side slope coming and going): while
  // the window mixes the two grounds its world-frame normals disagree and it stays open.
  GroundWindow bump(gait_window_config());
  int open_on_bump = 0, bump_scans = 0;
  for (int k = 0; k < 80; ++k) {
    const double t = 0.1 * k;
    const double tilt = (k >= 30 && k < 40) ? 3.0 : 0.0;
    st = bump.add(gait_sample(rig, t, 0.0, tilt));
    const bool mixed = (k >= 30 && k < 39) || (k >= 40 && k < 49);
    if (mixed) {
      ++bump_scans;
      if (!st.holding) {
        ++open_on_bump;
        EXPECT_EQ(st.reason, WindowReason::kSpreadTooLarge) << k;
      }
    }
  }
  EXPECT_EQ(open_on_bump, bump_scans);
  EXPECT_TRUE(st.holding) << gpinit::to_string(st.reason);  // holds again once the bump has left the window
}

TEST(GroundWindow, RunningSumsMatchADirectRecomputation) {
  // Long noisy run: the O(1) running sums must agree with the last N samples computed directly.
  Rig rig;
  GroundWindow w;
  std::mt19937 rng(9);
  std::vector<GroundSample> all;
  gpinit::GroundWindowStatus st;
  for (int k = 0; k < 1003; ++k) {
    all.push_back(sample_at(rig, 0.1 * k, 0.1 * k, &rng, 0.2, 0.005));
    st = w.add(all.back());
  }
  double h = 0;
  const int N = w.config().size;
  for (int k = 0; k < N; ++k) h += all[all.size() - 1 - k].offset;
  EXPECT_NEAR(st.height, h / N, 1e-9);
  // The halves' mean normals (newest N/2 against the rest) behind the stationarity gate.
  Vec3 newer = Vec3::Zero(), older = Vec3::Zero();
  for (int k = 0; k < N; ++k) (k < N / 2 ? newer : older) += all[all.size() - 1 - k].normal.normalized();
  const double shift = std::atan2(older.normalized().cross(newer.normalized()).norm(), older.normalized().dot(newer.normalized()));
  EXPECT_GT(shift, 0.0);
  EXPECT_NEAR(st.mean_shift, shift, 1e-9);
}

TEST(GroundWindow, SensorFromGroundIsARigidFrame) {
  const Vec3 n = Vec3(0.05, -0.02, 1.0).normalized();
  const Isometry3 T = gpinit::sensor_from_ground(n, 1.7, Vec3(1, 0.1, 0.2));
  EXPECT_NEAR((T.linear().transpose() * T.linear() - Mat3::Identity()).norm(), 0, 1e-12);
  EXPECT_NEAR(T.linear().determinant(), 1.0, 1e-12);
  // The ground origin lies on the plane and the ground z axis is the normal.
  EXPECT_NEAR(n.dot(T.translation()) + 1.7, 0, 1e-12);
  EXPECT_NEAR((T.linear().col(2) - n).norm(), 0, 1e-12);
  // The sensor sits at height 1.7 above the ground origin.
  EXPECT_NEAR((T.inverse().translation() - Vec3(0, 0, 1.7)).norm(), 0, 1e-12);
}

}  // namespace
}  // namespace galibr
