// Per-scan latency of the LiDAR GP-init front end on one core (deskew + IESKF odometry + TRAVEL ground
// + object clusters + RANSAC plane + window), on the shared KITTI HDL-64 scans and on simulated
// OS0-128 1024x10 sweeps of a quadruped walking through a yard. Reports the median per scan
// (counter median_ms, wall; cpu_median_ms, thread CPU) next to Google Benchmark's mean.
//   build-D/bin/bench_lidar_frontend [--benchmark_filter=Kitti]
#include "core/geometry/se3.hpp"
#include "core/gpinit/lidar_frontend.hpp"
#include "core/lidar/ieskf_odometry.hpp"
#include "core/lidar/voxel_downsample.hpp"
#include "tests/core/lidar_test_scene.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <vector>

#include <time.h>

namespace {

using namespace galibr;

std::vector<LidarScan> kitti_scans() {
  std::vector<LidarScan> scans;
  const std::filesystem::path dir =
      std::filesystem::path(GALIBR_SHARED_DATA) / "kitti_raw_2011_09_26/2011_09_26/sfnd_sync/velodyne_points/data";
  if (!std::filesystem::exists(dir)) return scans;
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".bin") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  const double pi = geometry::kPi;
  for (std::size_t k = 0; k < files.size() && k < 50; ++k) {
    std::ifstream in(files[k], std::ios::binary | std::ios::ate);
    const auto bytes = static_cast<std::size_t>(in.tellg());
    in.seekg(0);
    std::vector<float> v(bytes / 4);
    in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(v.size() * 4));
    LidarScan s;
    s.frame_id = static_cast<std::uint32_t>(k);
    s.stamp_ns = static_cast<std::int64_t>(k) * 100000000;
    for (std::size_t i = 0; i + 3 < v.size(); i += 4) {
      LidarPoint p;
      p.x = v[i];
      p.y = v[i + 1];
      p.z = v[i + 2];
      p.intensity = v[i + 3];
      p.time_s = static_cast<float>(0.05 * (-std::atan2(static_cast<double>(p.y), static_cast<double>(p.x)) / pi + 1.0));
      s.points.push_back(p);
    }
    scans.push_back(std::move(s));
  }
  return scans;
}

std::vector<LidarScan> os0_scans() {
  const test::Scene scene = test::make_yard_scene(21);
  test::SpinningLidar lidar;
  lidar.rings = 128;
  lidar.columns = 1024;
  lidar.min_elevation_deg = -45;
  lidar.max_elevation_deg = 45;
  lidar.range_noise = 0.01;
  lidar.max_range = 60;
  const test::PoseFn pose = [](double t) {
    const double ph = 2 * geometry::kPi * 2.0 * t;
    Isometry3 T = Isometry3::Identity();
    T.translation() = Vec3(0.8 * t, 0.0, 0.5 + 0.02 * std::sin(ph));
    T.linear() = geometry::rpy_to_rotation(
        Vec3(geometry::deg2rad(2.0) * std::sin(ph), geometry::deg2rad(2.0) * std::cos(ph), 0.05 * t));
    return T;
  };
  std::mt19937 rng(1);
  std::vector<LidarScan> scans;
  for (int k = 0; k < 40; ++k) scans.push_back(test::simulate_scan(scene, lidar, pose, 0.1 * k, k, &rng));
  return scans;
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// Thread CPU time (ms): on this shared machine wall time per stage mostly measures the other load.
double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

template <typename Stage>
void run(benchmark::State& state, const std::vector<LidarScan>& scans, Stage& stage) {
  if (scans.empty()) {
    state.SkipWithError("no scans (shared data missing)");
    return;
  }
  std::vector<double> ms, cpu;
  std::size_t k = 0;
  for (int w = 0; w < 3; ++w) stage.process(scans[k++]);  // warm-up: first scans initialise
  for (auto _ : state) {
    if (k == scans.size()) {
      state.PauseTiming();
      stage.reset();
      k = 0;
      for (int w = 0; w < 3; ++w) stage.process(scans[k++]);
      state.ResumeTiming();
    }
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = thread_cpu_ms();
    benchmark::DoNotOptimize(stage.process(scans[k++]));
    cpu.push_back(thread_cpu_ms() - c0);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  state.counters["median_ms"] = median(ms);
  state.counters["cpu_median_ms"] = median(cpu);  // the figure: median per scan, one core
  state.counters["points"] = static_cast<double>(scans[0].points.size());
}

void BM_FrontendKittiHdl64(benchmark::State& state) {
  static const auto scans = kitti_scans();
  gpinit::LidarFrontend front;
  run(state, scans, front);
}
void BM_FrontendSimOs0_128(benchmark::State& state) {
  static const auto scans = os0_scans();
  gpinit::LidarFrontend front;
  run(state, scans, front);
}
void BM_OdometryKittiHdl64(benchmark::State& state) {
  static const auto scans = kitti_scans();
  lidar::IeskfOdometry odo;
  run(state, scans, odo);
}
void BM_OdometrySimOs0_128(benchmark::State& state) {
  static const auto scans = os0_scans();
  lidar::IeskfOdometry odo;
  run(state, scans, odo);
}

// Where a front-end scan's time goes: odometry (deskew + IESKF), then TRAVEL, the RANSAC plane and the
// object clusters, each timed on its own on the odometry's deskewed cloud (medians per scan, ms).
void stages(benchmark::State& state, const std::vector<LidarScan>& scans) {
  if (scans.empty()) {
    state.SkipWithError("no scans (shared data missing)");
    return;
  }
  lidar::IeskfOdometry odo;
  lidar::TravelGroundSegmenter travel;
  lidar::GroundPlaneEstimator plane;
  lidar::ObjectClusterer clusters;
  std::vector<double> t_odo, t_travel, t_plane, t_clusters;
  std::size_t k = 0;
  const auto cpu_ms = thread_cpu_ms;
  for (auto _ : state) {
    if (k == scans.size()) {
      state.PauseTiming();
      odo.reset();
      k = 0;
      state.ResumeTiming();
    }
    double t0 = cpu_ms();
    benchmark::DoNotOptimize(odo.process(scans[k++]));
    t_odo.push_back(cpu_ms() - t0);
    const auto& pts = odo.deskewed();
    t0 = cpu_ms();
    benchmark::DoNotOptimize(travel.segment(pts.data(), pts.size()));
    t_travel.push_back(cpu_ms() - t0);
    t0 = cpu_ms();
    benchmark::DoNotOptimize(plane.fit(pts.data(), travel.labels().data(), pts.size()));
    t_plane.push_back(cpu_ms() - t0);
    t0 = cpu_ms();
    clusters.run(pts.data(), travel.labels().data(), pts.size());
    benchmark::DoNotOptimize(clusters.clusters().size());
    t_clusters.push_back(cpu_ms() - t0);
  }
  state.counters["odometry_ms"] = median(t_odo);
  state.counters["travel_ms"] = median(t_travel);
  state.counters["plane_ms"] = median(t_plane);
  state.counters["clusters_ms"] = median(t_clusters);
}

void BM_StagesKittiHdl64(benchmark::State& state) {
  static const auto scans = kitti_scans();
  stages(state, scans);
}
void BM_StagesSimOs0_128(benchmark::State& state) {
  static const auto scans = os0_scans();
  stages(state, scans);
}

// The odometry's two voxel downsamples of a scan (registered points at source_voxel_factor x voxel, map
// insertion at map_voxel_factor x voxel; voxel as the odometry chose it on the first scan), on the raw
// points of each scan in turn: per-scan median of both passes together (thread CPU ms).
void downsample(benchmark::State& state, const std::vector<LidarScan>& scans) {
  if (scans.empty()) {
    state.SkipWithError("no scans (shared data missing)");
    return;
  }
  const lidar::OdometryConfig cfg;
  lidar::IeskfOdometry odo(cfg);
  const double voxel = odo.process(scans[0]).voxel_size;
  std::vector<std::vector<Eigen::Vector3f>> clouds;
  for (const auto& s : scans) {
    clouds.emplace_back();
    for (const auto& p : s.points) clouds.back().emplace_back(p.x, p.y, p.z);
  }
  lidar::VoxelDownsampler down(std::max<std::size_t>(cfg.max_scan_points / 2, 1024));
  std::vector<std::uint32_t> out;
  out.reserve(cfg.max_scan_points);
  std::vector<double> ms;
  std::size_t k = 0, kept = 0;
  for (auto _ : state) {
    const auto& c = clouds[k++ % clouds.size()];
    const double t0 = thread_cpu_ms();
    down.run(c.data(), c.size(), cfg.source_voxel_factor * voxel, out);
    kept = out.size();
    down.run(c.data(), c.size(), cfg.map_voxel_factor * voxel, out);
    kept += out.size();
    ms.push_back(thread_cpu_ms() - t0);
    benchmark::DoNotOptimize(kept);
  }
  state.counters["median_ms"] = median(ms);
  state.counters["kept"] = static_cast<double>(kept);
}
void BM_DownsampleKittiHdl64(benchmark::State& state) {
  static const auto scans = kitti_scans();
  downsample(state, scans);
}
void BM_DownsampleSimOs0_128(benchmark::State& state) {
  static const auto scans = os0_scans();
  downsample(state, scans);
}

// The opt-in within-sweep deskew (OdometryConfig::deskew_within_sweep): its cost on the same scans.
gpinit::LidarFrontendConfig within_sweep_config() {
  gpinit::LidarFrontendConfig c;
  c.odometry.deskew_within_sweep = true;
  return c;
}
void BM_FrontendWithinSweepKittiHdl64(benchmark::State& state) {
  static const auto scans = kitti_scans();
  gpinit::LidarFrontend front(within_sweep_config());
  run(state, scans, front);
}
void BM_FrontendWithinSweepSimOs0_128(benchmark::State& state) {
  static const auto scans = os0_scans();
  gpinit::LidarFrontend front(within_sweep_config());
  run(state, scans, front);
}

BENCHMARK(BM_FrontendKittiHdl64)->Unit(benchmark::kMillisecond)->Iterations(60);
BENCHMARK(BM_FrontendWithinSweepKittiHdl64)->Unit(benchmark::kMillisecond)->Iterations(60);
BENCHMARK(BM_FrontendWithinSweepSimOs0_128)->Unit(benchmark::kMillisecond)->Iterations(60);
BENCHMARK(BM_FrontendSimOs0_128)->Unit(benchmark::kMillisecond)->Iterations(60);
BENCHMARK(BM_OdometryKittiHdl64)->Unit(benchmark::kMillisecond)->Iterations(60);
BENCHMARK(BM_OdometrySimOs0_128)->Unit(benchmark::kMillisecond)->Iterations(60);
BENCHMARK(BM_StagesKittiHdl64)->Unit(benchmark::kMillisecond)->Iterations(60);
BENCHMARK(BM_StagesSimOs0_128)->Unit(benchmark::kMillisecond)->Iterations(60);
BENCHMARK(BM_DownsampleKittiHdl64)->Unit(benchmark::kMillisecond)->Iterations(200);
BENCHMARK(BM_DownsampleSimOs0_128)->Unit(benchmark::kMillisecond)->Iterations(200);

}  // namespace

BENCHMARK_MAIN();
