#pragma once
// ELSED: Enhanced Line SEgment Drawing (Suarez et al. 2022), written from reference/elsed.md.
// Anchors on the gradient ridge, edge drawing with on-line least-squares line fitting, jumps over
// small gaps/junctions validated by the gradient structure tensor, and a final gradient-orientation
// validation. All buffers are allocated at construction for a maximum image size: `detect` does
// no heap allocation after construction (tests/core/test_elsed.cpp counts it).
#include "core/refine/elsed_gradient.hpp"

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <vector>

namespace galibr::refine {

struct ElsedConfig {
  GradientConfig gradient;
  int anchor_threshold = 8;         // margin over the two across-edge neighbours
  int scan_interval = 2;            // anchor search stride in x and y
  int min_line_length = 15;         // pixels to fit/accept a segment
  double line_fit_error = 0.2;      // max mean squared perpendicular distance (px^2) to start one
  double pixel_to_line = 1.5;       // max perpendicular distance (px) of an inlier pixel
  int max_outliers = 3;             // consecutive outliers that end a branch
  bool treat_junctions = true;      // jump over small gaps
  std::array<int, 3> junction_sizes{{5, 7, 9}};  // jump lengths tried (0 = unused slot)
  double junction_eigen_ratio = 10; // sqrt(l1/l2) required in the jumped region
  double junction_angle = 0.1745;   // rad, dominant gradient vs segment normal in the jump
  bool validate = true;             // gradient-orientation validation of each segment
  double validation_angle = 0.15;   // rad
  int max_segments = 8192;          // capacity of the output
};

struct LineSegment {
  float x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  float salience = 0;  // validated pixel count (or length without validation)
  float length() const;
};

// The detector's own BGR(A) -> gray conversion, (29 B + 150 G + 77 R + 128) >> 8, into `gray`
// (same size, CV_8UC1, already allocated by the caller). A caller that keeps images for later
// detection can keep them gray with this and get the same segments as from the colour image.
void elsed_gray(const cv::Mat& bgr, cv::Mat& gray);

class ElsedDetector {
 public:
  ElsedDetector(const ElsedConfig& config, int max_width, int max_height);

  // Detects segments in an 8-bit gray (or BGR, converted into a preallocated buffer) image no
  // larger than the capacity. The returned reference stays valid until the next call.
  const std::vector<LineSegment>& detect(const cv::Mat& image);

  const ElsedConfig& config() const { return config_; }
  int max_width() const { return max_width_; }
  int max_height() const { return max_height_; }
  // Diagnostics of the last call.
  int anchors_found() const { return anchors_found_; }
  int segments_dropped() const { return segments_dropped_; }
  const GradientImages& gradient() const { return grad_; }

 private:
  struct Pixel { std::int32_t x, y; };
  struct LineFit;
  struct Walk;
  enum class Stop { kBorder, kNoGradient, kHitEdge, kOutliers };
  struct Task { Pixel start, prev; };

  int scan_anchors(int anchor_threshold);
  void draw_from_anchor(int x, int y);
  // Draws without a segment from `cur` (already in window_) until a segment forms (true) or stop.
  bool chain(Pixel cur, Pixel prev, bool record_seed, Walk& w, Pixel* seg_cur, Pixel* seg_prev);
  // Extends, jumps and finishes a freshly formed segment; `anchor_back` (if non-null) is the anchor
  // side still to draw from the segment's back end.
  void grow_segment(Walk& w, Pixel cur, Pixel prev, const Task* anchor_back);
  Stop extend(Walk& w, Pixel cur, Pixel prev);
  bool try_jump(Walk& w, Pixel* cur, Pixel* prev);
  void finish_segment(const Walk& w);
  bool validate_segment(const LineSegment& s, float* salience) const;
  void step(int x, int y, int px, int py, int* nx, int* ny) const;

  ElsedConfig config_;
  int max_width_, max_height_;
  int width_ = 0, height_ = 0;
  cv::Mat gray_buffer_;
  GradientImages grad_buffers_, grad_;
  cv::Mat edge_map_buffer_, edge_map_;  // CV_8U pixel labels
  std::vector<Pixel> window_;     // pixels of the current fit window (no segment yet)
  std::vector<Pixel> seed_;       // first pixels drawn from the anchor, reused for the other side
  std::vector<Pixel> outliers_;   // current outlier run
  std::vector<Pixel> jump_;       // tentative pixels of a jump
  std::vector<Task> tasks_;       // restart branches (after a bend)
  std::vector<LineSegment> segments_;
  int anchors_found_ = 0;
  int segments_dropped_ = 0;
};

}  // namespace galibr::refine
