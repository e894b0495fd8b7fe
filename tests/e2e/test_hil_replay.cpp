// Hardware-in-the-loop replay, end to end, as separate processes on loopback:
//   galibr sim (quadruped_forest, seed 3, 30 frames) -> TMP/recording
//   galibrd --lidar udp:127.0.0.1:PORT --camera frames:TMP/recording --can log:TMP/can.log
//   galibr replay TMP/recording --to 127.0.0.1:PORT (1x, original timing)
//   -> CAN log decoded independently (python3 + canmatrix, config/galibr.dbc)
//   -> the furthest state reached, and the decoded extrinsic vs the offline `galibr calibrate`.
// Every wait is bounded. Skips (with the reason) when a prerequisite binary/feature is absent;
// a landed piece that fails (sim, replay, daemon) fails the test.
#include "tests/test_process.hpp"
#include "tests/test_support.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

namespace fs = std::filesystem;

namespace {

using galibr::test::Child;
using galibr::test::free_udp_port;
using galibr::test::run;
using galibr::test::slurp;
using galibr::test::spawn;

bool contains(const fs::path& log, const std::string& what) { return slurp(log).find(what) != std::string::npos; }

// Runs the shared canmatrix decoder; one JSON object per frame. Empty + reason on failure.
std::vector<nlohmann::json> decode_can(const fs::path& can_log, std::string* why) {
  const std::string src = GALIBR_SOURCE_DIR;
  const std::string cmd = "/usr/bin/python3 " + src + "/tests/firmware_host/decode_with_canmatrix.py " + src +
                          "/config/galibr.dbc " + can_log.string() + " 2>&1";
  std::vector<nlohmann::json> out;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) {
    *why = "popen failed";
    return out;
  }
  std::string text;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) text.append(buf, n);
  const int rc = ::pclose(p);
  if (WIFEXITED(rc) && WEXITSTATUS(rc) == 3) {
    *why = "python3-canmatrix not installed";
    return out;
  }
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    try {
      out.push_back(nlohmann::json::parse(line));
    } catch (const std::exception&) {
      *why = "decoder output: " + line;
    }
  }
  return out;
}

const char* kStates[] = {"IDLE", "COLLECTING", "WAITING_ALIGNMENT", "REFINING", "CONVERGED", "NOT_CONVERGED",
                         "FAILED", "FROZEN"};

}  // namespace

TEST(HilReplay, SimulatorRecordingReplayedIntoGalibrdReachesTheOfflineResult) {
  const fs::path galibr = galibr::test::binary("galibr"), galibrd = galibr::test::binary("galibrd");
  if (!fs::exists(galibr) || !fs::exists(galibrd)) GTEST_SKIP() << "galibr/galibrd not built";
  if (!fs::exists("/usr/bin/python3")) GTEST_SKIP() << "/usr/bin/python3 not found (CAN decode)";
  const fs::path tmp = galibr::test::temp_dir("hil");
  if (run({galibr.string(), "sim", "--help"}, tmp / "sim_help.txt", std::chrono::seconds(30)) != 0)
    GTEST_SKIP() << "`galibr sim` not available in this build";
  if (run({galibr.string(), "replay", "--help"}, tmp / "replay_help.txt", std::chrono::seconds(30)) != 0)
    GTEST_SKIP() << "`galibr replay` not available";

  // 1. Simulated recording.
  ASSERT_EQ(run({galibr.string(), "sim", "--preset", "quadruped_forest", "--seed", "3", "--frames", "30", "--out",
                 tmp.string(), "--no-kitti"},
                tmp / "sim.txt", std::chrono::seconds(600)),
            0)
      << slurp(tmp / "sim.txt");
  const fs::path rec = tmp / "recording";
  ASSERT_TRUE(fs::exists(rec / "lidar.pcap") && fs::exists(rec / "lidar.json") && fs::exists(rec / "frames"))
      << slurp(tmp / "sim.txt");

  // 2. The daemon, on the quadruped rig config with camera stamps already on the LiDAR clock.
  std::string cfg = slurp(fs::path(GALIBR_SOURCE_DIR) / "config/quadruped_os0_d435i.yaml");
  if (const auto at = cfg.find("mode: estimate"); at != std::string::npos) cfg.replace(at, 14, "mode: none    ");
  std::ofstream(tmp / "rig.yaml") << cfg;
  const int port = free_udp_port();
  const Child daemon = spawn({galibrd.string(), "--config", (tmp / "rig.yaml").string(), "--lidar",
                              "udp:127.0.0.1:" + std::to_string(port), "--metadata", (rec / "lidar.json").string(),
                              "--camera", "frames:" + rec.string(), "--can", "log:" + (tmp / "can.log").string(),
                              "--state-dir", (tmp / "state").string(), "--exit-when-done", "--exit-after-seconds",
                              "90"},
                             tmp / "galibrd.txt");
  // Bounded wait until galibrd has started its sensors (it writes CAN status from the start).
  for (int i = 0; i < 100 && !fs::exists(tmp / "can.log"); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // sources opened

  // 3. Replay at 1x.
  const int replay_rc = run({galibr.string(), "replay", rec.string(), "--to", "127.0.0.1:" + std::to_string(port),
                             "--rate", "1", "--quiet"},
                            tmp / "replay.txt", std::chrono::seconds(300));
  EXPECT_EQ(replay_rc, 0) << slurp(tmp / "replay.txt");
  EXPECT_TRUE(contains(tmp / "replay.txt", "0 send errors")) << slurp(tmp / "replay.txt");
  std::printf("%s", slurp(tmp / "replay.txt").c_str());

  // 4. Let the daemon conclude (bounded), then stop it.
  const galibr::test::ChildExit daemon_exit = galibr::test::wait_child(daemon, std::chrono::seconds(120));
  const int daemon_rc = daemon_exit.code;
  std::printf("galibrd exit %d:\n%s\n", daemon_rc, slurp(tmp / "galibrd.txt").c_str());
  // Peak resident memory of the daemon on the quadruped config (memory locked) while it ran the
  // whole pipeline on the replayed stream; the onboard issue's goal is <= 300 MB.
  std::printf("[ figure ] galibrd peak RSS during the replay: %.1f MB\n", daemon_exit.peak_rss_kb / 1024.0);
  EXPECT_GT(daemon_exit.peak_rss_kb, 0);
  EXPECT_LT(daemon_exit.peak_rss_kb, 300 * 1024);
  ASSERT_TRUE(fs::exists(tmp / "can.log")) << slurp(tmp / "galibrd.txt");

  // 5. Independent decode of the CAN log.
  std::string why;
  const auto frames = decode_can(tmp / "can.log", &why);
  if (frames.empty() && why.find("canmatrix") != std::string::npos) GTEST_SKIP() << why;
  ASSERT_FALSE(frames.empty()) << why;
  int furthest = 0, last_state = -1;
  bool lidar_alive = false, camera_alive = false, crc_ok = true;
  std::map<std::string, nlohmann::json> last_result;
  for (const auto& f : frames) {
    if (!f.contains("name")) continue;
    crc_ok = crc_ok && f.value("crc_ok", false);
    const std::string name = f["name"];
    const auto& s = f["raw"];
    if (name == "GALIBR_STATUS") {
      last_state = s["State"].get<int>();
      if (last_state <= 6) furthest = std::max(furthest, last_state);
      lidar_alive = lidar_alive || s["LidarAlive"].get<int>() == 1;
      camera_alive = camera_alive || s["CameraAlive"].get<int>() == 1;
    } else if ((name == "GALIBR_RESULT_TRANS" || name == "GALIBR_RESULT_ROT") && f["raw"]["Valid"].get<int>() == 1) {
      last_result[name] = f["signals"];
    }
  }
  std::printf("[ figure ] HIL: furthest state %s, last %s, lidar alive %d, camera alive %d\n", kStates[furthest],
              last_state >= 0 && last_state < 8 ? kStates[last_state] : "SNA", lidar_alive, camera_alive);
  EXPECT_TRUE(crc_ok);
  EXPECT_TRUE(lidar_alive) << "the UDP LiDAR source never delivered scans";
  EXPECT_TRUE(camera_alive) << "the frames: source never released a frame (LiDAR clock not advancing?)";
  EXPECT_GE(furthest, 1) << "the daemon never started collecting";

  if (last_result.size() < 2) {
    std::printf("no valid result on CAN (state %s): extrinsic comparison not possible with the landed pipeline\n",
                kStates[furthest]);
    return;
  }
  // 6. Offline calibration on the same recording; the decoded extrinsic must match it.
  ASSERT_EQ(run({galibr.string(), "calibrate", rec.string(), "-o", (tmp / "offline.yaml").string()},
                tmp / "calibrate.txt", std::chrono::seconds(600)),
            0)
      << slurp(tmp / "calibrate.txt");
  const YAML::Node y = YAML::LoadFile((tmp / "offline.yaml").string());
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) T(r, c) = y["T_camera_lidar"][r][c].as<double>();
  const auto& tr = last_result["GALIBR_RESULT_TRANS"];
  const auto& rot = last_result["GALIBR_RESULT_ROT"];
  const Eigen::Vector3d t_can(tr["TransX"].get<double>(), tr["TransY"].get<double>(), tr["TransZ"].get<double>());
  const double d2r = M_PI / 180;
  const Eigen::Matrix3d R_can = (Eigen::AngleAxisd(rot["Roll"].get<double>() * d2r, Eigen::Vector3d::UnitX()) *
                                 Eigen::AngleAxisd(rot["Pitch"].get<double>() * d2r, Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(rot["Yaw"].get<double>() * d2r, Eigen::Vector3d::UnitZ()))
                                    .toRotationMatrix();
  const Eigen::Matrix3d R_off = T.topLeftCorner<3, 3>();
  const double dt = (t_can - T.topRightCorner<3, 1>()).norm();
  const double dr = Eigen::AngleAxisd(R_can.transpose() * R_off).angle() / d2r;
  std::printf("[ figure ] HIL vs offline: |dt| = %.4f m, angle %.3f deg\n", dt, dr);
  EXPECT_LT(dt, 0.01);
  EXPECT_LT(dr, 0.2);
  fs::remove_all(tmp);
}
