#pragma once
// Pinhole camera rendered by ray casting: one ray per pixel centre (pixel (u, v) looks along
// K^-1 (u, v, 1), OpenCV convention), 2x2 supersampling on pixels next to a silhouette or depth
// jump (anti-aliased edges at their true sub-pixel place), gamma and Gaussian sensor noise.
// render_rows() fills a band of rows so callers may split a frame across threads; the result
// does not depend on the split (noise is drawn per row).
#include "core/sim/texture.hpp"
#include "core/sim/world.hpp"
#include "core/types.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace galibr::sim {

struct CameraModel {
  CameraIntrinsics intrinsics;
  double noise_sigma = 1.5;  // grey levels (of 255)
  double max_range = 200.0;
  bool supersample_edges = true;
};

// Renders rows [row_begin, row_end) of `image` (CV_8UC3 BGR, already allocated to the camera size).
void render_rows(const World& world, const Style& style, const CameraModel& camera,
                 const Isometry3& T_world_camera, std::uint64_t seed, int row_begin, int row_end,
                 cv::Mat& image);
cv::Mat render(const World& world, const Style& style, const CameraModel& camera,
               const Isometry3& T_world_camera, std::uint64_t seed);
// One exposure: the mean, in linear light and times `gain`, of the views from every pose of
// `exposure` (sub-instants of an open shutter: motion blur along the true image motion); gamma
// and noise are applied once, after the mean. A single pose and gain 1 is the plain render.
void render_rows(const World& world, const Style& style, const CameraModel& camera,
                 const std::vector<Isometry3>& exposure, double gain, std::uint64_t seed, int row_begin,
                 int row_end, cv::Mat& image);
cv::Mat render(const World& world, const Style& style, const CameraModel& camera,
               const std::vector<Isometry3>& exposure, double gain, std::uint64_t seed);

}  // namespace galibr::sim
