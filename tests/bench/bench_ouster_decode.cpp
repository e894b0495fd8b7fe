// Ouster packet decode + scan assembly throughput, OS0-128 2048x10 (1280 packets/s on the wire),
// single return profile and the low-data-rate profile, packets synthesised with the encoder.
// The "x_realtime" counter = decoded packets per second / 1280. Optionally also the conversion
// to a core LidarScan (XYZ for every return).
#include "drivers/ouster/lidar_packet_encoder.hpp"
#include "drivers/ouster/scan_assembler.hpp"
#include "drivers/ouster/scan_conversion.hpp"

#include <benchmark/benchmark.h>

#include <random>

using namespace galibr::drivers::ouster;

namespace {

SensorInfo os0_128_2048(LidarProfile profile) {
  SensorInfo s;
  s.prod_line = "OS-0-128";
  s.prod_sn = "122150000150";
  s.init_id = 5431292;
  s.columns_per_frame = 2048;
  s.columns_per_packet = 16;
  s.pixels_per_column = 128;
  s.column_window = {0, 2047};
  s.udp_profile_lidar = profile;
  s.lidar_mode = "2048x10";
  for (int u = 0; u < 128; ++u) {
    s.beam_altitude_angles.push_back(45.0 - u * 90.0 / 127);
    s.beam_azimuth_angles.push_back((u % 4 - 1.5) * 7.0);
    s.pixel_shift_by_row.push_back((u % 4) * 42 - 63);
  }
  s.beam_to_lidar_transform[3] = 27.67;
  s.lidar_to_sensor_transform = {-1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1, 36.18, 0, 0, 0, 1};
  return s;
}

// Two frames of packets with random, representable pixel values.
std::vector<std::vector<std::uint8_t>> make_packets(const SensorInfo& info) {
  std::vector<std::vector<std::uint8_t>> all;
  std::mt19937 rng(1);
  for (int k = 0; k < 2; ++k) {
    LidarFrame f = make_frame(info);
    f.frame_id = static_cast<std::uint32_t>(k);
    for (int m = 0; m < f.columns; ++m) f.timestamp[m] = 1'000'000'000ULL * (k + 1) + 48'828ULL * m;
    for (auto& r : f.range) r = (rng() % 60000) & ~7u;
    for (auto& r : f.reflectivity) r = static_cast<std::uint8_t>(rng());
    for (auto& r : f.near_ir) r = static_cast<std::uint16_t>(rng() & 0xFF0);
    for (auto& r : f.signal) r = static_cast<std::uint16_t>(rng());
    auto packets = encode_lidar_packets(info, f);
    all.insert(all.end(), packets.begin(), packets.end());
  }
  return all;
}

void run(benchmark::State& state, LidarProfile profile, bool to_scan) {
  const SensorInfo info = os0_128_2048(profile);
  const auto packets = make_packets(info);
  const XyzLut lut(info);
  ScanAssembler assembler(info);
  std::uint32_t frame_id = 0;
  std::size_t points = 0;
  std::int64_t decoded = 0;
  auto packets_mut = packets;
  for (auto _ : state) {
    // Feed one frame; renumber so every pass is a new frame id.
    for (std::size_t i = 0; i < 128; ++i) {
      auto& p = packets_mut[i];
      p[2] = static_cast<std::uint8_t>(frame_id);
      p[3] = static_cast<std::uint8_t>(frame_id >> 8);
      assembler.add_packet(p, "bench", i);
    }
    ++frame_id;
    decoded += 128;
    while (auto f = assembler.take_frame()) {
      if (to_scan) points += to_lidar_scan(*f, info, lut).points.size();
      benchmark::DoNotOptimize(f->range.data());
      assembler.recycle(std::move(*f));
    }
  }
  state.counters["packets_per_s"] = benchmark::Counter(static_cast<double>(decoded), benchmark::Counter::kIsRate);
  state.counters["x_realtime"] = benchmark::Counter(static_cast<double>(decoded) / 1280.0, benchmark::Counter::kIsRate);
  benchmark::DoNotOptimize(points);
}

void BM_DecodeAssemble_RNG19_2048x10(benchmark::State& s) { run(s, LidarProfile::RNG19_RFL8_SIG16_NIR16, false); }
void BM_DecodeAssemble_RNG15_2048x10(benchmark::State& s) { run(s, LidarProfile::RNG15_RFL8_NIR8, false); }
void BM_DecodeAssembleXyz_RNG19_2048x10(benchmark::State& s) { run(s, LidarProfile::RNG19_RFL8_SIG16_NIR16, true); }

}  // namespace

BENCHMARK(BM_DecodeAssemble_RNG19_2048x10)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DecodeAssemble_RNG15_2048x10)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DecodeAssembleXyz_RNG19_2048x10)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
