#pragma once
// ELSED step 1-2 (reference/elsed.md §1): 5x5 Gaussian blur (sigma 1, integer kernel), 3x3 Sobel,
// L1 magnitude, thresholded magnitude and the edge-direction label. Hand-written so every buffer is
// owned by the caller and reused: no heap allocation and no OpenCV thread pool per frame.
#include <opencv2/core.hpp>

#include <cstdint>

namespace galibr::refine {

// Edge direction labels: kEdgeHorizontal means the gradient is mostly vertical, i.e. the edge runs
// left-right and is drawn along x; kEdgeVertical edges are drawn along y.
inline constexpr std::uint8_t kEdgeHorizontal = 1;
inline constexpr std::uint8_t kEdgeVertical = 2;

struct GradientConfig {
  bool blur = true;               // 5x5 Gaussian, sigma 1
  int gradient_threshold = 30;    // L1 Sobel magnitude below which the pixel is not an edge
};

// Buffers for one image size; `ensure` (re)allocates only when the size grows beyond capacity.
struct GradientImages {
  cv::Mat blurred;   // CV_8U
  cv::Mat tmp;       // CV_16U horizontal blur pass
  cv::Mat dx, dy;    // CV_16S Sobel
  cv::Mat magnitude; // CV_16S |dx|+|dy| (0 where below threshold)
  cv::Mat direction; // CV_8U kEdgeHorizontal / kEdgeVertical (0 where below threshold)
  void ensure(int max_width, int max_height);
};

// Computes the gradient of an 8-bit gray image into `out` (whose Mats become views of the
// preallocated buffers of the image's size). Returns false when the image does not fit.
bool compute_gradient(const GradientConfig& config, const cv::Mat& gray, GradientImages& buffers,
                      GradientImages& out);

}  // namespace galibr::refine
