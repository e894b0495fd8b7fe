// Hardware-in-the-loop replay, end to end, as separate processes on loopback:
//   galibr sim (rover_yard: OS0-128 + D435i on a wheeled robot, seed 1, 120 frames) -> TMP/recording
//   galibrd --lidar udp:127.0.0.1:PORT --camera frames:TMP/recording --can log:TMP/can.log
//           --end-when-idle 2 --exit-when-done
//   galibr replay TMP/recording --to 127.0.0.1:PORT --rate 0.5 (original timing, half speed)
//   -> every scan and frame reached the calibrator, peak RSS <= 300 MB
//   -> CAN log decoded independently (python3 + canmatrix, config/galibr.dbc)
//   -> the concluded state + reason on CAN and the daemon's extrinsic (GP-init, and the CAN result
//      when converged) equal the offline `galibr calibrate --online` of the same recording.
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

#include <atomic>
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

  // 1. Simulated recording: a wheeled robot with the quadruped's sensors (OS0-128 + D435i) in a yard,
  //    long enough for GP-init to hold and the refinement to run, so that the daemon's GP-init is
  //    compared with the offline one. (The quadruped presets' GP-init does not hold yet: issue 3.)
  const std::string frames_arg = "120";
  ASSERT_EQ(run({galibr.string(), "sim", "--preset", "rover_yard", "--seed", "1", "--frames", frames_arg, "--out",
                 tmp.string(), "--no-kitti"},
                tmp / "sim.txt", std::chrono::seconds(600)),
            0)
      << slurp(tmp / "sim.txt");
  const fs::path rec = tmp / "recording";
  ASSERT_TRUE(fs::exists(rec / "lidar.pcap") && fs::exists(rec / "lidar.json") && fs::exists(rec / "frames"))
      << slurp(tmp / "sim.txt");

  // 2. The daemon, on the quadruped rig config with camera stamps already on the LiDAR clock. The
  //    replay's end is the end of the data (--end-when-idle): the daemon then concludes on what it has.
  std::string cfg = slurp(fs::path(GALIBR_SOURCE_DIR) / "config/quadruped_os0_d435i.yaml");
  if (const auto at = cfg.find("mode: estimate"); at != std::string::npos) cfg.replace(at, 14, "mode: none    ");
  // Deeper frame/sample rings than the rig's: this test compares results on identical data, so a
  // loaded CI machine must not make the calibration thread drop input while GP-init runs. Keeping up
  // at 1x with the rig's rings is a figure (tools/hil_realtime.sh), not this test.
  for (const char* key : {"frame_slots: 16", "sample_slots: 16"})
    if (const auto at = cfg.find(key); at != std::string::npos) cfg.replace(at + std::string(key).size() - 2, 2, "64");
  std::ofstream(tmp / "rig.yaml") << cfg;
  const int port = free_udp_port();
  const Child daemon = spawn({galibrd.string(), "--config", (tmp / "rig.yaml").string(), "--lidar",
                              "udp:127.0.0.1:" + std::to_string(port), "--metadata", (rec / "lidar.json").string(),
                              "--camera", "frames:" + rec.string(), "--can", "log:" + (tmp / "can.log").string(),
                              "--state-dir", (tmp / "state").string(), "--exit-when-done", "--end-when-idle", "2",
                              "--exit-after-seconds", "180"},
                             tmp / "galibrd.txt");
  // Bounded wait until galibrd has started its sensors (it writes CAN status from the start).
  for (int i = 0; i < 100 && !fs::exists(tmp / "can.log"); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // sources opened

  // 3. Replay at half speed: this test checks that the daemon reaches the offline result from the
  //    same data, on a shared CI machine; whether it keeps up at 1x is a figure, measured by
  //    tools/hil_realtime.sh on a quiet machine (README "Onboard runtime").
  //    Meanwhile the daemon's threads are counted: one per stage (CAN, calibration, LiDAR, LiDAR front
  //    end, camera) plus main, and no others (e.g. no OpenCV worker pool started by the calibration).
  std::atomic<bool> replaying{true};
  std::size_t most_threads = 0;
  std::string thread_names;
  std::thread sampler([&] {
    const fs::path tasks = "/proc/" + std::to_string(daemon.pid) + "/task";
    while (replaying.load()) {
      std::error_code ec;
      std::size_t n = 0;
      std::string names;
      for (const auto& t : fs::directory_iterator(tasks, ec)) {
        ++n;
        std::string comm = slurp(t.path() / "comm");
        if (!comm.empty() && comm.back() == '\n') comm.pop_back();
        names += (names.empty() ? "" : ", ") + comm;
      }
      if (n > most_threads) {
        most_threads = n;
        thread_names = names;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
  });
  const int replay_rc = run({galibr.string(), "replay", rec.string(), "--to", "127.0.0.1:" + std::to_string(port),
                             "--rate", "0.5", "--quiet"},
                            tmp / "replay.txt", std::chrono::seconds(300));
  replaying = false;
  sampler.join();
  std::printf("[ figure ] galibrd threads during the replay: at most %zu (%s)\n", most_threads, thread_names.c_str());
  EXPECT_EQ(most_threads, 6u) << thread_names;
  EXPECT_EQ(replay_rc, 0) << slurp(tmp / "replay.txt");
  EXPECT_TRUE(contains(tmp / "replay.txt", "0 send errors")) << slurp(tmp / "replay.txt");
  std::printf("%s", slurp(tmp / "replay.txt").c_str());

  // 4. Let the daemon conclude (bounded), then stop it.
  const galibr::test::ChildExit daemon_exit = galibr::test::wait_child(daemon, std::chrono::seconds(150));
  const int daemon_rc = daemon_exit.code;
  const std::string daemon_log = slurp(tmp / "galibrd.txt");
  std::printf("galibrd exit %d:\n%s\n", daemon_rc, daemon_log.c_str());
  EXPECT_EQ(daemon_rc, 0);
  // Peak resident memory of the daemon on the quadruped config (memory locked) while it ran the
  // whole pipeline on the replayed stream; the onboard issue's goal is <= 300 MB.
  std::printf("[ figure ] galibrd peak RSS during the replay: %.1f MB\n", daemon_exit.peak_rss_kb / 1024.0);
  EXPECT_GT(daemon_exit.peak_rss_kb, 0);
  EXPECT_LT(daemon_exit.peak_rss_kb, 300 * 1024);
  // Every scan and frame reached the calibrator (at half speed nothing may be dropped), so the
  // comparison with the offline run below is on the same data.
  unsigned long scans = 0, scans_dropped = 0, processed = 0, samples_dropped = 0, frames = 0, frames_dropped = 0;
  double mean_ms = 0, max_ms = 0;
  if (const auto at = daemon_log.find("; scans "); at != std::string::npos)
    std::sscanf(daemon_log.c_str() + at, "; scans %lu (dropped %lu, front end %lu processed, %lf ms mean, %lf ms max, %lu",
                &scans, &scans_dropped, &processed, &mean_ms, &max_ms, &samples_dropped);
  if (const auto at = daemon_log.find("), frames "); at != std::string::npos)
    std::sscanf(daemon_log.c_str() + at, "), frames %lu (dropped %lu", &frames, &frames_dropped);
  std::printf("[ figure ] HIL 0.5x: %lu scans (%lu dropped), front end %lu processed (%.1f ms mean, %.1f ms max, "
              "%lu samples dropped), %lu frames (%lu dropped)\n",
              scans, scans_dropped, processed, mean_ms, max_ms, samples_dropped, frames, frames_dropped);
  // The daemon stops once it has concluded (--exit-when-done): it may not see the last scans.
  EXPECT_LE(scans + scans_dropped, 120u);
  EXPECT_EQ(scans_dropped, 0u);
  // Scans still queued for the front end when the daemon stopped after concluding are neither
  // processed nor dropped; what the calibrator used is checked against the offline run below.
  EXPECT_LE(processed, scans);
  EXPECT_EQ(samples_dropped, 0u);
  EXPECT_EQ(frames_dropped, 0u);
  ASSERT_TRUE(fs::exists(tmp / "can.log")) << daemon_log;

  // 5. Independent decode of the CAN log.
  std::string why;
  const auto can_frames = decode_can(tmp / "can.log", &why);
  if (can_frames.empty() && why.find("canmatrix") != std::string::npos) GTEST_SKIP() << why;
  ASSERT_FALSE(can_frames.empty()) << why;
  int furthest = 0, last_state = -1, last_reason = -1;
  bool lidar_alive = false, camera_alive = false, crc_ok = true;
  std::map<std::string, nlohmann::json> last_result;
  for (const auto& f : can_frames) {
    if (!f.contains("name")) continue;
    crc_ok = crc_ok && f.value("crc_ok", false);
    const std::string name = f["name"];
    const auto& s = f["raw"];
    if (name == "GALIBR_STATUS") {
      last_state = s["State"].get<int>();
      last_reason = s["ReasonCode"].get<int>();
      if (last_state <= 6) furthest = std::max(furthest, last_state);
      lidar_alive = lidar_alive || s["LidarAlive"].get<int>() == 1;
      camera_alive = camera_alive || s["CameraAlive"].get<int>() == 1;
    } else if ((name == "GALIBR_RESULT_TRANS" || name == "GALIBR_RESULT_ROT") && f["raw"]["Valid"].get<int>() == 1) {
      last_result[name] = f["signals"];
    }
  }
  std::printf("[ figure ] HIL: furthest state %s, last %s (reason %d), lidar alive %d, camera alive %d\n",
              kStates[furthest], last_state >= 0 && last_state < 8 ? kStates[last_state] : "SNA", last_reason,
              lidar_alive, camera_alive);
  EXPECT_TRUE(crc_ok);
  EXPECT_TRUE(lidar_alive) << "the UDP LiDAR source never delivered scans";
  EXPECT_TRUE(camera_alive) << "the frames: source never released a frame (LiDAR clock not advancing?)";

  // 6. Offline calibration of the same recording with the daemon's policy (--online); the daemon
  //    must reach the same conclusion (state + reason on CAN) and the same extrinsic.
  ASSERT_EQ(run({galibr.string(), "calibrate", rec.string(), "--online", "-o", (tmp / "offline.yaml").string()},
                tmp / "calibrate.txt", std::chrono::seconds(600)),
            0)
      << slurp(tmp / "calibrate.txt");
  const std::string offline_log = slurp(tmp / "calibrate.txt");
  std::printf("%s", offline_log.c_str());
  // The daemon must have received at least the data the offline run concluded on.
  unsigned long offline_scans = 120;
  if (const auto at = offline_log.find("concluded online after "); at != std::string::npos)
    std::sscanf(offline_log.c_str() + at, "concluded online after %lu", &offline_scans);
  EXPECT_GE(processed, offline_scans) << "the daemon concluded on less data than the offline run";
  const YAML::Node off = YAML::LoadFile((tmp / "offline.yaml").string());
  const std::string status = off["status"].as<std::string>();
  const int expected_state = status == "converged" ? 4 : status == "not_converged" ? 5 : 6;
  EXPECT_EQ(last_state, expected_state) << "offline: " << status << " (" << off["reason"].as<std::string>() << ")";
  EXPECT_EQ(last_reason, off["reason_code"].as<int>()) << off["reason"].as<std::string>();

  const auto matrix = [](const YAML::Node& n) {
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) T(r, c) = n[r][c].as<double>();
    return T;
  };
  const auto compare = [](const char* what, const Eigen::Vector3d& t, const Eigen::Matrix3d& R, const Eigen::Matrix4d& T,
                          double max_dt_m, double max_dr_deg) {
    const double dt = (t - T.topRightCorner<3, 1>()).norm();
    const double dr = Eigen::AngleAxisd(R.transpose() * T.topLeftCorner<3, 3>()).angle() * 180 / M_PI;
    std::printf("[ figure ] HIL vs offline, %s: |dt| = %.4f m, angle %.3f deg (allowed %.3f m, %.2f deg)\n", what, dt,
                dr, max_dt_m, max_dr_deg);
    EXPECT_LT(dt, max_dt_m) << what;
    EXPECT_LT(dr, max_dr_deg) << what;
  };
  // Same data, same pipeline, and the calibrator decides per keyframe (never on how much data has
  // arrived, which differs: the daemon's LiDAR samples arrive after its front-end thread): with no
  // drops the daemon's GP-init equals the offline one, converged or not.
  // The daemon's own record of its concluded attempt (every attempt, converged or not).
  const fs::path attempt = tmp / "state" / "last_attempt.yaml";
  ASSERT_TRUE(fs::exists(attempt)) << daemon_log;
  const YAML::Node mine = YAML::LoadFile(attempt.string());
  EXPECT_EQ(mine["status"].as<std::string>(), status);
  EXPECT_EQ(static_cast<bool>(off["T_camera_lidar_init"]), static_cast<bool>(mine["T_camera_lidar_init"]))
      << "one of the daemon and the offline run has a GP-init and the other not";
  if (off["T_camera_lidar_init"] && mine["T_camera_lidar_init"]) {
    const Eigen::Matrix4d T = matrix(mine["T_camera_lidar_init"]);
    compare("GP-init", T.topRightCorner<3, 1>(), T.topLeftCorner<3, 3>(), matrix(off["T_camera_lidar_init"]), 0.001,
            0.01);
  }
  {  // the reported extrinsic of the attempt (refined, or GP-init when refinement was refused)
    const Eigen::Matrix4d T = matrix(mine["T_camera_lidar"]);
    compare("attempt's extrinsic", T.topRightCorner<3, 1>(), T.topLeftCorner<3, 3>(), matrix(off["T_camera_lidar"]), 0.001,
            0.01);
  }
  if (status != "converged") {
    EXPECT_TRUE(last_result.empty()) << "a not-converged calibration must not be reported on CAN";
    if (!::testing::Test::HasFailure()) fs::remove_all(tmp);
    return;
  }
  ASSERT_EQ(last_result.size(), 2u) << "converged, but no valid result on CAN";
  const auto& tr = last_result["GALIBR_RESULT_TRANS"];
  const auto& rot = last_result["GALIBR_RESULT_ROT"];
  const Eigen::Vector3d t_can(tr["TransX"].get<double>(), tr["TransY"].get<double>(), tr["TransZ"].get<double>());
  const double d2r = M_PI / 180;
  const Eigen::Matrix3d R_can = (Eigen::AngleAxisd(rot["Roll"].get<double>() * d2r, Eigen::Vector3d::UnitX()) *
                                 Eigen::AngleAxisd(rot["Pitch"].get<double>() * d2r, Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(rot["Yaw"].get<double>() * d2r, Eigen::Vector3d::UnitZ()))
                                    .toRotationMatrix();
  compare("CAN result", t_can, R_can, matrix(off["T_camera_lidar"]), 0.01, 0.2);
  if (!::testing::Test::HasFailure()) fs::remove_all(tmp);
}
