#include "firmware_host/daemon_config.hpp"

#include <gtest/gtest.h>

#include <string>

namespace galibr::firmware {
namespace {

TEST(DaemonConfig, ShippedRigConfigsLoad) {
  const DaemonConfig q = load_daemon_config(std::string(GALIBR_SOURCE_DIR) + "/config/quadruped_os0_d435i.yaml");
  EXPECT_EQ(q.rig, "quadruped_os0_d435i");
  EXPECT_EQ(q.can_backend, "socketcan:can0");
  EXPECT_EQ(q.can_thread.policy, rt::SchedPolicy::kFifo);
  EXPECT_EQ(q.can_thread.priority, 80);
  EXPECT_EQ(q.can_thread.cpu, 1);
  EXPECT_EQ(q.calibration_thread.policy, rt::SchedPolicy::kOther);
  EXPECT_EQ(q.calibration_thread.nice, 5);
  EXPECT_EQ(q.max_points, 131072u);
  EXPECT_EQ(q.camera_width, 1280);
  EXPECT_DOUBLE_EQ(q.intrinsics.fx, 910.0);
  EXPECT_EQ(q.intrinsics.distortion.size(), 5u);
  EXPECT_TRUE(q.lock_memory);
  EXPECT_TRUE(q.estimate_clock_offset);
  const DaemonConfig k = load_daemon_config(std::string(GALIBR_SOURCE_DIR) + "/config/kitti.yaml");
  EXPECT_EQ(k.rig, "kitti");
  EXPECT_EQ(k.camera_width, 1242);
  EXPECT_DOUBLE_EQ(k.intrinsics.cx, 609.5593);
  EXPECT_FALSE(k.estimate_clock_offset);
}

void expect_error(const std::string& yaml, const std::string& needle) {
  try {
    parse_daemon_config(yaml, "rig.yaml");
    ADD_FAILURE() << "accepted: " << yaml;
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind("rig.yaml: ", 0), 0u) << msg;
    EXPECT_NE(msg.find(needle), std::string::npos) << msg;
  }
}

TEST(DaemonConfig, ErrorsNameFileAndKey) {
  expect_error("rig: x\n", "daemon: missing");
  expect_error("daemon: 5\n", "daemon: expected a mapping");
  expect_error("daemon: {threads: {can: {policy: fifo, priority: high}}}\n", "daemon.threads.can.priority: expected an integer");
  expect_error("daemon: {threads: {can: {policy: fifo, priority: 150}}}\n", "daemon.threads.can.priority: expected an integer in 1..99");
  expect_error("daemon: {threads: {lidar: {policy: rr}}}\n", "daemon.threads.lidar.policy: expected fifo or other");
  expect_error("daemon: {rings: {scan_slots: 1}}\n", "daemon.rings.scan_slots");
  expect_error("daemon: {time_sync: {mode: ptp}}\n", "daemon.time_sync.mode");
  expect_error("daemon: {can: {period_ms: [1]}}\n", "daemon.can.period_ms: expected an integer");
  expect_error("camera: {source: 'v4l2:/dev/video0'}\ndaemon: {}\n", "camera.width");
  expect_error("camera: {intrinsics: {fx: 1, fy: 1, cx: 0, cy: 0, distortion: [a]}}\ndaemon: {}\n",
               "camera.intrinsics.distortion[0]");
  expect_error("daemon: {state_dir: [\n", "not valid YAML");
  expect_error("- 1\n", "expected a mapping at the top level");
  EXPECT_THROW(load_daemon_config("/nonexistent/rig.yaml"), ConfigError);
}

TEST(DaemonConfig, DefaultsWhenKeysAreAbsent) {
  const DaemonConfig c = parse_daemon_config("daemon: {}\n", "x.yaml");
  EXPECT_TRUE(c.auto_start);
  EXPECT_EQ(c.can_period_ms, 100);
  EXPECT_EQ(c.scan_slots, 8);
  EXPECT_EQ(c.lidar_source, "");
}

}  // namespace
}  // namespace galibr::firmware
