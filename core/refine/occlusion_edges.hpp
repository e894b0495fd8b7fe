#pragma once
// LiDAR occlusion edges seen from the CAMERA (paper §III-C, Fig. 5): non-ground points projected with
// the current extrinsic, z-buffered into a reduced-resolution depth image, and the foreground points
// whose image neighbours are much farther or empty kept as edge points. This finds the silhouette the
// camera sees, not the LiDAR's own depth discontinuities.
#include "core/types.hpp"

#include <Eigen/Core>

#include <vector>

namespace galibr::refine {

struct OcclusionEdgeConfig {
  // Depth image cell size (pixels per cell side). 0 = chosen per call from the data: the smallest
  // size at which the projected non-ground points cover their surfaces densely (the occupied area
  // stops growing when the cells are made larger), so that a walk between the sparse LiDAR samples
  // of one surface does not find "emptiness" there. The LiDAR's angular spacing is about constant in
  // pixels over the image, so one size per image fits all depths.
  int cell_px = 0;
  int max_cell_px = 12;          // upper bound of the automatic size
  double dense_area_ratio = 0.8; // auto: area(C) >= ratio * area(2C) means C is dense enough
  double min_depth_m = 1.0;      // camera-frame depth range kept
  double max_depth_m = 60.0;
  double search_px = 12;         // how far (pixels) along each of 8 directions to look for a neighbour
  double jump_ratio = 0.10;      // background farther than depth*(1+ratio) + jump_min_m ...
  double jump_min_m = 0.5;       // ... counts as an occlusion jump
  bool empty_is_background = true;  // no return within search_cells counts as background (sky, far)
  int min_background_directions = 1;
  int direction_window_cells = 2;  // half-size of the window for the local edge direction (PCA)
  int border_cells = 2;          // ignore edges this close to the image border
  // Emptiness above (below) a point within this angle of the highest (lowest) elevation in the
  // cloud is the LiDAR's own field-of-view limit, not sky: it does not make a silhouette.
  double fov_margin_rad = 0.02;
  // The outermost sampled point lies on average half a sample spacing inside the true silhouette.
  // The spacing along the normal is measured in the depth image (fraction of occupied cells on an
  // inward walk) and the edge point moved outward by half of it (capped). The walk resolves the
  // spacing only when the cells are finer than it: with cells above `max_bias_cell_px` (sparse
  // clouds, automatic size) no correction is applied — there it over-corrected (objects grew, the
  // camera-z translation followed; measured on KITTI and simulated car_urban, README "Edge refinement").
  bool correct_sampling_bias = true;
  int max_bias_cell_px = 2;
  double max_bias_correction_px = 4.0;
  // Sampling-gap shift for cells above `max_bias_cell_px` (0 = off): within each silhouette cell
  // the gap along the normal between the outermost foreground sample and the next distinct one
  // (more than `gap_distinct_px` further in) estimates the local sample spacing there (rings,
  // columns and the accumulated scans interleaved between them), whatever the cell size; the edge
  // point is moved outward by this fraction of it (capped by max_bias_correction_px). For samples
  // with a random phase the outermost lies on average this far inside the true silhouette: half the
  // gap for a regular lattice, the whole gap for uniformly scattered samples. Default 1 (tenth
  // session; was 0): against 0 it lowered the refined extrinsic's largest translation error on 15 of
  // 22 simulations (200-scan car_urban / car_rural / rover_yard 1-3; unseen 60-scan car_urban /
  // car_rural / rover_yard / quadruped_forest 9-11) and on KITTI (5.0 -> 2.6 cm), 0 wrong answers
  // either way; car_rural got worse (basins there, README "Edge refinement").
  double gap_shift_fraction = 1.0;
  double gap_distinct_px = 0.25;
  // Ring-step model of near-horizontal silhouettes (tops and bottoms: normal within 45 deg of the
  // image vertical), 0 = off. A spinning LiDAR samples such an edge only on its scan lines: the
  // outermost line hit lies between 0 and one line step inside the true edge (the next line up
  // misses), on average half a step for a random phase, and the sampling-gap shift above, measured
  // within one cell, sees the spread along one line there, not the step. With `ring_step_rad` (the
  // sensor's line spacing in elevation, e.g. measured by the odometry) such points are moved outward
  // by `ring_shift_fraction` of one line step seen from the LiDAR at the point and projected on the
  // normal, when that exceeds the gap shift (capped by max_bias_correction_px). The calibrator passes
  // the odometry's measured line spacing. Off by default (eleventh session, README "Edge refinement"):
  // at the truth it removes the pull of car tops (glass cabins 2.4-2.6 px low, half a 6 px step) and on
  // car_urban the height bias (200-scan seeds 1-3 y -1.52/-1.25/-1.72 -> +0.43/+0.90/-0.62 cm), but
  // rounded and false (ground-fragment) tops are not half a step low: it over-corrects there
  // (quadruped_forest y up to +6.5 cm, KITTI y -0.32 -> +1.49 cm; unseen median y -0.87 -> +0.92 cm).
  double ring_step_rad = 0;
  double ring_shift_fraction = 0;
  // Phase-counted variant: the accumulated scans sample the edge at K distinct line phases (elevations
  // seen from the LiDAR within one step below the outermost sample, in the cell and the next one
  // inward, counted when more than step / 8 apart); the outermost of K uniform phases lies on average
  // step / (K + 1) inside, so the shift is 2 x ring_shift_fraction x step / (K + 1) (K = 1: as above).
  bool ring_phase_count = false;
};

struct OcclusionEdgePoint {
  Eigen::Vector3f p_lidar = Eigen::Vector3f::Zero();  // the foreground point, LiDAR frame
  Eigen::Vector2f pixel = Eigen::Vector2f::Zero();    // projection with the extrinsic used
  Eigen::Vector2f tangent = Eigen::Vector2f::UnitX(); // local silhouette direction in the image
  Eigen::Vector2f normal = Eigen::Vector2f::UnitY();  // towards the background
  float depth = 0;                                    // camera-frame z (m)
  float spacing_px = 0;  // estimated sample spacing along the normal (px)
  bool tangent_valid = false;  // false when the local silhouette has no clear direction
};

// Reusable extractor (depth image buffers kept between calls).
// The cloud's elevation range as tan(elevation) = z / horizontal range (LiDAR frame): the sensor's
// own vertical field of view, which extract() needs. It depends on the points only, not on the
// extrinsic: a caller extracting one cloud many times computes it once (elevation_tan_range()).
struct ElevationTanRange {
  float min = 1e9f, max = -1e9f;
};
ElevationTanRange elevation_tan_range(const std::vector<Eigen::Vector3f>& points_lidar);

class OcclusionEdgeExtractor {
 public:
  explicit OcclusionEdgeExtractor(const OcclusionEdgeConfig& config = {}) : config_(config) {}
  // Pinhole projection (distortion is handled on the image side by the refiner).
  // `background_lidar` (optional, e.g. ground points) fills the depth image but never yields edge
  // points, so an object standing on the ground has no false silhouette at its foot.
  // `cell_px` > 0 fixes the depth-image cell size for this call (e.g. one chosen once per keyframe
  // with choose_cell_size(): it depends on the LiDAR's sampling, hardly on the extrinsic);
  // 0 = config().cell_px, or automatic when that is 0.
  // `elevation` (optional): elevation_tan_range(points_lidar), computed here when null.
  void extract(const CameraIntrinsics& intrinsics, const std::vector<Eigen::Vector3f>& points_lidar,
               const Isometry3& T_camera_lidar, std::vector<OcclusionEdgePoint>& out,
               const std::vector<Eigen::Vector3f>* background_lidar = nullptr, int cell_px = 0,
               const ElevationTanRange* elevation = nullptr);
  // The automatic cell size (see OcclusionEdgeConfig::cell_px) for these points and extrinsic.
  int choose_cell_size(const CameraIntrinsics& intrinsics, const std::vector<Eigen::Vector3f>& points_lidar,
                       const Isometry3& T_camera_lidar);
  const OcclusionEdgeConfig& config() const { return config_; }
  int last_cell_px() const { return cell_; }  // cell size used by the last extract()

 private:
  OcclusionEdgeConfig config_;
  // Projects every point once and keeps those inside depth range and image (visible_).
  void project(const CameraIntrinsics& K, const std::vector<Eigen::Vector3f>& pts, const Isometry3& T);
  int choose_cell_from_projection(const CameraIntrinsics& K);
  // The points of the last project() inside depth range and image, in point order: pixel (u, v),
  // depth z (camera frame) and the point's index; the depth-image cell of each (set by extract()).
  struct Visible {
    float u, v, z;
    int index;
  };
  std::vector<Visible> visible_;
  std::vector<std::size_t> visible_cell_;
  // Cell column / row of each pixel column / row (x / cell, y / cell: a look-up, no division per point).
  std::vector<int> col_cell_, row_cell_;
  void set_cell_tables(const CameraIntrinsics& K, int cell);
  int gw_ = 0, gh_ = 0, cell_ = 1;
  std::vector<unsigned char> occupancy_;
  std::vector<double> area_memo_;  // choose_cell_from_projection: area per cell size
  std::vector<float> depth_;      // per cell, +inf when empty
  std::vector<float> score_;      // outermost-point score per silhouette cell
  std::vector<float> score2_;     // the next distinct score in the cell (sampling-gap shift)
  std::vector<int> index_;        // point index of the nearest point per cell, -1 when empty
  std::vector<unsigned char> edge_;
  std::vector<Eigen::Vector2f> normal_;
  std::vector<float> phase_el_;               // ring_phase_count: distinct elevations per cell (kMaxPhases)
  std::vector<unsigned char> phase_n_;        // how many of them
};

}  // namespace galibr::refine
