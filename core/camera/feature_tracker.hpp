#pragma once
// Sparse feature tracking with a fixed budget: Shi-Tomasi corners tracked frame to frame by
// pyramidal Lucas-Kanade with a forward-backward check. The image is divided into a grid and each
// cell owns an equal share of the budget; a cell whose live tracks fall below a fraction of its
// share is refilled on that frame, with corners ranked against that cell's own strongest corner
// (not the image's): weakly textured ground such as asphalt beside a bright car still gets its
// features, and ground features, which leave the image fastest, are replaced as they go. A cell
// whose best corner is below an absolute floor (sky, saturation, blur) is left empty.
#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace galibr::camera {

struct FeatureTrackerConfig {
  int max_features = 400;            // fixed budget of live tracks
  int grid_cols = 8;                 // detection grid; each cell owns a share of the budget
  int grid_rows = 6;
  double lower_half_weight = 2.0;    // share of a lower-half cell relative to an upper one (ground
                                     // features die fastest and the ground plane needs the most)
  double quality_level = 0.01;       // Shi-Tomasi quality relative to the cell's strongest corner
  double min_eigen = 2e-4;           // absolute floor on the minimum eigenvalue (OpenCV's normalised units)
  double min_window_isotropy = 0.1;  // lambda_min / lambda_max of the gradients over the LK window:
                                     // a corner of fine texture beside a strong edge (lane marking)
                                     // is tracked as the edge and slides along it - refused
  double min_distance_frac = 0.012;  // minimum corner spacing as a fraction of image width
  int window_px = 21;                // LK window (the LK cost grows with its area)
  int pyramid_levels = 3;
  int lk_iterations = 10;            // per pyramid level (converges in a few at sub-pixel eps)
  double max_fb_error_px = 1.0;      // forward-backward consistency
  double refill_fraction = 0.6;      // refill a cell when its live tracks < fraction * share
  int barren_recheck_frames = 10;    // a cell with nothing above min_eigen is looked at again after this
};

struct Feature {
  std::int64_t id = -1;
  cv::Point2f px;
  int age = 0;  // frames tracked
};

class FeatureTracker {
 public:
  explicit FeatureTracker(const FeatureTrackerConfig& config = {});
  // Tracks into `gray` (8-bit, one channel) and tops the budget up. Returns the live features.
  const std::vector<Feature>& process(const cv::Mat& gray);
  const std::vector<Feature>& features() const { return features_; }
  void reset();

 private:
  void detect(const cv::Mat& gray);
  FeatureTrackerConfig config_;
  std::vector<cv::Mat> prev_pyramid_, pyramid_;
  std::vector<cv::Point2f> prev_, next_, back_;          // per-frame LK buffers (kept: no reallocation)
  std::vector<unsigned char> status_, status_back_;
  cv::Mat eigen_, dilated_, occupied_, gx_, gy_;
  bool isotropic_window(int x, int y) const;
  std::vector<int> count_;
  std::vector<double> share_;
  std::vector<int> barren_;
  struct Candidate {
    float score;
    int x, y;
  };
  std::vector<Candidate> candidates_;
  std::vector<Feature> features_;
  std::int64_t next_id_ = 0;
};

}  // namespace galibr::camera
