// ELSED (core/refine) vs OpenCV's LSD on the same images: the KITTI frame 0 of image_02 (when the
// shared data is present) and a simulated image (rendered polygons, 1242x375). Target >= 5x.
//   build-F/bin/bench_elsed --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include "core/refine/elsed_detector.hpp"

#include <benchmark/benchmark.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <random>

namespace {

cv::Mat simulated_image() {
  std::mt19937 rng(7);
  cv::Mat img(375, 1242, CV_8U, cv::Scalar(120));
  std::uniform_real_distribution<double> ux(0, 1242), uy(0, 375), ur(20, 120), ua(0, 6.28);
  std::uniform_int_distribution<int> ug(20, 235), un(3, 7);
  for (int i = 0; i < 40; ++i) {
    const double cx = ux(rng), cy = uy(rng), r = ur(rng), a0 = ua(rng);
    const int n = un(rng);
    std::vector<cv::Point> p;
    for (int k = 0; k < n; ++k)
      p.emplace_back(static_cast<int>(16 * (cx + r * std::cos(a0 + 6.2832 * k / n))),
                     static_cast<int>(16 * (cy + r * std::sin(a0 + 6.2832 * k / n))));
    cv::fillConvexPoly(img, p, cv::Scalar(ug(rng)), cv::LINE_AA, 4);
  }
  cv::Mat noise(img.size(), CV_16S), img16;
  cv::randn(noise, 0, 4.0);
  img.convertTo(img16, CV_16S);
  img16 += noise;
  img16.convertTo(img, CV_8U);
  return img;
}

cv::Mat kitti_image() {
  const std::filesystem::path p = std::filesystem::path(GALIBR_SHARED_DATA) /
                                  "kitti_raw_2011_09_26/2011_09_26/sfnd_sync/image_02/data/0000000000.png";
  if (!std::filesystem::exists(p)) return {};
  return cv::imread(p.string(), cv::IMREAD_GRAYSCALE);
}

const cv::Mat& image(int which) {
  static const cv::Mat kitti = kitti_image();
  static const cv::Mat sim = simulated_image();
  return which == 0 && !kitti.empty() ? kitti : sim;
}

void BM_Elsed(benchmark::State& state) {
  const cv::Mat& img = image(static_cast<int>(state.range(0)));
  if (state.range(0) == 0 && kitti_image().empty()) state.SkipWithError("KITTI image not found");
  galibr::refine::ElsedDetector det({}, img.cols, img.rows);
  std::size_t n = 0;
  for (auto _ : state) {
    n = det.detect(img).size();
    benchmark::DoNotOptimize(n);
  }
  state.counters["segments"] = static_cast<double>(n);
}

void BM_OpenCvLsd(benchmark::State& state) {
  const cv::Mat& img = image(static_cast<int>(state.range(0)));
  if (state.range(0) == 0 && kitti_image().empty()) state.SkipWithError("KITTI image not found");
  auto lsd = cv::createLineSegmentDetector();
  std::vector<cv::Vec4f> lines;
  for (auto _ : state) {
    lsd->detect(img, lines);
    benchmark::DoNotOptimize(lines.data());
  }
  state.counters["segments"] = static_cast<double>(lines.size());
}

}  // namespace

// Arg 0 = KITTI image_02 frame 0, 1 = simulated image.
BENCHMARK(BM_Elsed)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OpenCvLsd)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
