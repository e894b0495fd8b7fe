// `galibr replay RECORDING_DIR --to HOST:PORT [--imu-port P] [--rate R]`: sends the recording's
// lidar.pcap packets over UDP with their original inter-packet timing (scaled by --rate, absolute
// deadlines: no drift), for hardware-in-the-loop tests of galibrd.
#include "drivers/io/input_error.hpp"
#include "drivers/net/udp_replay.hpp"
#include "drivers/ouster/sensor_info.hpp"
#include "tools/galibr/command.hpp"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

namespace {

namespace fs = std::filesystem;
using galibr::drivers::InputError;

struct ReplayOptions {
  std::string input;
  std::string to;
  int imu_port = -1;
  double rate = 1.0;
  bool quiet = false;
};

void print(const char* what, const galibr::drivers::net::ReplayProgress& p) {
  std::printf("replay: %s %.1f s of capture in %.1f s, %llu lidar + %llu imu packets (%.1f MB), %llu skipped, "
              "%llu send errors, max lateness %.3f ms\n",
              what, p.capture_span_ns * 1e-9, p.elapsed_ns * 1e-9, static_cast<unsigned long long>(p.lidar_sent),
              static_cast<unsigned long long>(p.imu_sent), p.bytes / 1e6, static_cast<unsigned long long>(p.skipped),
              static_cast<unsigned long long>(p.send_errors), p.max_lateness_ns * 1e-6);
  std::fflush(stdout);
}

int run(const ReplayOptions& o) {
  fs::path pcap = o.input, metadata;
  if (fs::is_directory(pcap)) {
    metadata = pcap / "lidar.json";
    pcap = pcap / "lidar.pcap";
  } else {
    metadata = pcap;
    metadata.replace_extension(".json");
  }
  if (!fs::exists(pcap)) throw InputError(pcap.string(), "not found (expected RECORDING_DIR/lidar.pcap)");
  galibr::drivers::net::ReplayConfig cfg;
  cfg.lidar_to = galibr::drivers::net::parse_endpoint(o.to, "--to");
  if (cfg.lidar_to.port == 0) throw InputError("--to", "port 0");
  cfg.imu_port = o.imu_port;
  cfg.rate = o.rate;
  if (fs::exists(metadata)) {
    const auto info = galibr::drivers::ouster::read_sensor_info(metadata);
    cfg.lidar_port = static_cast<std::uint16_t>(info.udp_port_lidar);
    cfg.imu_source_port = static_cast<std::uint16_t>(info.udp_port_imu);
    std::printf("replay: %s (%s %s %s), lidar port %d, imu port %d\n", pcap.string().c_str(), info.prod_line.c_str(),
                info.lidar_mode.c_str(), to_string(info.udp_profile_lidar), info.udp_port_lidar, info.udp_port_imu);
  } else {
    std::printf("replay: %s (no %s: every datagram is sent as lidar)\n", pcap.string().c_str(),
                metadata.string().c_str());
  }
  std::printf("replay: to %s, rate %s\n", galibr::drivers::net::to_string(cfg.lidar_to).c_str(),
              o.rate > 0 ? (std::to_string(o.rate) + "x").c_str() : "as fast as possible");
  if (!o.quiet) cfg.progress = [](const galibr::drivers::net::ReplayProgress& p) { print("progress", p); };
  const auto totals = galibr::drivers::net::replay_pcap(pcap, cfg);
  print("done", totals);
  return totals.send_errors == 0 ? 0 : 1;
}

const bool registered = galibr::tools::register_command(
    {"replay", "send a recording's lidar.pcap over UDP with its original timing (hardware-in-the-loop)",
     [](CLI::App& app) {
       auto o = std::make_shared<ReplayOptions>();
       app.add_option("recording", o->input, "recording directory (lidar.pcap + lidar.json) or a .pcap file")
           ->required();
       app.add_option("--to", o->to, "destination HOST:PORT of the lidar packets (e.g. 127.0.0.1:7502)")->required();
       app.add_option("--imu-port", o->imu_port, "also send IMU packets to HOST:P");
       app.add_option("--rate", o->rate, "time scale: 1 = real time, 2 = twice as fast, 0 = as fast as possible");
       app.add_flag("--quiet", o->quiet, "no per-second progress lines");
       return [o] { return run(*o); };
     }});

}  // namespace
