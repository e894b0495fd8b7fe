// Camera frame processing (tracking + keyframe SfM), one core: per-frame time at 640x480
// (rendered synthetic ground scene, 30 Hz motion) and at KITTI's 1242x375 (the shared drive
// when present, else a rendered scene of that size). Report the median (--benchmark_repetitions);
// OpenCV runs single-threaded here, so the CPU column is the one-core cost.
#include "core/camera/monocular_sfm.hpp"
#include "core/geometry/se3.hpp"

#include <benchmark/benchmark.h>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

using namespace galibr;

namespace {

cv::Mat texture() {
  cv::Mat n(1024, 1024, CV_32F);
  cv::RNG rng(3);
  rng.fill(n, cv::RNG::UNIFORM, 0.0, 1.0);
  cv::Mat a, b;
  cv::GaussianBlur(n, a, cv::Size(0, 0), 2.0);
  cv::GaussianBlur(n, b, cv::Size(0, 0), 8.0);
  cv::Mat t = a + 0.7 * b, out;
  cv::normalize(t, t, 0, 255, cv::NORM_MINMAX);
  t.convertTo(out, CV_8U);
  return out;
}

// Ground plane z=0 seen by a camera 1.4 m up, looking along +x, pitched down 5 deg.
cv::Mat render_ground(const CameraIntrinsics& K, const cv::Mat& tex, double x) {
  cv::Mat mx(K.height, K.width, CV_32F), my(K.height, K.width, CV_32F);
  const double p = geometry::deg2rad(5);
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      const double a = (u - K.cx) / K.fx, b = (v - K.cy) / K.fy;
      // camera (x right, y down, z fwd) -> world (x fwd, y left, z up), pitched down by p
      const Vec3 d(std::cos(p) - b * std::sin(p), -a, -std::sin(p) - b * std::cos(p));
      if (d.z() >= -1e-3) { mx.at<float>(v, u) = -1e6f; my.at<float>(v, u) = -1e6f; continue; }
      const double t = 1.4 / -d.z();
      const double gx = (x + t * d.x()) * 100, gy = (t * d.y()) * 100;
      mx.at<float>(v, u) = static_cast<float>(std::fmod(std::fmod(gx, 1024) + 1024, 1024));
      my.at<float>(v, u) = static_cast<float>(std::fmod(std::fmod(gy, 1024) + 1024, 1024));
    }
  cv::Mat out;
  cv::remap(tex, out, mx, my, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(128));
  return out;
}

std::vector<cv::Mat> synthetic_frames(const CameraIntrinsics& K, int n, double step) {
  const cv::Mat tex = texture();
  std::vector<cv::Mat> f;
  for (int i = 0; i < n; ++i) f.push_back(render_ground(K, tex, step * i));
  return f;
}

void run_frames(benchmark::State& state, const CameraIntrinsics& K, const std::vector<cv::Mat>& frames, double hz) {
  camera::MonocularSfm sfm(camera::SfmConfig{}, K);
  std::size_t i = 0;
  std::int64_t t = 0;
  for (int w = 0; w < 10; ++w) sfm.process(t += static_cast<std::int64_t>(1e9 / hz), i, frames[i % frames.size()]), ++i;
  for (auto _ : state) {
    sfm.process(t += static_cast<std::int64_t>(1e9 / hz), static_cast<std::uint32_t>(i), frames[i % frames.size()]);
    ++i;
    if (i % frames.size() == 0) sfm = camera::MonocularSfm(camera::SfmConfig{}, K);  // loop restarts the scene
  }
  state.counters["keyframes"] = sfm.keyframes();
}

void BM_CameraFrame_640x480(benchmark::State& state) {
  CameraIntrinsics K;
  K.width = 640; K.height = 480; K.fx = K.fy = 500; K.cx = 319.5; K.cy = 239.5;
  static const auto frames = synthetic_frames(K, 120, 1.2 / 30);
  run_frames(state, K, frames, 30);
}

void BM_CameraFrame_1242x375(benchmark::State& state) {
  CameraIntrinsics K;
  K.width = 1242; K.height = 375; K.fx = K.fy = 721.5377; K.cx = 609.5593; K.cy = 172.854;
  static std::vector<cv::Mat> frames;
  if (frames.empty()) {
    const std::filesystem::path dir =
        std::filesystem::path(GALIBR_SHARED_DATA) / "kitti_raw_2011_09_26/2011_09_26/sfnd_sync/image_02/data";
    for (int i = 0; i < 50; ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "%010d.png", i);
      const cv::Mat img = cv::imread((dir / name).string(), cv::IMREAD_GRAYSCALE);
      if (img.empty()) break;
      frames.push_back(img);
    }
    if (frames.size() < 50) frames = synthetic_frames(K, 60, 2.5 / 10);
  }
  run_frames(state, K, frames, 10);
}

}  // namespace

BENCHMARK(BM_CameraFrame_640x480)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CameraFrame_1242x375)->Unit(benchmark::kMillisecond);
// One core: OpenCV's worker pool off (as in galibrd), so the CPU column is the whole cost of a frame
// and stays meaningful when the machine is loaded.
int main(int argc, char** argv) {
  cv::setNumThreads(0);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
