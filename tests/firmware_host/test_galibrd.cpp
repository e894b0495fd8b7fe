// galibrd as a process: fork/exec with --can log:FILE (or udp on loopback) and no sensors,
// bounded by timeouts, stopped with SIGTERM.
#include "drivers/can/can_layout.hpp"
#include "drivers/can/candump_format.hpp"
#include "drivers/can/galibr_messages.hpp"
#include "drivers/can/udp_can_bus.hpp"

#include "tests/test_process.hpp"
#include "tests/test_support.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace galibr::firmware {
namespace {

using namespace drivers::can;

using galibr::test::Child;
using galibr::test::run;
using galibr::test::slurp;
using galibr::test::spawn;
using galibr::test::wait_for;

std::vector<CanFrame> frames_with_id(const std::filesystem::path& log, std::uint32_t id) {
  std::vector<CanFrame> out;
  std::ifstream in(log);
  std::string line;
  while (std::getline(in, line)) {
    CandumpRecord rec;
    if (parse_candump_line(line, &rec) && rec.frame.id() == id) out.push_back(rec.frame);
  }
  return out;
}

std::string config_path() { return std::string(GALIBR_SOURCE_DIR) + "/config/kitti.yaml"; }

// Waits until the file has at least n lines (bounded).
bool wait_lines(const std::filesystem::path& p, std::size_t n, std::chrono::seconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    std::ifstream in(p);
    std::size_t lines = 0;
    std::string line;
    while (std::getline(in, line)) ++lines;
    if (lines >= n) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

TEST(Galibrd, NoSensorsCyclicStatusAndCleanSigterm) {
  const auto bin = test::binary("galibrd");
  if (!std::filesystem::exists(bin)) GTEST_SKIP() << "galibrd not built: " << bin;
  const auto dir = test::temp_dir("galibrd");
  const auto can_log = dir / "can.log";
  const Child c = spawn({bin.string(), "--config", config_path(), "--can", "log:" + can_log.string(), "--state-dir",
                         (dir / "state").string(), "--engine", "idle"},
                        dir / "stderr.txt");
  ASSERT_GT(c.pid, 0);
  ASSERT_TRUE(wait_lines(can_log, 6 * 5, std::chrono::seconds(30))) << slurp(dir / "stderr.txt");
  ASSERT_EQ(::kill(c.pid, SIGTERM), 0);
  EXPECT_EQ(wait_for(c, std::chrono::seconds(20)), 0) << slurp(dir / "stderr.txt");
  const std::string err = slurp(dir / "stderr.txt");
  EXPECT_NE(err.find("stopping (signal)"), std::string::npos) << err;
  EXPECT_NE(err.find("peak RSS"), std::string::npos) << err;
  const auto status = frames_with_id(can_log, kStatusId);
  ASSERT_GE(status.size(), 5u);
  for (std::size_t i = 0; i < status.size(); ++i) {
    EXPECT_EQ(check(status[i]), CheckResult::kOk);
    EXPECT_EQ(alive_counter(status[i]), i % 16) << "alive counter must increment by one per frame";
    StatusSignals s;
    ASSERT_TRUE(decode_status(status[i], &s));
    EXPECT_EQ(s.state, WireState::kIdle);
    EXPECT_FALSE(s.lidar_alive);
    EXPECT_FALSE(s.camera_alive);
    EXPECT_FALSE(s.stored_calib_valid);
  }
  ResultSignals r;
  ASSERT_TRUE(decode_result(frames_with_id(can_log, kResultTransId).back(),
                            frames_with_id(can_log, kResultRotId).back(), &r));
  EXPECT_FALSE(r.valid);
  std::filesystem::remove_all(dir);
}

TEST(Galibrd, BadConfigAndUnavailableCanAreReportedWithExitCodes) {
  const auto bin = test::binary("galibrd");
  if (!std::filesystem::exists(bin)) GTEST_SKIP() << "galibrd not built: " << bin;
  const auto dir = test::temp_dir("galibrd_bad");
  std::ofstream(dir / "bad.yaml") << "daemon: {threads: {can: {policy: fifo, priority: 500}}}\n";
  Child c = spawn({bin.string(), "--config", (dir / "bad.yaml").string()}, dir / "err1.txt");
  EXPECT_EQ(wait_for(c, std::chrono::seconds(20)), 2);
  EXPECT_NE(slurp(dir / "err1.txt").find("daemon.threads.can.priority"), std::string::npos) << slurp(dir / "err1.txt");
  c = spawn({bin.string(), "--config", config_path(), "--can", "socketcan:galibr-nocan0", "--state-dir",
             (dir / "state").string()},
            dir / "err2.txt");
  EXPECT_EQ(wait_for(c, std::chrono::seconds(20)), 3);
  EXPECT_NE(slurp(dir / "err2.txt").find("socketcan galibr-nocan0"), std::string::npos) << slurp(dir / "err2.txt");
  std::filesystem::remove_all(dir);
}

// Scripted engine: converges, persists, reports over UDP; a restart reloads the stored result
// (FromStore), survives a corrupt current file, and honours FREEZE / CLEAR sent over UDP.
TEST(Galibrd, PersistsReloadsAndHonoursCommandsOverUdp) {
  const auto bin = test::binary("galibrd");
  if (!std::filesystem::exists(bin)) GTEST_SKIP() << "galibrd not built: " << bin;
  const auto dir = test::temp_dir("galibrd_udp");
  const auto state = dir / "state";
  // Run 1: converge with the scripted engine, exit when done.
  Child c = spawn({bin.string(), "--config", config_path(), "--can", "log:" + (dir / "run1.log").string(),
                   "--state-dir", state.string(), "--engine", "scripted", "--exit-when-done"},
                  dir / "run1.txt");
  ASSERT_EQ(wait_for(c, std::chrono::seconds(60)), 0) << slurp(dir / "run1.txt");
  ASSERT_TRUE(std::filesystem::exists(state / "calibration.galibr")) << slurp(dir / "run1.txt");
  const auto st1 = frames_with_id(dir / "run1.log", kStatusId);
  ASSERT_FALSE(st1.empty());
  StatusSignals s;
  ASSERT_TRUE(decode_status(st1.back(), &s));
  EXPECT_EQ(s.state, WireState::kConverged);
  EXPECT_TRUE(s.stored_calib_valid);
  // Corrupt the current file: the restart must fall back to... nothing older exists, so we
  // first save a copy as the backup the way a second convergence would have.
  std::filesystem::copy_file(state / "calibration.galibr", state / "calibration.galibr.bak");
  {
    std::fstream f(state / "calibration.galibr", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(-4, std::ios::end);
    f.put('#');
  }
  // Run 2: UDP backend towards our socket; idle engine; no sensors.
  const int sock = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  ASSERT_GE(sock, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(sock, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  socklen_t len = sizeof addr;
  ::getsockname(sock, reinterpret_cast<sockaddr*>(&addr), &len);
  c = spawn({bin.string(), "--config", config_path(), "--can", "udp:127.0.0.1:" + std::to_string(ntohs(addr.sin_port)),
             "--state-dir", state.string(), "--engine", "idle", "--exit-after-seconds", "30"},
            dir / "run2.txt");
  std::map<std::uint32_t, CanFrame> latest;
  sockaddr_in daemon_addr{};
  socklen_t daemon_len = sizeof daemon_addr;
  bool sent_freeze = false, sent_clear = false, saw_frozen = false, saw_cleared = false, saw_from_store = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(25);
  while (std::chrono::steady_clock::now() < deadline && !saw_cleared) {
    pollfd p{sock, POLLIN, 0};
    if (::poll(&p, 1, 200) != 1) continue;
    std::uint8_t bytes[64];
    const ssize_t n = ::recvfrom(sock, bytes, sizeof bytes, 0, reinterpret_cast<sockaddr*>(&daemon_addr), &daemon_len);
    CanFrame f;
    if (!decode_udp_frame(bytes, static_cast<std::size_t>(n), &f)) continue;
    latest[f.id()] = f;
    if (f.id() == kResultRotId && latest.count(kResultTransId)) {
      ResultSignals r;
      if (decode_result(latest[kResultTransId], f, &r) && r.valid && r.from_store) {
        saw_from_store = true;
        EXPECT_NEAR(r.rpy_deg[0], 90.0, 0.01);
        EXPECT_NEAR(r.translation_m[0], 0.05, 1e-4);
      }
    }
    if (f.id() != kStatusId || !decode_status(f, &s)) continue;
    if (!sent_freeze && saw_from_store) {
      EXPECT_TRUE(s.stored_calib_valid);
      EXPECT_TRUE(s.persist_error);  // the corrupt current file was reported
      std::uint8_t cmd[16];
      encode_udp_frame(encode_command(Command::kFreeze, 1), cmd);
      ::sendto(sock, cmd, 16, 0, reinterpret_cast<sockaddr*>(&daemon_addr), daemon_len);
      sent_freeze = true;
    } else if (sent_freeze && !sent_clear && s.state == WireState::kFrozen) {
      saw_frozen = true;
      EXPECT_EQ(s.last_command, static_cast<int>(Command::kFreeze));
      std::uint8_t cmd[16];
      encode_udp_frame(encode_command(Command::kClear, 2), cmd);
      ::sendto(sock, cmd, 16, 0, reinterpret_cast<sockaddr*>(&daemon_addr), daemon_len);
      sent_clear = true;
    } else if (sent_clear && !s.stored_calib_valid) {
      saw_cleared = true;
      EXPECT_EQ(s.last_command, static_cast<int>(Command::kClear));
    }
  }
  ::kill(c.pid, SIGTERM);
  EXPECT_EQ(wait_for(c, std::chrono::seconds(20)), 0);
  ::close(sock);
  const std::string err = slurp(dir / "run2.txt");
  EXPECT_TRUE(saw_from_store) << err;
  EXPECT_TRUE(saw_frozen) << err;
  EXPECT_TRUE(saw_cleared) << err;
  EXPECT_NE(err.find("ignored corrupt"), std::string::npos) << err;
  EXPECT_NE(err.find("from backup"), std::string::npos) << err;
  EXPECT_TRUE(std::filesystem::exists(state / "calibration.galibr.bak.cleared"));
  std::filesystem::remove_all(dir);
}

TEST(GalibrCandump, DecodesADaemonLogForHumans) {
  const auto bin = test::binary("galibr");
  if (!std::filesystem::exists(bin)) GTEST_SKIP() << "galibr not built: " << bin;
  const auto dir = test::temp_dir("candump_cli");
  {
    std::ofstream log(dir / "can.log");
    char line[96];
    ResultSignals r;
    r.valid = true;
    r.rpy_deg[0] = 90;
    format_candump_line(line, sizeof line, 1700000000000000LL, "can0", encode_status(StatusSignals{}, 0));
    log << line;
    format_candump_line(line, sizeof line, 1700000000100000LL, "can0", encode_result_rot(r, 0));
    log << line;
    CanFrame bad = encode_status(StatusSignals{}, 1);
    bad.data[4] ^= 1;
    format_candump_line(line, sizeof line, 1700000000200000LL, "can0", bad);
    log << line;
  }
  Child c = spawn({bin.string(), "candump", (dir / "can.log").string()}, dir / "out.txt");
  EXPECT_EQ(wait_for(c, std::chrono::seconds(20)), 1);  // one bad CRC -> exit code 1
  const std::string out = slurp(dir / "out.txt");
  EXPECT_NE(out.find("GALIBR_STATUS alive=0 State=0"), std::string::npos) << out;
  EXPECT_NE(out.find("Roll=90deg"), std::string::npos) << out;
  EXPECT_NE(out.find("CRC-ERROR"), std::string::npos) << out;
  EXPECT_NE(out.find("1 bad CRC/length"), std::string::npos) << out;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace galibr::firmware
