#include "core/refine/quality_gates.hpp"

#include <cmath>
#include <cstdio>
#include <string>

namespace galibr::refine {

namespace {
constexpr double kRad2Deg = 180.0 / 3.14159265358979323846;
const char* const kAxis[6] = {"x", "y", "z", "roll", "pitch", "yaw"};

std::string fmt(const char* format, double a, double b) {
  char buf[256];
  std::snprintf(buf, sizeof(buf), format, a, b);
  return buf;
}

GateVerdict fail(ReasonCode code, std::string reason) {
  GateVerdict v;
  v.status = CalibrationStatus::kNotConverged;
  v.reason_code = code;
  v.reason = std::move(reason);
  return v;
}
}  // namespace

GateVerdict evaluate_gates(const QualityGateConfig& c, const QualityFigures& f) {
  if (f.edge_points <= 0 || f.inliers < c.min_edge_points)
    return fail(ReasonCode::kNoEdges,
                "too few matched edge points: " + std::to_string(f.inliers) + " (need " +
                    std::to_string(c.min_edge_points) + ")");
  if (f.segments_used < c.min_segments)
    return fail(ReasonCode::kNoEdges, "too few image line segments matched: " +
                                          std::to_string(f.segments_used) + " (need " +
                                          std::to_string(c.min_segments) + ")");
  if (!f.hessian_ok)
    return fail(ReasonCode::kDegenerateDirection,
                "the edge Hessian is singular: some direction of the extrinsic is not constrained");
  // Observability before sigma: a degenerate direction shows as a tiny figure even when the
  // residuals are small enough to make the sigma look fine.
  for (int i = 0; i < 6; ++i) {
    if (!(f.observability[i] >= c.min_observability))
      return fail(ReasonCode::kDegenerateDirection,
                  std::string("axis ") + kAxis[i] + " is not observable from the matched edges " +
                      fmt("(observability %.3f < %.3f)", f.observability[i], c.min_observability));
  }
  if (f.inlier_ratio < c.min_inlier_ratio)
    return fail(ReasonCode::kNoEdges, fmt("inlier ratio %.2f below %.2f", f.inlier_ratio,
                                          c.min_inlier_ratio));
  if (!(f.residual_px >= 0) || f.residual_px > c.max_residual_px)
    return fail(ReasonCode::kHighUncertainty,
                fmt("edge residual %.2f px above %.2f px", f.residual_px, c.max_residual_px));
  for (int i = 0; i < 3; ++i) {
    if (!(f.sigma[i] >= 0) || f.sigma[i] > c.max_sigma_translation_m)
      return fail(ReasonCode::kHighUncertainty,
                  std::string("sigma ") + kAxis[i] +
                      fmt(" %.1f cm above %.1f cm", f.sigma[i] * 100, c.max_sigma_translation_m * 100));
  }
  for (int i = 3; i < 6; ++i) {
    if (!(f.sigma[i] >= 0) || f.sigma[i] > c.max_sigma_rotation_rad)
      return fail(ReasonCode::kHighUncertainty,
                  std::string("sigma ") + kAxis[i] +
                      fmt(" %.3f deg above %.3f deg", f.sigma[i] * kRad2Deg,
                          c.max_sigma_rotation_rad * kRad2Deg));
  }
  if (c.require_subset_check) {
    if (!f.subset_checked)
      return fail(ReasonCode::kNotEnoughData,
                  "stability across keyframe subsets could not be checked (too few keyframes)");
    if (!f.subset_halves_ok)
      return fail(ReasonCode::kSubsetDisagreement,
                  "one half of the keyframes alone does not hold enough edges to agree");
    if (f.subset_translation_m > c.max_subset_translation_m ||
        f.subset_rotation_rad > c.max_subset_rotation_rad || !(f.subset_translation_m >= 0))
      return fail(ReasonCode::kSubsetDisagreement,
                  fmt("two disjoint keyframe halves disagree by %.1f cm / %.3f deg",
                      f.subset_translation_m * 100, f.subset_rotation_rad * kRad2Deg));
    if (f.subset_full_translation_m > c.max_subset_translation_m ||
        f.subset_full_rotation_rad > c.max_subset_rotation_rad)
      return fail(ReasonCode::kSubsetDisagreement,
                  fmt("the full solution is %.1f cm / %.3f deg from a keyframe half's (the halves found another "
                      "minimum)",
                      f.subset_full_translation_m * 100, f.subset_full_rotation_rad * kRad2Deg));
  }
  GateVerdict ok;
  ok.status = CalibrationStatus::kConverged;
  ok.reason_code = ReasonCode::kNone;
  ok.reason = "edge refinement converged: " + std::to_string(f.inliers) + " edge points on " +
              std::to_string(f.segments_used) + " segments" +
              fmt(", residual %.2f px, halves agree within %.1f cm", f.residual_px,
                  f.subset_translation_m * 100);
  return ok;
}

}  // namespace galibr::refine
