#include "core/sim/camera.hpp"

#include "core/sim/rng.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace galibr::sim {
namespace {

struct Sample {
  Vec3 colour;
  int object = -3;
  double t = 0;
};

Sample trace(const World& world, const Style& style, const CameraModel& cam, const Isometry3& T,
             double u, double v) {
  const CameraIntrinsics& K = cam.intrinsics;
  const Vec3 dc((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
  const Vec3 d = (T.linear() * dc).normalized();
  const Hit hit = world.raycast(T.translation(), d, 1e-3, cam.max_range);
  Sample s;
  if (!hit.valid()) {
    s.colour = sky_colour(d);
    s.object = -2;
    s.t = cam.max_range;
    return s;
  }
  const double cos_inc = std::max(0.15, std::abs(hit.normal.dot(d)));
  const double footprint = hit.t / (K.fx * cos_inc);
  s.colour = shade(surface_at(world, hit, style, footprint), hit, style);
  s.object = hit.object;
  s.t = hit.t;
  return s;
}

const std::array<std::uint8_t, 4096>& gamma_lut() {
  static const std::array<std::uint8_t, 4096> lut = [] {
    std::array<std::uint8_t, 4096> l{};
    for (int i = 0; i < 4096; ++i)
      l[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(std::lround(255.0 * std::pow(i / 4095.0, 1.0 / 2.2)));
    return l;
  }();
  return lut;
}

}  // namespace

void render_rows(const World& world, const Style& style, const CameraModel& cam,
                 const std::vector<Isometry3>& exposure, double gain, std::uint64_t seed, int row_begin,
                 int row_end, cv::Mat& image) {
  const int W = cam.intrinsics.width, H = cam.intrinsics.height;
  row_begin = std::max(0, row_begin);
  row_end = std::min(H, row_end);
  if (row_begin >= row_end || exposure.empty()) return;
  const int r0 = std::max(0, row_begin - 1), r1 = std::min(H - 1, row_end);  // with a halo row
  const int nr = r1 - r0 + 1;
  std::vector<Sample> buf(static_cast<std::size_t>(nr) * W);
  std::vector<Vec3> linear(static_cast<std::size_t>(row_end - row_begin) * W, Vec3::Zero());
  auto at = [&](int u, int v) -> const Sample& { return buf[static_cast<std::size_t>(v - r0) * W + u]; };
  auto differs = [](const Sample& a, const Sample& b) {
    return a.object != b.object || std::abs(a.t - b.t) > 0.03 * std::min(a.t, b.t);
  };
  // Linear light, averaged over the exposure's sub-instants (one pose each).
  const double weight = gain / static_cast<double>(exposure.size());
  for (const Isometry3& T : exposure) {
    for (int v = r0; v <= r1; ++v)
      for (int u = 0; u < W; ++u) buf[static_cast<std::size_t>(v - r0) * W + u] = trace(world, style, cam, T, u, v);
    for (int v = row_begin; v < row_end; ++v)
      for (int u = 0; u < W; ++u) {
        const Sample& c = at(u, v);
        Vec3 colour = c.colour;
        if (cam.supersample_edges) {
          bool edge = false;
          if (u > 0 && differs(c, at(u - 1, v))) edge = true;
          if (!edge && u + 1 < W && differs(c, at(u + 1, v))) edge = true;
          if (!edge && v > r0 && differs(c, at(u, v - 1))) edge = true;
          if (!edge && v < r1 && differs(c, at(u, v + 1))) edge = true;
          if (edge) {
            Vec3 sum = Vec3::Zero();
            for (double dv : {-0.25, 0.25})
              for (double du : {-0.25, 0.25}) sum += trace(world, style, cam, T, u + du, v + dv).colour;
            colour = 0.25 * sum;
          }
        }
        linear[static_cast<std::size_t>(v - row_begin) * W + u] += weight * colour;
      }
  }
  const auto& lut = gamma_lut();
  for (int v = row_begin; v < row_end; ++v) {
    Rng rng(stream_id(seed, 0xCA3E, static_cast<std::uint64_t>(v)));
    auto* row = image.ptr<cv::Vec3b>(v);
    for (int u = 0; u < W; ++u) {
      const Vec3& colour = linear[static_cast<std::size_t>(v - row_begin) * W + u];
      cv::Vec3b px;
      for (int ch = 0; ch < 3; ++ch) {
        const double lin = std::clamp(colour[2 - ch], 0.0, 1.0);  // BGR
        double g = lut[static_cast<std::size_t>(std::lround(lin * 4095.0))] + cam.noise_sigma * rng.gaussian();
        px[ch] = static_cast<std::uint8_t>(std::clamp(std::lround(g), 0L, 255L));
      }
      row[u] = px;
    }
  }
}

void render_rows(const World& world, const Style& style, const CameraModel& cam, const Isometry3& T,
                 std::uint64_t seed, int row_begin, int row_end, cv::Mat& image) {
  render_rows(world, style, cam, std::vector<Isometry3>{T}, 1.0, seed, row_begin, row_end, image);
}

cv::Mat render(const World& world, const Style& style, const CameraModel& camera,
               const std::vector<Isometry3>& exposure, double gain, std::uint64_t seed) {
  cv::Mat image(camera.intrinsics.height, camera.intrinsics.width, CV_8UC3);
  render_rows(world, style, camera, exposure, gain, seed, 0, camera.intrinsics.height, image);
  return image;
}

cv::Mat render(const World& world, const Style& style, const CameraModel& camera,
               const Isometry3& T_world_camera, std::uint64_t seed) {
  cv::Mat image(camera.intrinsics.height, camera.intrinsics.width, CV_8UC3);
  render_rows(world, style, camera, T_world_camera, seed, 0, camera.intrinsics.height, image);
  return image;
}

}  // namespace galibr::sim
