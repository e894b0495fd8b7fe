// Independent decode: frames written by our encoder through the candump log sink are decoded by
// python3-canmatrix from config/galibr.dbc (tests/firmware_host/decode_with_canmatrix.py, which
// also recomputes the CRC itself). Skipped with a message when /usr/bin/python3 or canmatrix is
// missing.
#include "drivers/can/candump_log_bus.hpp"
#include "drivers/can/galibr_messages.hpp"

#include "tests/test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <vector>

namespace galibr::drivers::can {
namespace {

struct PythonRun {
  int exit_code = -1;
  std::vector<nlohmann::json> lines;
};

PythonRun run_decoder(const std::filesystem::path& log) {
  PythonRun run;
  const std::string cmd = std::string("/usr/bin/python3 ") + GALIBR_SOURCE_DIR +
                          "/tests/firmware_host/decode_with_canmatrix.py " + GALIBR_SOURCE_DIR +
                          "/config/galibr.dbc " + log.string() + " 2>/dev/null";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) return run;
  std::string out;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
  const int status = ::pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::istringstream lines(out);
  std::string line;
  while (std::getline(lines, line))
    if (!line.empty()) run.lines.push_back(nlohmann::json::parse(line));
  return run;
}

TEST(CanMatrixIndependentDecode, EveryMessageDecodesToTheEncodedValues) {
  if (!std::filesystem::exists("/usr/bin/python3")) GTEST_SKIP() << "/usr/bin/python3 not found";
  const auto dir = test::temp_dir("canmatrix");
  const auto log = dir / "frames.log";
  StatusSignals st;
  st.state = WireState::kConverged;
  st.progress_pct = 100;
  st.reason_code = 0;
  st.lidar_alive = true;
  st.camera_alive = true;
  st.clock_offset_bad = true;
  st.result_counter = 3;
  st.last_command = 1;
  st.command_counter = 2;
  HealthSignals he;
  he.lidar_rate_hz = 10.0;
  he.camera_rate_hz = 30.0;
  he.lidar_dropped = 4;
  he.camera_dropped = 1;
  he.clock_offset_known = true;
  he.clock_offset_ms = -2.5;
  ResultSignals re;
  re.valid = true;
  re.translation_m[0] = 0.0421;
  re.translation_m[1] = -0.0835;
  re.translation_m[2] = -0.1207;
  re.rpy_deg[0] = 90.12;
  re.rpy_deg[1] = -0.45;
  re.rpy_deg[2] = 89.87;
  QualitySignals qu;
  qu.valid = true;
  qu.sigma_m[0] = 0.004;
  qu.sigma_m[1] = 0.0065;
  qu.sigma_m[2] = 0.01;
  qu.sigma_deg[0] = 0.12;
  qu.sigma_deg[1] = 0.2;
  qu.sigma_deg[2] = 0.31;
  FitSignals fi;
  fi.valid = true;
  fi.residual_px = 1.75;
  fi.inlier_pct = 82.5;
  fi.lidar_frames = 240;
  fi.camera_frames = 719;
  {
    CandumpLogBus bus(log.string());
    for (std::uint8_t alive = 0; alive < 3; ++alive) {
      ASSERT_TRUE(bus.send(encode_status(st, alive)));
      ASSERT_TRUE(bus.send(encode_health(he, alive)));
      ASSERT_TRUE(bus.send(encode_result_trans(re, alive)));
      ASSERT_TRUE(bus.send(encode_result_rot(re, alive)));
      ASSERT_TRUE(bus.send(encode_quality(qu, alive)));
      ASSERT_TRUE(bus.send(encode_fit(fi, alive)));
    }
    ASSERT_TRUE(bus.send(encode_command(Command::kFreeze, 5)));
  }
  const PythonRun run = run_decoder(log);
  if (run.exit_code == 3) GTEST_SKIP() << "python3-canmatrix not installed (apt-get install python3-canmatrix)";
  ASSERT_EQ(run.exit_code, 0);
  ASSERT_EQ(run.lines.size(), 19u);
  std::map<std::string, int> seen;
  for (const auto& j : run.lines) {
    ASSERT_TRUE(j.contains("name")) << j.dump();
    const std::string name = j["name"];
    SCOPED_TRACE(name);
    EXPECT_TRUE(j["crc_ok"].get<bool>()) << j.dump();
    const auto& s = j["signals"];
    if (name != "GALIBR_COMMAND") {
      EXPECT_EQ(j["alive"].get<int>(), seen[name]);
    }
    ++seen[name];
    if (name == "GALIBR_STATUS") {
      EXPECT_EQ(s["State"].get<double>(), 4);
      EXPECT_EQ(s["Progress"].get<double>(), 100);
      EXPECT_EQ(s["LidarAlive"].get<double>(), 1);
      EXPECT_EQ(s["CameraAlive"].get<double>(), 1);
      EXPECT_EQ(s["ClockOffsetBad"].get<double>(), 1);
      EXPECT_EQ(s["PersistError"].get<double>(), 0);
      EXPECT_EQ(s["ResultCounter"].get<double>(), 3);
      EXPECT_EQ(s["LastCommand"].get<double>(), 1);
      EXPECT_EQ(s["CommandCounter"].get<double>(), 2);
    } else if (name == "GALIBR_HEALTH") {
      EXPECT_NEAR(s["LidarRate"].get<double>(), 10.0, 1e-9);
      EXPECT_NEAR(s["CameraRate"].get<double>(), 30.0, 1e-9);
      EXPECT_EQ(s["LidarDropped"].get<double>(), 4);
      EXPECT_NEAR(s["ClockOffset"].get<double>(), -2.5, 1e-9);
    } else if (name == "GALIBR_RESULT_TRANS") {
      EXPECT_EQ(s["Valid"].get<double>(), 1);
      EXPECT_NEAR(s["TransX"].get<double>(), 0.0421, 1e-9);
      EXPECT_NEAR(s["TransY"].get<double>(), -0.0835, 1e-9);
      EXPECT_NEAR(s["TransZ"].get<double>(), -0.1207, 1e-9);
    } else if (name == "GALIBR_RESULT_ROT") {
      EXPECT_NEAR(s["Roll"].get<double>(), 90.12, 1e-9);
      EXPECT_NEAR(s["Pitch"].get<double>(), -0.45, 1e-9);
      EXPECT_NEAR(s["Yaw"].get<double>(), 89.87, 1e-9);
    } else if (name == "GALIBR_QUALITY") {
      EXPECT_NEAR(s["SigmaX"].get<double>(), 0.004, 1e-9);
      EXPECT_NEAR(s["SigmaY"].get<double>(), 0.0065, 1e-9);
      EXPECT_NEAR(s["SigmaZ"].get<double>(), 0.01, 1e-9);
      EXPECT_NEAR(s["SigmaRoll"].get<double>(), 0.12, 1e-9);
      EXPECT_NEAR(s["SigmaYaw"].get<double>(), 0.31, 1e-9);
    } else if (name == "GALIBR_FIT") {
      EXPECT_NEAR(s["Residual"].get<double>(), 1.75, 1e-9);
      EXPECT_NEAR(s["InlierRatio"].get<double>(), 82.5, 1e-9);
      EXPECT_EQ(s["LidarFrames"].get<double>(), 240);
      EXPECT_EQ(s["CameraFrames"].get<double>(), 719);
    } else if (name == "GALIBR_COMMAND") {
      EXPECT_EQ(s["Command"].get<double>(), 3);
      EXPECT_EQ(j["alive"].get<int>(), 5);
    } else {
      ADD_FAILURE() << "unexpected message";
    }
  }
  EXPECT_EQ(seen.size(), 7u);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace galibr::drivers::can
