// Reading the shared KITTI raw drive as `galibr calibrate` does: one velodyne .bin (file read,
// per-point ring/time/column) and one image_02 PNG decode per iteration, cycling through the
// drive's files; the image decode also through OpenCV for the ratio. Skipped (state.SkipWithError) when the shared data is absent.
#include "drivers/io/image_file.hpp"
#include "drivers/kitti/kitti_sequence.hpp"
#include "drivers/kitti/kitti_velodyne.hpp"

#include <benchmark/benchmark.h>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <vector>

namespace {
namespace fs = std::filesystem;

const fs::path kDrive = fs::path(GALIBR_SHARED_DATA) / "kitti_raw_2011_09_26/2011_09_26/sfnd_sync";

void BM_ReadKittiVelodyne(benchmark::State& state) {
  const auto files = galibr::drivers::list_files(kDrive / "velodyne_points" / "data", {".bin"});
  if (files.empty()) {
    state.SkipWithError("shared KITTI drive not found");
    return;
  }
  std::size_t i = 0, points = 0;
  galibr::LidarScan scan;  // reused, as `galibr calibrate` does
  for (auto _ : state) {
    galibr::drivers::read_kitti_velodyne(files[i++ % files.size()], 0, 0.1, scan);
    points += scan.points.size();
    benchmark::DoNotOptimize(scan.points.data());
  }
  state.counters["points_per_s"] = benchmark::Counter(static_cast<double>(points), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ReadKittiVelodyne)->Unit(benchmark::kMillisecond);

// One image_02 PNG per iteration through `read` (a cv::Mat from a path), cycling through the drive.
template <typename Read>
void read_kitti_images(benchmark::State& state, Read read) {
  const auto files = galibr::drivers::list_files(kDrive / "image_02" / "data", {".png"});
  if (files.empty()) {
    state.SkipWithError("shared KITTI drive not found");
    return;
  }
  std::size_t i = 0;
  for (auto _ : state) {
    const cv::Mat img = read(files[i++ % files.size()]);
    benchmark::DoNotOptimize(img.data);
  }
}

void BM_ReadKittiImage(benchmark::State& state) {
  read_kitti_images(state, [](const fs::path& f) { return galibr::drivers::read_image_file(f); });
}
BENCHMARK(BM_ReadKittiImage)->Unit(benchmark::kMillisecond);

// The same files through OpenCV's PNG decoder (libpng + zlib), for the ratio to ours.
void BM_ReadKittiImageOpenCv(benchmark::State& state) {
  read_kitti_images(state, [](const fs::path& f) { return cv::imread(f.string(), cv::IMREAD_UNCHANGED); });
}
BENCHMARK(BM_ReadKittiImageOpenCv)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
