#include "core/refine/edge_refiner.hpp"

#include "core/geometry/se3.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <memory>

namespace galibr::refine {

namespace {

using geometry::Vec6;
using Mat6 = Eigen::Matrix<double, 6, 6>;
// Parameters: the left perturbation of the extrinsic (tx ty tz, rx ry rz) and the time offset dt.
using Vec7 = Eigen::Matrix<double, 7, 1>;
using Mat7 = Eigen::Matrix<double, 7, 7>;
using Row7 = Eigen::Matrix<double, 1, 7>;

// An image segment in ideal (undistorted pinhole) pixel coordinates.
struct Seg {
  Eigen::Vector2d a, d, n;  // start, unit direction, unit normal
  double length = 0;
};

// Segments of one keyframe with a coarse bucket grid for radius queries.
struct KeyframeLines {
  std::vector<Seg> segs;
  int cell = 16, gw = 0, gh = 0;
  std::vector<std::vector<int>> grid;
  std::vector<int> visit;  // per segment: last query stamp
  int stamp = 0;
};

struct EdgeSample {
  Eigen::Vector3d p;        // LiDAR frame
  Eigen::Vector2d tangent;  // image direction at extraction
  Eigen::Vector3d motion = Eigen::Vector3d::Zero();  // v + w x p: the point's apparent velocity (m/s)
};

struct Match {
  int kf = 0, point = 0, seg = 0;
};

bool has_distortion(const CameraIntrinsics& K) {
  for (double d : K.distortion)
    if (d != 0.0) return true;
  return false;
}

void build_lines(const std::vector<LineSegment>& found, const CameraIntrinsics& K, double min_len,
                 KeyframeLines& out) {
  out.segs.clear();
  std::vector<cv::Point2f> ends;
  ends.reserve(found.size() * 2);
  for (const auto& s : found) {
    if (s.length() < min_len) continue;
    ends.emplace_back(s.x0, s.y0);
    ends.emplace_back(s.x1, s.y1);
  }
  if (has_distortion(K) && !ends.empty()) {
    cv::Mat Km = (cv::Mat_<double>(3, 3) << K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1);
    std::vector<cv::Point2f> und;
    cv::undistortPoints(ends, und, Km, K.distortion, cv::noArray(), Km);
    ends = und;
  }
  for (std::size_t i = 0; i + 1 < ends.size(); i += 2) {
    Seg g;
    g.a = Eigen::Vector2d(ends[i].x, ends[i].y);
    const Eigen::Vector2d b(ends[i + 1].x, ends[i + 1].y);
    g.length = (b - g.a).norm();
    if (!(g.length > 1.0)) continue;
    g.d = (b - g.a) / g.length;
    g.n = Eigen::Vector2d(-g.d.y(), g.d.x());
    out.segs.push_back(g);
  }
  out.gw = (K.width + out.cell - 1) / out.cell + 1;
  out.gh = (K.height + out.cell - 1) / out.cell + 1;
  out.grid.assign(static_cast<std::size_t>(out.gw) * out.gh, {});
  for (std::size_t s = 0; s < out.segs.size(); ++s) {
    const Seg& g = out.segs[s];
    int last = -1;
    for (double t = 0; t <= g.length + 0.5 * out.cell; t += 0.5 * out.cell) {
      const Eigen::Vector2d p = g.a + std::min(t, g.length) * g.d;
      const int cx = static_cast<int>(std::floor(p.x() / out.cell)), cy = static_cast<int>(std::floor(p.y() / out.cell));
      if (cx < 0 || cy < 0 || cx >= out.gw || cy >= out.gh) continue;
      const int k = cy * out.gw + cx;
      if (k == last) continue;
      auto& bucket = out.grid[static_cast<std::size_t>(k)];
      if (bucket.empty() || bucket.back() != static_cast<int>(s)) bucket.push_back(static_cast<int>(s));
      last = k;
    }
  }
  out.visit.assign(out.segs.size(), -1);
}

// Orientation-binned distance transforms of one keyframe's segments (basin search): half
// resolution, kChamferBins bins of segment direction over 180 deg; a segment is drawn into its own
// bin and the nearer neighbouring one, so a point looks up the bin of its tangent and finds the
// segments within about +-1 bin of it. Stored as uint8, distance in full-resolution px x 8
// (capped at 31.9 px; the search truncates far below that).
constexpr int kChamferBins = 4;
constexpr int kChamferScale = 2;
struct ChamferMaps {
  std::array<cv::Mat, kChamferBins> dt;  // CV_8U, kChamferScale x smaller than the image
};

int chamfer_bin(double dx, double dy, double* frac) {
  double a = std::atan2(dy, dx);
  if (a < 0) a += M_PI;
  if (a >= M_PI) a -= M_PI;
  const double u = a / (M_PI / kChamferBins);
  const int b = std::min(kChamferBins - 1, static_cast<int>(u));
  if (frac != nullptr) *frac = u - b;
  return b;
}

void build_chamfer(const KeyframeLines& L, const CameraIntrinsics& K, ChamferMaps& out) {
  const int w = (K.width + kChamferScale - 1) / kChamferScale, h = (K.height + kChamferScale - 1) / kChamferScale;
  std::array<cv::Mat, kChamferBins> mask;
  for (auto& m : mask) m = cv::Mat(h, w, CV_8U, cv::Scalar(255));
  for (const Seg& g : L.segs) {
    double frac = 0;
    const int b = chamfer_bin(g.d.x(), g.d.y(), &frac);
    const int nb = (b + (frac < 0.5 ? kChamferBins - 1 : 1)) % kChamferBins;
    const Eigen::Vector2d e = g.a + g.length * g.d;
    const cv::Point p0(static_cast<int>(std::lround(g.a.x() / kChamferScale)), static_cast<int>(std::lround(g.a.y() / kChamferScale)));
    const cv::Point p1(static_cast<int>(std::lround(e.x() / kChamferScale)), static_cast<int>(std::lround(e.y() / kChamferScale)));
    cv::line(mask[static_cast<std::size_t>(b)], p0, p1, cv::Scalar(0), 1);
    cv::line(mask[static_cast<std::size_t>(nb)], p0, p1, cv::Scalar(0), 1);
  }
  cv::Mat d;
  for (int b = 0; b < kChamferBins; ++b) {
    cv::distanceTransform(mask[static_cast<std::size_t>(b)], d, cv::DIST_L2, cv::DIST_MASK_PRECISE);
    d.convertTo(out.dt[static_cast<std::size_t>(b)], CV_8U, 8.0 * kChamferScale);  // saturates at 255
  }
}

// Nearest compatible segment within `radius` of pixel p (tangent t); -1 when none.
int associate(KeyframeLines& L, const Eigen::Vector2d& p, const Eigen::Vector2d& t, double radius,
              double cos_angle, double end_margin) {
  const int r = static_cast<int>(std::ceil(radius / L.cell));
  const int cx = static_cast<int>(std::floor(p.x() / L.cell)), cy = static_cast<int>(std::floor(p.y() / L.cell));
  // Locals: the visit stamps are ints like L's fields, so the compiler reloads the fields through
  // every store unless they are held here.
  const int stamp = ++L.stamp;
  int* const visit = L.visit.data();
  const Seg* const segs = L.segs.data();
  const std::vector<int>* const grid = L.grid.data();
  const int gw = L.gw;
  int best = -1;
  double best_d = radius;
  for (int y = std::max(0, cy - r); y <= std::min(L.gh - 1, cy + r); ++y)
    for (int x = std::max(0, cx - r); x <= std::min(gw - 1, cx + r); ++x)
      for (int s : grid[static_cast<std::size_t>(y) * gw + x]) {
        if (visit[s] == stamp) continue;
        visit[s] = stamp;
        const Seg& g = segs[s];
        if (std::abs(t.dot(g.d)) < cos_angle) continue;
        const Eigen::Vector2d v = p - g.a;
        const double along = v.dot(g.d);
        if (along < -end_margin || along > g.length + end_margin) continue;
        const double perp = std::abs(v.dot(g.n));
        if (perp < best_d) {
          best_d = perp;
          best = s;
        }
      }
  return best;
}

struct Problem {
  const RefineConfig* config = nullptr;
  const CameraIntrinsics* K = nullptr;
  std::vector<KeyframeLines>* lines = nullptr;
  const std::vector<RefineKeyframe>* keyframes = nullptr;
  const std::vector<int>* cell_px = nullptr;  // per keyframe: depth-image cell size (chosen once)
  const std::vector<ElevationTanRange>* elevation = nullptr;  // per keyframe: its cloud's elevation range
  // Scratch shared by every extraction of every solve (buffers kept between levels, not re-allocated).
  OcclusionEdgeExtractor* extractor = nullptr;
  std::vector<OcclusionEdgePoint>* edges = nullptr;
  std::vector<int> kf_ids;  // which keyframes take part
  bool estimate_dt = false;  // the time offset is a parameter (else held at 0)
  double prior_lambda = 0;   // LM weight of the time-offset prior (px^2 / s^2)
  // Basin search (RefineConfig::basin_search): per-keyframe chamfer maps and the search range per
  // camera translation axis (0 = axis not searched); no search when every range is 0.
  const std::vector<ChamferMaps>* chamfer = nullptr;
  Vec3 search_range_m = Vec3::Zero();
  // Parameters the coarse levels (radius > rotation_only_above_px) solve for: the rotation, or with
  // RefineConfig::coarse_levels_solve_weak_translation the start's weak translation axes.
  std::array<bool, 6> coarse_free{{false, false, false, true, true, true}};
};

struct Linearisation {
  Mat7 H = Mat7::Zero();
  Vec7 g = Vec7::Zero();
  double cost = 0;
  int n = 0;
  double sum_r2 = 0;
};

// Residual (signed point-to-line distance, px) and its Jacobian w.r.t. the left perturbation and
// the time offset: the point is seen at p - dt * motion (LiDAR frame at image stamp + dt).
bool residual(const CameraIntrinsics& K, const Isometry3& T, double dt, const EdgeSample& sample, const Seg& g,
              double* r, Row7* J) {
  const Eigen::Vector3d q = T * (sample.p - dt * sample.motion);
  if (q.z() < 0.1) return false;
  const double iz = 1.0 / q.z();
  const Eigen::Vector2d px(K.fx * q.x() * iz + K.cx, K.fy * q.y() * iz + K.cy);
  *r = (px - g.a).dot(g.n);
  if (J != nullptr) {
    Eigen::Matrix<double, 2, 3> dp;
    dp << K.fx * iz, 0, -K.fx * q.x() * iz * iz, 0, K.fy * iz, -K.fy * q.y() * iz * iz;
    const Eigen::Matrix<double, 1, 3> a = g.n.transpose() * dp;
    J->head<3>() = a;
    J->segment<3>(3) = -a * geometry::skew(q);  // d(q)/d(phi) = -[q]x
    (*J)(6) = -a.dot(T.linear() * sample.motion);  // d(q)/d(dt) = -R * motion
  }
  return true;
}

// Robust kernel: Huber (convex) or Cauchy (redescending: far, wrong associations lose their pull).
double kernel_weight(double r, double k, bool cauchy) {
  const double a = std::abs(r);
  if (cauchy) return 1.0 / (1.0 + (r / k) * (r / k));
  return a <= k ? 1.0 : k / a;
}
double kernel_cost(double r, double k, bool cauchy) {
  const double a = std::abs(r);
  if (cauchy) return 0.5 * k * k * std::log1p((r / k) * (r / k));
  return a <= k ? 0.5 * r * r : k * (a - 0.5 * k);
}

struct LevelState {
  std::vector<std::vector<EdgeSample>> samples;  // per keyframe (index into problem.kf_ids)
  std::vector<Match> matches;
  int edge_points = 0;
};

void extract_samples(const Problem& P, const Isometry3& T, double dt, LevelState& st) {
  const RefineConfig& c = *P.config;
  OcclusionEdgeExtractor& ex = *P.extractor;
  std::vector<OcclusionEdgePoint>& edges = *P.edges;
  st.samples.assign(P.kf_ids.size(), {});
  st.edge_points = 0;
  for (std::size_t i = 0; i < P.kf_ids.size(); ++i) {
    const RefineKeyframe& kf = (*P.keyframes)[static_cast<std::size_t>(P.kf_ids[i])];
    const int cell = P.cell_px != nullptr ? (*P.cell_px)[static_cast<std::size_t>(P.kf_ids[i])] : 0;
    // The silhouettes as the camera sees them at stamp + dt: the keyframe shifted by -dt * v (the
    // rotation's share, dt * w x p, is a fraction of a pixel at these dt and is left out here; the
    // residuals below use the full motion).
    Isometry3 T_view = T;
    if (P.estimate_dt && kf.has_motion) T_view.translation() -= dt * (T.linear() * kf.velocity);
    const ElevationTanRange* elevation =
        P.elevation != nullptr ? &(*P.elevation)[static_cast<std::size_t>(P.kf_ids[i])] : nullptr;
    ex.extract(*P.K, kf.points, T_view, edges, kf.ground.empty() ? nullptr : &kf.ground, cell, elevation);
    int valid = 0;
    // Top silhouettes (background above: image normal within 45 deg of up), when switched off.
    auto is_top = [&c](const OcclusionEdgePoint& e) { return !c.use_top_silhouettes && e.normal.y() < -0.7071f; };
    for (const auto& e : edges) valid += e.tangent_valid && !is_top(e) ? 1 : 0;
    const int cap = std::max(1, c.max_points_per_keyframe);
    const double stride = valid > cap ? static_cast<double>(valid) / cap : 1.0;
    double next = 0;
    int k = 0;
    auto& out = st.samples[i];
    for (const auto& e : edges) {
      if (!e.tangent_valid || is_top(e)) continue;
      if (k++ < next) continue;
      next += stride;
      EdgeSample sample{e.p_lidar.cast<double>(), e.tangent.cast<double>()};
      if (P.estimate_dt && kf.has_motion) sample.motion = kf.velocity + kf.angular_velocity.cross(sample.p);
      out.push_back(sample);
    }
    st.edge_points += static_cast<int>(out.size());
  }
}

void associate_all(const Problem& P, const Isometry3& T, double dt, double radius, LevelState& st) {
  const RefineConfig& c = *P.config;
  const double cos_angle = std::cos(c.max_angle_rad);
  st.matches.clear();
  const Mat3 R = T.linear();
  for (std::size_t i = 0; i < P.kf_ids.size(); ++i) {
    KeyframeLines& L = (*P.lines)[static_cast<std::size_t>(P.kf_ids[i])];
    const auto& S = st.samples[i];
    for (std::size_t j = 0; j < S.size(); ++j) {
      const Eigen::Vector3d q = T * (S[j].p - dt * S[j].motion);
      if (q.z() < 0.1) continue;
      const Eigen::Vector2d px(P.K->fx * q.x() / q.z() + P.K->cx, P.K->fy * q.y() / q.z() + P.K->cy);
      // Rotate the tangent with the change of extrinsic since extraction (small; keep as is).
      (void)R;
      const int s = associate(L, px, S[j].tangent, radius, cos_angle, c.segment_end_margin_px);
      if (s >= 0) st.matches.push_back({static_cast<int>(i), static_cast<int>(j), s});
    }
  }
}

Linearisation linearise(const Problem& P, const Isometry3& T, double dt, const LevelState& st, double k,
                        bool jacobian) {
  Linearisation L;
  for (const Match& m : st.matches) {
    const Seg& g = (*P.lines)[static_cast<std::size_t>(P.kf_ids[static_cast<std::size_t>(m.kf)])]
                       .segs[static_cast<std::size_t>(m.seg)];
    double r;
    Row7 J;
    if (!residual(*P.K, T, dt, st.samples[static_cast<std::size_t>(m.kf)][static_cast<std::size_t>(m.point)], g, &r,
                  jacobian ? &J : nullptr))
      continue;
    L.cost += kernel_cost(r, k, P.config->cauchy);
    L.n += 1;
    L.sum_r2 += r * r;
    if (jacobian) {
      const double w = kernel_weight(r, k, P.config->cauchy);
      L.H.noalias() += w * J.transpose() * J;
      L.g.noalias() += w * J.transpose() * r;
    }
  }
  // The time offset's prior, N(0, sigma^2), in the residuals' units (Problem::prior_lambda).
  if (P.estimate_dt) {
    L.cost += 0.5 * P.prior_lambda * dt * dt;
    L.H(6, 6) += P.prior_lambda;
    L.g(6) += P.prior_lambda * dt;
  }
  return L;
}

struct SolveOutcome {
  Isometry3 T = Isometry3::Identity();
  double dt = 0;  // time offset (s), 0 when not estimated
  LevelState final_state;
  double final_radius = 0;
  int iterations = 0;
  int levels = 0;
  std::vector<LevelStats> level_stats;
  bool searched = false;
  Vec3 search_offset = Vec3::Zero();
  int search_candidates = 0;
};

// Basin search: the camera-frame translation offset, over P.search_range_m, minimising the
// truncated chamfer cost of the samples at T (mean over points of min(d, tau)^2, tau for points
// off the image or behind the camera). Coarse grid over the whole range, then a fine grid around
// the coarse best. Returns the offset; *candidates counts the costs evaluated.
Vec3 basin_search(const Problem& P, const Isometry3& T, const LevelState& st, int* candidates) {
  const RefineConfig& c = *P.config;
  const CameraIntrinsics& K = *P.K;
  struct Pt {
    Eigen::Vector3d q;  // camera frame at T
    int kf = 0, bin = 0;
  };
  std::vector<Pt> pts;
  for (std::size_t i = 0; i < st.samples.size(); ++i) {
    const auto& S = st.samples[i];
    const int cap = std::max(1, c.basin_search_points_per_keyframe);
    const double stride = S.size() > static_cast<std::size_t>(cap) ? static_cast<double>(S.size()) / cap : 1.0;
    for (double x = 0; x < static_cast<double>(S.size()); x += stride) {
      const EdgeSample& e = S[static_cast<std::size_t>(x)];
      pts.push_back({T * e.p, P.kf_ids[i], chamfer_bin(e.tangent.x(), e.tangent.y(), nullptr)});
    }
  }
  *candidates = 0;
  if (pts.empty()) return Vec3::Zero();
  const double tau = c.basin_search_truncation_px, tau2 = tau * tau;
  auto cost = [&](const Vec3& off) {
    double sum = 0;
    for (const Pt& p : pts) {
      const Eigen::Vector3d q = p.q + off;
      if (q.z() < 0.1) { sum += tau2; continue; }
      const double u = (K.fx * q.x() / q.z() + K.cx) / kChamferScale, v = (K.fy * q.y() / q.z() + K.cy) / kChamferScale;
      const cv::Mat& m = (*P.chamfer)[static_cast<std::size_t>(p.kf)].dt[static_cast<std::size_t>(p.bin)];
      const int x = static_cast<int>(u), y = static_cast<int>(v);
      if (u < 0 || v < 0 || x >= m.cols || y >= m.rows) { sum += tau2; continue; }
      const double d = std::min(tau, m.at<std::uint8_t>(y, x) / 8.0);
      sum += d * d;
    }
    ++*candidates;
    return sum / static_cast<double>(pts.size());
  };
  // Grid over the searched axes around `centre`: +-n steps of `step` (n per axis from `half`).
  auto grid = [&](const Vec3& centre, const Vec3& half, double step, Vec3* best, double* best_cost) {
    int n[3];
    for (int a = 0; a < 3; ++a) n[a] = half(a) > 0 ? static_cast<int>(std::floor(half(a) / step + 1e-9)) : 0;
    for (int i = -n[0]; i <= n[0]; ++i)
      for (int j = -n[1]; j <= n[1]; ++j)
        for (int k = -n[2]; k <= n[2]; ++k) {
          const Vec3 off = centre + step * Vec3(i, j, k);
          const double cc = cost(off);
          if (cc < *best_cost) {
            *best_cost = cc;
            *best = off;
          }
        }
  };
  Vec3 best = Vec3::Zero();
  double best_cost = cost(best);
  grid(Vec3::Zero(), P.search_range_m, c.basin_search_coarse_step_m, &best, &best_cost);
  Vec3 fine_half = Vec3::Zero();
  for (int a = 0; a < 3; ++a) fine_half(a) = P.search_range_m(a) > 0 ? c.basin_search_coarse_step_m : 0.0;
  grid(best, fine_half, c.basin_search_fine_step_m, &best, &best_cost);
  return best;
}

// Coarse-to-fine from T_init over every level.
SolveOutcome solve(const Problem& P, const Isometry3& T_init) {
  const RefineConfig& c = *P.config;
  SolveOutcome out;
  Isometry3 T = T_init;
  double dt = 0;
  const bool search = P.config->basin_search && P.chamfer != nullptr && (P.search_range_m.array() > 0).any();
  for (double radius : c.search_radii_px) {
    LevelState st;
    extract_samples(P, T, dt, st);  // occlusion edges recomputed with the current estimate
    if (search && !out.searched && radius <= c.rotation_only_above_px) {
      // First level that moves the translation: search the weak axes first (the rotation-only
      // levels before it have aligned the rotation), then extract the edges again there.
      out.search_offset = basin_search(P, T, st, &out.search_candidates);
      out.searched = true;
      T.translation() += out.search_offset;
      extract_samples(P, T, dt, st);
    }
    const double k = std::max(c.huber_min_px, c.huber_fraction * radius);
    double lambda = 1e-3;
    const int iterations_before = out.iterations;
    // Re-association every `reassociate_every` LM steps (it dominated the time when done every step),
    // and always before a level is declared done: a level ends only on a small (or rejected) step
    // taken with fresh associations.
    bool need_association = true;
    int since_association = 0;
    for (int it = 0; it < c.iterations_per_level; ++it) {
      bool fresh = false;
      if (need_association || since_association >= std::max(1, c.reassociate_every)) {
        associate_all(P, T, dt, radius, st);
        need_association = false;
        since_association = 0;
        fresh = true;
        if (st.matches.size() < 12) break;
      }
      const Linearisation L = linearise(P, T, dt, st, k, true);
      bool accepted = false;
      Vec7 delta = Vec7::Zero();
      for (int trial = 0; trial < 6 && !accepted; ++trial) {
        Mat7 A = L.H;
        const double floor_t = 1e-6 * std::max(1e-12, L.H.topLeftCorner<3, 3>().diagonal().maxCoeff());
        const double floor_r = 1e-6 * std::max(1e-12, L.H.block<3, 3>(3, 3).diagonal().maxCoeff());
        for (int d = 0; d < 6; ++d) A(d, d) += lambda * std::max(L.H(d, d), d < 3 ? floor_t : floor_r) + (d < 3 ? floor_t : floor_r);
        A(6, 6) += lambda * L.H(6, 6);
        delta.setZero();
        if (radius > c.rotation_only_above_px) {
          // Coarse levels: rotation only (or the start's weak translation axes, Problem::coarse_free).
          // At 1.5-2 deg start errors the rotation dominates the pixel offsets; letting the weakly
          // observed translation follow wrong coarse associations drags it into a false minimum.
          // The time offset (a translation-like shift) waits too.
          int free_axes[6];
          int nf = 0;
          for (int a = 0; a < 6; ++a)
            if (P.coarse_free[static_cast<std::size_t>(a)]) free_axes[nf++] = a;
          Mat6 Af = Mat6::Identity();
          Vec6 gf = Vec6::Zero();
          for (int a = 0; a < nf; ++a) {
            gf(a) = -L.g(free_axes[a]);
            for (int b = 0; b < nf; ++b) Af(a, b) = A(free_axes[a], free_axes[b]);
          }
          const Vec6 x = Af.ldlt().solve(gf);  // the unused rows are identity: zero there
          for (int a = 0; a < nf; ++a) delta(free_axes[a]) = x(a);
        } else if (P.estimate_dt) {
          delta = A.ldlt().solve(-L.g);
        } else {
          delta.head<6>() = A.topLeftCorner<6, 6>().ldlt().solve(-L.g.head<6>());
        }
        if (!delta.allFinite()) { lambda *= 10; continue; }
        // Trust region: a step never moves more than 10 cm / 1 degree / max_time_offset_step_s.
        const double scale = std::max({1.0, delta.head<3>().norm() / 0.1, delta.segment<3>(3).norm() / geometry::deg2rad(1.0),
                                       std::abs(delta(6)) / std::max(1e-6, c.max_time_offset_step_s)});
        delta /= scale;
        const Vec6 d6 = delta.head<6>();
        const Isometry3 T_new = geometry::se3_exp(d6) * T;
        const double dt_new = dt + delta(6);
        const Linearisation Ln = linearise(P, T_new, dt_new, st, k, false);
        if (Ln.cost < L.cost) {
          T = T_new;
          dt = dt_new;
          lambda = std::max(1e-7, lambda / 3);
          accepted = true;
          // The reweighted (IRLS) Gauss-Newton step of a redescending kernel undershoots: with
          // fixed associations successive steps shrink by ~0.6 along one direction. Extend the
          // step while the cost keeps falling (cost-only evaluations, no association).
          double best = Ln.cost;
          for (int e = 0; e < c.step_extensions; ++e) {
            const Isometry3 T_ext = geometry::se3_exp(d6) * T;
            const double dt_ext = dt + delta(6);
            const double ce = linearise(P, T_ext, dt_ext, st, k, false).cost;
            if (!(ce < best)) break;
            best = ce;
            T = T_ext;
            dt = dt_ext;
          }
        } else {
          lambda *= 4;
        }
      }
      ++out.iterations;
      ++since_association;
      // dt: 0.05 ms, i.e. 0.4 mm at 7.5 m/s (below the translation tolerance).
      if (!accepted || (delta.head<3>().norm() < c.step_tolerance_m && delta.segment<3>(3).norm() < c.step_tolerance_rad &&
                        std::abs(delta(6)) < 5e-5)) {
        if (fresh) break;
        need_association = true;
      }
    }
    associate_all(P, T, dt, radius, st);
    {
      const Linearisation Ld = linearise(P, T, dt, st, k, false);
      LevelStats ls;
      ls.radius_px = radius;
      ls.edge_points = st.edge_points;
      ls.matches = static_cast<int>(st.matches.size());
      ls.rms_px = Ld.n > 0 ? std::sqrt(Ld.sum_r2 / Ld.n) : -1;
      ls.iterations = out.iterations - iterations_before;
      out.level_stats.push_back(ls);
    }
    out.final_state = std::move(st);
    out.final_radius = radius;
    ++out.levels;
  }
  out.T = T;
  out.dt = dt;
  return out;
}

struct Uncertainty {
  std::array<double, 6> sigma{{-1, -1, -1, -1, -1, -1}};
  std::array<double, 6> observability{{0, 0, 0, 0, 0, 0}};
  double sigma_dt = -1;  // time offset (s), when estimated
  double min_eig = 0;
  bool ok = false;
  int inliers = 0;
  int segments = 0;
  double rms = -1;
};

// Sum of g g^T over clusters of consecutive equal keys (clusters sorted by key).
template <class KeyOf>
Mat7 cluster_meat(const std::vector<std::pair<long, Vec7>>& clusters, KeyOf key_of, int* count) {
  Mat7 B = Mat7::Zero();
  int n = 0;
  for (std::size_t i = 0; i < clusters.size();) {
    Vec7 gsum = Vec7::Zero();
    const long key = key_of(clusters[i].first);
    std::size_t j = i;
    for (; j < clusters.size() && key_of(clusters[j].first) == key; ++j) gsum += clusters[j].second;
    B.noalias() += gsum * gsum.transpose();
    ++n;
    i = j;
  }
  *count = n;
  return B;
}

// Covariance of the 6 extrinsic parameters and the time offset. With the time offset estimated,
// the extrinsic's block is the marginal over dt: a direction the edges cannot tell from a time
// offset keeps the prior's share (speed x sigma_dt). Three estimates, the largest per axis is kept:
//  - classic: s2 (H + s2 / sigma_dt^2 e e^T)^-1, s2 the weighted residual variance;
//  - cluster sandwich over image segments and (with >= 12 keyframes) over keyframes, for the
//    estimator actually run (prior weight lambda in the LM): A^-1 (B + lambda^2 sigma_dt^2 e e^T) A^-1,
//    A = H + lambda e e^T (the prior is one more independent "observation" of dt with variance sigma_dt^2).
Uncertainty uncertainty(const Problem& P, const SolveOutcome& s) {
  const RefineConfig& c = *P.config;
  Uncertainty u;
  const double k = std::max(c.huber_min_px, c.huber_fraction * s.final_radius);
  Mat7 H = Mat7::Zero();
  double sum_w_r2 = 0, sum_r2 = 0;
  int n = 0;
  // Cluster-robust "meat": residuals on one image segment are correlated (one edge, one offset).
  std::vector<std::pair<long, Vec7>> clusters;
  for (const Match& m : s.final_state.matches) {
    const Seg& g = (*P.lines)[static_cast<std::size_t>(P.kf_ids[static_cast<std::size_t>(m.kf)])]
                       .segs[static_cast<std::size_t>(m.seg)];
    double r;
    Row7 J;
    if (!residual(*P.K, s.T, s.dt, s.final_state.samples[static_cast<std::size_t>(m.kf)][static_cast<std::size_t>(m.point)],
                  g, &r, &J))
      continue;
    if (!P.estimate_dt) J(6) = 0;
    const double w = kernel_weight(r, k, c.cauchy);
    H.noalias() += w * J.transpose() * J;
    sum_w_r2 += w * r * r;
    sum_r2 += r * r;
    ++n;
    const long key = static_cast<long>(m.kf) * 1000000L + m.seg;
    clusters.emplace_back(key, (w * r) * J.transpose());
  }
  u.inliers = n;
  if (n == 0) return u;
  u.rms = std::sqrt(sum_r2 / n);
  std::sort(clusters.begin(), clusters.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  int segments = 0, frames = 0;
  const Mat7 B = cluster_meat(clusters, [](long key) { return key; }, &segments);
  // Coarser clusters: all residuals of one keyframe. Segment clusters still treat two segments of
  // one keyframe as independent, but an error of that keyframe's pose or stamp, or of the image
  // (blur, rolling exposure), shifts all of them together.
  const Mat7 B_kf = cluster_meat(clusters, [](long key) { return key / 1000000L; }, &frames);
  u.segments = segments;
  const int n_par = P.estimate_dt ? 7 : 6;
  if (!H.allFinite() || n <= n_par) return u;
  const double s2 = sum_w_r2 / (n - n_par);
  const double sigma_dt = P.estimate_dt ? c.time_offset_sigma_s : 0.0;
  // Bread of the estimator that was run (LM units, prior weight prior_lambda). Without the time
  // offset its row is a unit placeholder that decouples it (the 6x6 block is then exactly the old one).
  Mat7 A = H;
  if (P.estimate_dt) A(6, 6) += P.prior_lambda;
  else A(6, 6) = 1.0;
  Vec7 dsq;
  for (int i = 0; i < 7; ++i) dsq(i) = A(i, i) > 0 ? 1.0 / std::sqrt(A(i, i)) : 0.0;
  if ((dsq.array() <= 0).any()) return u;
  const Mat7 An = dsq.asDiagonal() * A * dsq.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Mat7> es(An);
  if (!(es.eigenvalues()(0) > 1e-14)) return u;
  const Mat7 An_inv = es.eigenvectors() * es.eigenvalues().cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
  const Mat7 Ainv = dsq.asDiagonal() * An_inv * dsq.asDiagonal();
  // The extrinsic's information with dt marginalised (Schur complement), normalised by the raw
  // diagonal: its smallest eigenvalue is the degeneracy figure.
  const Mat6 S = Ainv.topLeftCorner<6, 6>().inverse();
  Vec6 d6;
  for (int i = 0; i < 6; ++i) d6(i) = H(i, i) > 0 ? 1.0 / std::sqrt(H(i, i)) : 0.0;
  if ((d6.array() <= 0).any() || !S.allFinite()) return u;
  const Mat6 Sn = d6.asDiagonal() * S * d6.asDiagonal();
  u.min_eig = Eigen::SelfAdjointEigenSolver<Mat6>(Sn).eigenvalues()(0);
  if (!(u.min_eig > 1e-10)) return u;
  // Observability of axis i: its information after marginalising the other axes (and dt),
  // relative to the mean raw information of its group (translations or rotations). 1 = as
  // informative as an average axis and independent of the others; near 0 = not constrained.
  const double mean_t = H.topLeftCorner<3, 3>().diagonal().mean();
  const double mean_r = H.block<3, 3>(3, 3).diagonal().mean();
  for (int i = 0; i < 6; ++i) {
    const double marginal = Ainv(i, i) > 0 ? 1.0 / Ainv(i, i) : 0.0;
    const double ref = i < 3 ? mean_t : mean_r;
    u.observability[static_cast<std::size_t>(i)] = ref > 0 ? std::min(1.0, std::sqrt(marginal / ref)) : 0.0;
  }
  Mat7 Ac = H;  // classic: the prior in the residuals' own scale
  if (P.estimate_dt) Ac(6, 6) += s2 / (sigma_dt * sigma_dt);
  else Ac(6, 6) = 1.0;
  const Mat7 cov_classic = s2 * Ac.ldlt().solve(Mat7::Identity());
  Mat7 prior_meat = Mat7::Zero();
  if (P.estimate_dt) prior_meat(6, 6) = P.prior_lambda * P.prior_lambda * sigma_dt * sigma_dt;
  const double small = segments > n_par ? static_cast<double>(segments) / (segments - n_par) : 1e6;
  const Mat7 cov_cluster = Ainv * (small * B + prior_meat) * Ainv;
  // A sandwich over G clusters estimates 21 covariance entries from G gradient sums: with fewer
  // than 12 keyframes it is too noisy to use (the segment clusters still apply).
  const Mat7 cov_keyframe = frames >= 12
                                ? (Ainv * ((static_cast<double>(frames) / (frames - n_par)) * B_kf + prior_meat) * Ainv).eval()
                                : Mat7::Zero().eval();
  for (int i = 0; i < 6; ++i)
    u.sigma[static_cast<std::size_t>(i)] =
        std::sqrt(std::max({cov_classic(i, i), cov_cluster(i, i), cov_keyframe(i, i), 0.0}));
  if (P.estimate_dt) u.sigma_dt = std::sqrt(std::max({cov_classic(6, 6), cov_cluster(6, 6), cov_keyframe(6, 6), 0.0}));
  u.ok = true;
  return u;
}

double rotation_angle(const Mat3& R) { return Eigen::AngleAxisd(R).angle(); }

}  // namespace

RefineResult refine_extrinsic(const RefineConfig& config, const CameraIntrinsics& K,
                              const std::vector<RefineKeyframe>& keyframes, const Isometry3& T_init) {
  return refine_extrinsic(config, K, keyframes, T_init, std::array<double, 6>{{0, 0, 0, 0, 0, 0}});
}

RefineResult refine_extrinsic(const RefineConfig& config, const CameraIntrinsics& K,
                              const std::vector<RefineKeyframe>& keyframes, const Isometry3& T_init,
                              const std::array<double, 6>& start_sigma) {
  RefineResult res;
  res.T_camera_lidar = T_init;
  res.T_half_a = res.T_half_b = T_init;
  if (K.width <= 0 || K.height <= 0 || K.fx <= 0 || K.fy <= 0) {
    res.reason_code = ReasonCode::kBadInput;
    res.reason = "invalid camera intrinsics";
    return res;
  }
  if (static_cast<int>(keyframes.size()) < std::max(1, config.min_keyframes)) {
    res.reason_code = ReasonCode::kNotEnoughData;
    res.reason = "edge refinement needs at least " + std::to_string(config.min_keyframes) +
                 " keyframes, got " + std::to_string(keyframes.size());
    return res;
  }
  // Image line segments, once per keyframe.
  int max_w = 0, max_h = 0;
  for (const auto& kf : keyframes) {
    max_w = std::max(max_w, kf.image.cols);
    max_h = std::max(max_h, kf.image.rows);
  }
  std::vector<KeyframeLines> lines(keyframes.size());
  if (max_w > 0 && max_h > 0) {
    ElsedDetector elsed(config.elsed, max_w, max_h);
    for (std::size_t i = 0; i < keyframes.size(); ++i) {
      if (keyframes[i].image.empty()) continue;
      build_lines(elsed.detect(keyframes[i].image), K, config.min_segment_length_px, lines[i]);
    }
  }
  Problem P;
  P.config = &config;
  P.K = &K;
  P.lines = &lines;
  P.keyframes = &keyframes;
  for (std::size_t i = 0; i < keyframes.size(); ++i) P.kf_ids.push_back(static_cast<int>(i));
  // The time offset is estimated when its prior is configured and every keyframe has its motion
  // (a keyframe without would be read as standing still: its points not shifted by dt).
  P.estimate_dt = config.estimate_time_offset && config.time_offset_sigma_s > 0 &&
                  std::all_of(keyframes.begin(), keyframes.end(), [](const RefineKeyframe& k) { return k.has_motion; });
  if (P.estimate_dt)
    P.prior_lambda = config.time_offset_prior_px * config.time_offset_prior_px /
                     (config.time_offset_sigma_s * config.time_offset_sigma_s);
  // Depth-image cell size per keyframe, once: it follows the LiDAR's sample spacing in the image,
  // which a GP-init-sized change of extrinsic hardly changes (choosing it costs ~20 projections).
  OcclusionEdgeExtractor extractor(config.occlusion);
  std::vector<OcclusionEdgePoint> edges;
  P.extractor = &extractor;
  P.edges = &edges;
  std::vector<int> cells(keyframes.size(), config.occlusion.cell_px);
  if (config.occlusion.cell_px <= 0)
    for (std::size_t i = 0; i < keyframes.size(); ++i)
      cells[i] = extractor.choose_cell_size(K, keyframes[i].points, T_init);
  P.cell_px = &cells;
  // The clouds' elevation ranges, once (every level of every solve extracts each keyframe again).
  std::vector<ElevationTanRange> elevation(keyframes.size());
  for (std::size_t i = 0; i < keyframes.size(); ++i) elevation[i] = elevation_tan_range(keyframes[i].points);
  P.elevation = &elevation;
  // Coarse levels on the start's weak translation axes (RefineConfig::coarse_levels_solve_weak_translation).
  if (config.coarse_levels_solve_weak_translation) {
    std::array<bool, 6> weak{{false, false, false, false, false, false}};
    bool any = false;
    for (std::size_t a = 0; a < 3; ++a) {
      const double s = start_sigma[a];
      weak[a] = std::isfinite(s) && s > config.coarse_weak_translation_sigma_m;
      any = any || weak[a];
    }
    if (any) P.coarse_free = weak;
  }
  // Basin search over the start's weak translation axes.
  std::vector<ChamferMaps> chamfer;
  for (int a = 0; a < 3; ++a) {
    const double s = start_sigma[static_cast<std::size_t>(a)];
    if (config.basin_search && std::isfinite(s) && s > config.basin_search_min_sigma_m)
      P.search_range_m(a) = std::min(config.basin_search_range_sigma * s, config.basin_search_max_m);
  }
  if ((P.search_range_m.array() > 0).any()) {
    chamfer.resize(keyframes.size());
    for (std::size_t i = 0; i < keyframes.size(); ++i) build_chamfer(lines[i], K, chamfer[i]);
    P.chamfer = &chamfer;
  }

  const SolveOutcome full = solve(P, T_init);
  res.basin_searched = full.searched;
  res.basin_offset_m = full.search_offset;
  res.basin_candidates = full.search_candidates;
  const Uncertainty u = uncertainty(P, full);
  res.T_camera_lidar = full.T;
  res.time_offset_estimated = P.estimate_dt;
  res.time_offset_s = full.dt;
  res.time_offset_sigma_s = u.sigma_dt;
  res.sigma = u.sigma;
  res.observability = u.observability;
  res.min_normalised_eigenvalue = u.min_eig;
  res.keyframes_used = static_cast<int>(keyframes.size());
  res.levels_run = full.levels;
  res.iterations = full.iterations;
  res.level_stats = full.level_stats;

  QualityFigures& f = res.figures;
  f.edge_points = full.final_state.edge_points;
  f.inliers = u.inliers;
  f.segments_used = u.segments;
  f.inlier_ratio = f.edge_points > 0 ? static_cast<double>(u.inliers) / f.edge_points : 0.0;
  f.residual_px = u.rms;
  f.sigma = u.sigma;
  f.observability = u.observability;
  f.hessian_ok = u.ok;

  // Stability: refine two disjoint halves (first / second half of the run, or even / odd keyframes;
  // RefineConfig::subset_split) from the same start.
  if (config.check_subsets && keyframes.size() >= 2 && u.ok) {
    Problem A = P, B = P;
    A.kf_ids.clear();
    B.kf_ids.clear();
    const bool chronological = config.subset_split == RefineConfig::SubsetSplit::kChronological;
    for (std::size_t i = 0; i < keyframes.size(); ++i) {
      const bool in_a = chronological ? 2 * i < keyframes.size() : i % 2 == 0;
      (in_a ? A : B).kf_ids.push_back(static_cast<int>(i));
    }
    // Each half runs every level independently of the full problem, from the start extrinsic
    // displaced by +offset (half A) and -offset (half B) on every axis. From one common start, a
    // direction the edges hardly constrain stays where it started in both halves, and they agreed
    // on a wrong value (simulated car_urban seed 2 end to end: camera z 31 cm off, halves within
    // 1.8 cm, reported converged). Displaced starts make such a direction show as disagreement.
    // (Starting the halves from the full solution, fine levels only, was tried too: on KITTI a
    // wrong full minimum, 8.9 cm / 0.47 deg off, then held in both halves.)
    Isometry3 offset = Isometry3::Identity();
    offset.linear() = geometry::so3_exp(Vec3::Constant(config.subset_start_offset_rad));
    offset.translation() = Vec3::Constant(config.subset_start_offset_m);
    const Isometry3& base = config.subset_start_from_solution ? full.T : T_init;
    const SolveOutcome sa = solve(A, offset * base), sb = solve(B, offset.inverse() * base);
    const Uncertainty ua = uncertainty(A, sa), ub = uncertainty(B, sb);
    res.T_half_a = sa.T;
    res.T_half_b = sb.T;
    if (P.estimate_dt) {
      res.quality["refine_half_a_time_offset_ms"] = 1e3 * sa.dt;
      res.quality["refine_half_b_time_offset_ms"] = 1e3 * sb.dt;
    }
    const Isometry3 D = sa.T * sb.T.inverse();
    // Each half's own model sigma (before any floor) and the per-axis difference: is the halves'
    // disagreement what their sigmas predict (noise) or more (a bias that differs between them)?
    for (int i = 0; i < 6; ++i) {
      res.quality["refine_half_a_sigma_" + std::to_string(i)] = ua.sigma[static_cast<std::size_t>(i)];
      res.quality["refine_half_b_sigma_" + std::to_string(i)] = ub.sigma[static_cast<std::size_t>(i)];
      res.quality["refine_model_sigma_" + std::to_string(i)] = u.sigma[static_cast<std::size_t>(i)];
    }
    if (P.estimate_dt) {
      res.quality["refine_half_a_time_offset_sigma_ms"] = 1e3 * ua.sigma_dt;
      res.quality["refine_half_b_time_offset_sigma_ms"] = 1e3 * ub.sigma_dt;
    }
    f.subset_checked = true;
    f.subset_translation_m = D.translation().norm();
    f.subset_rotation_rad = rotation_angle(D.linear());
    const Isometry3 Da = full.T * sa.T.inverse(), Db = full.T * sb.T.inverse();
    f.subset_full_translation_m = std::max(Da.translation().norm(), Db.translation().norm());
    f.subset_full_rotation_rad = std::max(rotation_angle(Da.linear()), rotation_angle(Db.linear()));
    res.quality["refine_subset_full_translation_m"] = f.subset_full_translation_m;
    res.quality["refine_subset_full_rotation_deg"] = geometry::rad2deg(f.subset_full_rotation_rad);
    const int need = std::max(1, config.gates.min_edge_points / 2);
    f.subset_halves_ok = ua.ok && ub.ok && ua.inliers >= need && ub.inliers >= need;
    // Split-half floor on sigma, per axis. The model sigma (Hessian, sandwich over segments and
    // keyframes) sees only the scatter of the residuals; a bias shared by the matches of a region
    // (silhouette offsets, keyframe accumulation, timing) does not show in it, and it understated
    // the real error ~10x on simulated and KITTI runs. Two disjoint halves are two estimates with
    // independent data: var(a - b) = 2 var(half) ~ 4 var(full), so |a - b| / 2 per axis is a direct,
    // if one-sample, estimate of the full solution's error. The reported sigma is the larger.
    if (config.subset_sigma_floor) {
      const Vec3 dt = D.translation(), dr = geometry::so3_log(D.linear());
      for (int i = 0; i < 3; ++i) {
        auto& st = res.sigma[static_cast<std::size_t>(i)];
        auto& sr = res.sigma[static_cast<std::size_t>(3 + i)];
        if (st >= 0) st = std::max(st, 0.5 * std::abs(dt(i)));
        if (sr >= 0) sr = std::max(sr, 0.5 * std::abs(dr(i)));
      }
      f.sigma = res.sigma;
    }
  }

  const GateVerdict v = evaluate_gates(config.gates, f);
  res.status = v.status;
  res.reason_code = v.reason_code;
  res.reason = v.reason;

  auto& q = res.quality;
  static const char* const axes3[3] = {"x", "y", "z"};
  q["refine_edge_points"] = f.edge_points;
  q["refine_inliers"] = f.inliers;
  q["refine_inlier_ratio"] = f.inlier_ratio;
  q["refine_segments"] = f.segments_used;
  q["refine_residual_px"] = f.residual_px;
  q["refine_min_normalised_eigenvalue"] = u.min_eig;
  q["refine_levels"] = full.levels;
  q["refine_keyframes"] = res.keyframes_used;
  if (res.basin_searched) {
    q["refine_basin_candidates"] = res.basin_candidates;
    for (int a = 0; a < 3; ++a) q[std::string("refine_basin_offset_") + axes3[a] + "_m"] = res.basin_offset_m(a);
  }
  q["refine_time_offset_estimated"] = P.estimate_dt ? 1 : 0;
  if (P.estimate_dt) {
    q["refine_time_offset_ms"] = 1e3 * full.dt;
    q["refine_time_offset_sigma_ms"] = 1e3 * u.sigma_dt;
    q["refine_time_offset_prior_sigma_ms"] = 1e3 * config.time_offset_sigma_s;
  }
  q["refine_iterations"] = full.iterations;
  static const char* const axes[6] = {"x", "y", "z", "roll", "pitch", "yaw"};
  for (int i = 0; i < 6; ++i) q[std::string("refine_observability_") + axes[i]] = u.observability[static_cast<std::size_t>(i)];
  if (f.subset_checked) {
    q["refine_subset_translation_m"] = f.subset_translation_m;
    q["refine_subset_rotation_deg"] = geometry::rad2deg(f.subset_rotation_rad);
  }
  // The refined extrinsic itself (rows 0-2 of T_camera_lidar), also when it is not confirmed and
  // so not reported: lets an evaluation against a truth say how far the refinement got.
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c)
      q["refine_T_" + std::to_string(r) + std::to_string(c)] = full.T.matrix()(r, c);
  // The two halves' extrinsics likewise (evaluation: is the full solution right and the halves weak?).
  if (f.subset_checked)
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) {
        q["refine_half_a_T_" + std::to_string(r) + std::to_string(c)] = res.T_half_a.matrix()(r, c);
        q["refine_half_b_T_" + std::to_string(r) + std::to_string(c)] = res.T_half_b.matrix()(r, c);
      }
  return res;
}

void apply_to_result(const RefineResult& refine, CalibrationResult& result) {
  for (const auto& [k, v] : refine.quality) result.quality[k] = v;
  for (int i = 0; i < 6; ++i)
    result.quality[std::string("refine_sigma_") + std::to_string(i)] = refine.sigma[static_cast<std::size_t>(i)];
  result.stage = "refine";
  result.status = refine.status;
  result.reason_code = refine.reason_code;
  if (refine.status == CalibrationStatus::kConverged) {
    result.reason = refine.reason;
    result.T_camera_lidar = refine.T_camera_lidar;
    result.sigma = refine.sigma;
    for (auto& s : result.translation_source) s = "edges";
    return;
  }
  // Not converged: the refined estimate is not trusted, so the reported extrinsic stays the one
  // before refinement (GP-init), and the reason says why refinement did not confirm it.
  result.reason = "edge refinement not converged: " + refine.reason;
}

}  // namespace galibr::refine
