#include "core/refine/occlusion_edges.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace galibr::refine {

namespace {
constexpr int kDirs[8][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}, {1, 1}, {-1, 1}, {1, -1}, {-1, -1}};
constexpr float kEmpty = std::numeric_limits<float>::infinity();
constexpr int kMaxPhases = 8;

// R * p + t for the per-point loops, inlined (Eigen's out-of-line call cost more than the
// arithmetic). The same operations in the same order as Eigen's fixed-size product, each row
// a0 + (a1 + a2) then + t, so the result is bit-identical.
inline Eigen::Vector3f transform_point(const Eigen::Matrix3f& R, const Eigen::Vector3f& t, const Eigen::Vector3f& p) {
  const float x = p.x(), y = p.y(), z = p.z();
  return Eigen::Vector3f(R(0, 0) * x + (R(0, 1) * y + R(0, 2) * z) + t.x(),
                         R(1, 0) * x + (R(1, 1) * y + R(1, 2) * z) + t.y(),
                         R(2, 0) * x + (R(2, 1) * y + R(2, 2) * z) + t.z());
}

// One scan-line step of elevation at LiDAR point p, seen in the image along the normal n (px): p
// rotated by `step` about the LiDAR origin in its vertical plane, towards the normal's side.
float ring_step_px(const Eigen::Vector3f& p, const Eigen::Matrix3f& R, const Eigen::Vector3f& t, float fx, float fy,
                   float cx, float cy, const Eigen::Vector2f& n, float step) {
  const float h = std::sqrt(p.x() * p.x() + p.y() * p.y());
  if (!(h > 1e-3f)) return 0;
  const float r = p.norm(), el = std::atan2(p.z(), h);
  auto pixel = [&](float e) {
    const float he = r * std::cos(e);
    const Eigen::Vector3f q = R * Eigen::Vector3f(p.x() / h * he, p.y() / h * he, r * std::sin(e)) + t;
    return Eigen::Vector2f(fx * q.x() / q.z() + cx, fy * q.y() / q.z() + cy);
  };
  const Eigen::Vector2f u0 = pixel(el);
  const float up = (pixel(el + step) - u0).dot(n), down = (pixel(el - step) - u0).dot(n);
  return std::max(0.0f, std::max(up, down));
}
}  // namespace

ElevationTanRange elevation_tan_range(const std::vector<Eigen::Vector3f>& pts) {
  ElevationTanRange r;
  for (const auto& p : pts) {
    const float h2 = p.x() * p.x() + p.y() * p.y();
    if (!(h2 > 1e-12f)) continue;
    const float te = p.z() / std::sqrt(h2);
    r.max = std::max(r.max, te);
    r.min = std::min(r.min, te);
  }
  return r;
}

void OcclusionEdgeExtractor::project(const CameraIntrinsics& K, const std::vector<Eigen::Vector3f>& pts,
                                     const Isometry3& T) {
  const Eigen::Matrix3f R = T.linear().cast<float>();
  const Eigen::Vector3f t = T.translation().cast<float>();
  const float fx = static_cast<float>(K.fx), fy = static_cast<float>(K.fy);
  const float cx = static_cast<float>(K.cx), cy = static_cast<float>(K.cy);
  const float zmin = static_cast<float>(config_.min_depth_m), zmax = static_cast<float>(config_.max_depth_m);
  const float W = static_cast<float>(K.width), H = static_cast<float>(K.height);
  visible_.clear();
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector3f q = transform_point(R, t, pts[i]);
    if (!(q.z() >= zmin && q.z() <= zmax && q.z() > 0)) continue;
    const float iz = 1.0f / q.z();
    const float u = fx * q.x() * iz + cx, v = fy * q.y() * iz + cy;
    if (!(u >= 0 && v >= 0 && u < W && v < H)) continue;
    visible_.push_back({u, v, q.z(), static_cast<int>(i)});
  }
}

void OcclusionEdgeExtractor::set_cell_tables(const CameraIntrinsics& K, int cell) {
  col_cell_.resize(static_cast<std::size_t>(K.width));
  row_cell_.resize(static_cast<std::size_t>(K.height));
  for (int x = 0; x < K.width; ++x) col_cell_[static_cast<std::size_t>(x)] = x / cell;
  for (int y = 0; y < K.height; ++y) row_cell_[static_cast<std::size_t>(y)] = y / cell;
}

int OcclusionEdgeExtractor::choose_cell_from_projection(const CameraIntrinsics& K) {
  const OcclusionEdgeConfig& c = config_;
  auto area = [&](int C) {
    const int w = (K.width + C - 1) / C, h = (K.height + C - 1) / C;
    occupancy_.assign(static_cast<std::size_t>(w) * h, 0);
    set_cell_tables(K, C);
    long cells = 0;
    for (const Visible& o : visible_) {
      unsigned char& m = occupancy_[static_cast<std::size_t>(row_cell_[static_cast<std::size_t>(o.v)]) * w +
                                    col_cell_[static_cast<std::size_t>(o.u)]];
      if (!m) { m = 1; ++cells; }
    }
    return static_cast<double>(cells) * C * C;
  };
  const int max_cell = std::max(1, c.max_cell_px);
  // area(C) for C up to 2 * max_cell, each computed once (the loop asks for C + 1 after 2C).
  area_memo_.assign(static_cast<std::size_t>(2 * max_cell + 1), -1.0);
  auto area_of = [&](int C) {
    double& m = area_memo_[static_cast<std::size_t>(C)];
    if (m < 0) m = area(C);
    return m;
  };
  for (int C = 1; C < max_cell; ++C)
    if (area_of(C) >= c.dense_area_ratio * area_of(2 * C)) return C;
  return max_cell;
}

int OcclusionEdgeExtractor::choose_cell_size(const CameraIntrinsics& K, const std::vector<Eigen::Vector3f>& pts,
                                             const Isometry3& T) {
  if (K.width <= 0 || K.height <= 0 || pts.empty()) return std::max(1, config_.max_cell_px);
  project(K, pts, T);
  return choose_cell_from_projection(K);
}

void OcclusionEdgeExtractor::extract(const CameraIntrinsics& K, const std::vector<Eigen::Vector3f>& pts,
                                     const Isometry3& T, std::vector<OcclusionEdgePoint>& out,
                                     const std::vector<Eigen::Vector3f>* background, int cell_px,
                                     const ElevationTanRange* elevation) {
  out.clear();
  const OcclusionEdgeConfig& c = config_;
  if (K.width <= 0 || K.height <= 0 || pts.empty()) return;
  project(K, pts, T);
  cell_ = cell_px > 0 ? cell_px : c.cell_px > 0 ? c.cell_px : choose_cell_from_projection(K);
  const int cell = cell_;
  set_cell_tables(K, cell);
  const int* const col_cell = col_cell_.data();
  const int* const row_cell = row_cell_.data();
  gw_ = (K.width + cell - 1) / cell;
  gh_ = (K.height + cell - 1) / cell;
  const std::size_t n = static_cast<std::size_t>(gw_) * gh_;
  depth_.assign(n, kEmpty);
  index_.assign(n, -1);
  edge_.assign(n, 0);
  normal_.assign(n, Eigen::Vector2f::Zero());

  // Elevation range of the cloud (LiDAR frame): the sensor's own vertical field of view.
  // Compared as tan(elevation) = z / horizontal range (monotonic; no atan per point).
  const ElevationTanRange range = elevation != nullptr ? *elevation : elevation_tan_range(pts);
  const float tan_max = range.max, tan_min = range.min;
  const Eigen::Matrix3f R = T.linear().cast<float>();
  const Eigen::Vector3f t = T.translation().cast<float>();
  const float fx = static_cast<float>(K.fx), fy = static_cast<float>(K.fy);
  const float cx = static_cast<float>(K.cx), cy = static_cast<float>(K.cy);
  const float zmin = static_cast<float>(c.min_depth_m), zmax = static_cast<float>(c.max_depth_m);
  const float margin = static_cast<float>(c.fov_margin_rad);
  const float tan_top = std::tan(std::atan(tan_max) - margin), tan_bottom = std::tan(std::atan(tan_min) + margin);
  auto splat = [&](const Eigen::Vector3f& p, int idx) {
    const Eigen::Vector3f q = transform_point(R, t, p);
    if (!(q.z() >= zmin && q.z() <= zmax)) return;
    const float u = fx * q.x() / q.z() + cx, v = fy * q.y() / q.z() + cy;
    if (!(u >= 0 && v >= 0 && u < K.width && v < K.height)) return;
    const std::size_t k = static_cast<std::size_t>(row_cell[static_cast<int>(v)]) * gw_ + col_cell[static_cast<int>(u)];
    if (q.z() < depth_[k]) {
      depth_[k] = q.z();
      index_[k] = idx;
    }
  };
  visible_cell_.resize(visible_.size());
  for (std::size_t j = 0; j < visible_.size(); ++j) {
    const Visible& o = visible_[j];
    const std::size_t k = static_cast<std::size_t>(row_cell[static_cast<int>(o.v)]) * gw_ + col_cell[static_cast<int>(o.u)];
    visible_cell_[j] = k;
    if (o.z < depth_[k]) {
      depth_[k] = o.z;
      index_[k] = o.index;
    }
  }
  if (background != nullptr)
    for (const auto& p : *background) splat(p, -2);  // occupies the cell, never an edge

  // Silhouette cells: a foreground point with a much farther (or no) neighbour in the camera view.
  const int border = std::max(0, c.border_cells);
  const int reach = std::max(2, static_cast<int>(std::ceil(c.search_px / cell)));
  const float ratio = static_cast<float>(c.jump_ratio), jmin = static_cast<float>(c.jump_min_m);
  for (int gy = border; gy < gh_ - border; ++gy) {
    for (int gx = border; gx < gw_ - border; ++gx) {
      const std::size_t k = static_cast<std::size_t>(gy) * gw_ + gx;
      const int idx = index_[k];
      if (idx < 0) continue;
      const Eigen::Vector3f& p = pts[static_cast<std::size_t>(idx)];
      const float h = std::sqrt(p.x() * p.x() + p.y() * p.y());
      const bool top = p.z() > tan_top * h, bottom = p.z() < tan_bottom * h;
      const float d = depth_[k];
      const float jump = d * ratio + jmin;
      Eigen::Vector2f nsum = Eigen::Vector2f::Zero();
      int count = 0;
      for (const auto& dir : kDirs) {
        // Walk `reach` cells: the direction is background when no cell at this point's depth (or
        // nearer) comes back within reach. A farther point seen through a gap between the sparse
        // samples of this surface (see-through) is followed by the surface again and is no edge.
        bool background_found = false, decided = false, seen_far = false;
        for (int s = 1; s <= reach; ++s) {
          const int x = gx + dir[0] * s, y = gy + dir[1] * s;
          if (x < 0 || y < 0 || x >= gw_ || y >= gh_) { decided = true; background_found = false; break; }
          const float dn = depth_[static_cast<std::size_t>(y) * gw_ + x];
          if (dn == kEmpty) continue;
          if (dn > d + jump) { seen_far = true; continue; }
          decided = true;  // this surface (or a nearer one) again: no silhouette this way
          background_found = false;
          break;
        }
        if (!decided && seen_far) {
          background_found = true;
          decided = true;
        }
        if (!decided) {
          // Nothing within reach. Upward (downward) emptiness at the top (bottom) of the LiDAR's
          // vertical field of view is not sky but the end of the scan.
          const bool fov_limit = (dir[1] < 0 && top) || (dir[1] > 0 && bottom);
          background_found = c.empty_is_background && !fov_limit;
        }
        if (background_found) {
          nsum += Eigen::Vector2f(static_cast<float>(dir[0]), static_cast<float>(dir[1])).normalized();
          ++count;
        }
      }
      if (count >= std::max(1, c.min_background_directions) && count < 8 && nsum.norm() > 0.3f) {
        edge_[k] = 1;
        normal_[k] = nsum.normalized();
      }
    }
  }

  // Within each silhouette cell keep the foreground point nearest the background side (the cell's
  // nearest point may lie anywhere in it; the outermost one is the silhouette).
  score_.assign(n, -std::numeric_limits<float>::infinity());
  score2_.assign(n, -std::numeric_limits<float>::infinity());
  const float distinct = static_cast<float>(c.gap_distinct_px);
  for (std::size_t j = 0; j < visible_.size(); ++j) {
    const Visible& o = visible_[j];
    const float u = o.u, v = o.v;
    const std::size_t k = visible_cell_[j];
    if (!edge_[k]) continue;
    const float d = depth_[k];
    if (o.z > d + 0.5f * (d * ratio + jmin)) continue;  // a background point in the same cell
    const float sc = normal_[k].x() * u + normal_[k].y() * v;
    if (sc > score_[k]) {
      if (sc > score_[k] + distinct) score2_[k] = score_[k];
      score_[k] = sc;
      index_[k] = o.index;
    } else if (sc < score_[k] - distinct && sc > score2_[k]) {
      score2_[k] = sc;
    }
  }

  // Ring-step model with counted phases: distinct elevations (LiDAR frame) of the foreground samples
  // within one line step below each top / bottom edge cell's outermost sample, in the cell and the
  // next one inward (the next line of the same scan lies a whole step in, not counted).
  const bool count_phases = c.ring_phase_count && c.ring_shift_fraction > 0 && c.ring_step_rad > 0;
  if (count_phases) {
    phase_el_.assign(n * kMaxPhases, 0.0f);
    phase_n_.assign(n, 0);
    const float step = static_cast<float>(c.ring_step_rad), sep = step / 8;
    auto elevation = [](const Eigen::Vector3f& p) { return std::atan2(p.z(), std::sqrt(p.x() * p.x() + p.y() * p.y())); };
    for (std::size_t j = 0; j < visible_.size(); ++j) {
      const Visible& o = visible_[j];
      const std::size_t i = static_cast<std::size_t>(o.index);
      const float el_i = elevation(pts[i]);
      const int gx = col_cell[static_cast<int>(o.u)], gy = row_cell[static_cast<int>(o.v)];
      for (int dy = -1; dy <= 1; ++dy) {  // edge cell at gy + dy: this point is in it (0) or below / above it
        const int ey = gy + dy;
        if (ey < 0 || ey >= gh_) continue;
        const std::size_t e = static_cast<std::size_t>(ey) * gw_ + gx;
        if (!edge_[e] || std::abs(normal_[e].y()) <= 0.7071f) continue;
        if (dy != 0 && (normal_[e].y() < 0) != (dy < 0)) continue;  // only the cell inward of the edge
        const float d = depth_[e];
        if (std::abs(o.z - d) > 0.5f * (d * ratio + jmin)) continue;
        const float el_out = elevation(pts[static_cast<std::size_t>(index_[e])]);
        const float del = (normal_[e].y() < 0 ? 1.0f : -1.0f) * (el_out - el_i);  // >= 0 inward
        if (del < -sep || del > step - sep) continue;
        float* el = &phase_el_[e * kMaxPhases];
        unsigned char& m = phase_n_[e];
        bool known = false;
        for (int q = 0; q < m && !known; ++q) known = std::abs(el[q] - el_i) <= sep;
        if (!known && m < kMaxPhases) el[m++] = el_i;
      }
    }
  }

  // Local silhouette direction: principal axis of the neighbouring edge cells.
  const int wdw = std::max(1, c.direction_window_cells);
  for (int gy = 0; gy < gh_; ++gy) {
    for (int gx = 0; gx < gw_; ++gx) {
      const std::size_t k = static_cast<std::size_t>(gy) * gw_ + gx;
      if (!edge_[k]) continue;
      double sxx = 0, sxy = 0, syy = 0, sx = 0, sy = 0;
      int m = 0;
      for (int y = std::max(0, gy - wdw); y <= std::min(gh_ - 1, gy + wdw); ++y)
        for (int x = std::max(0, gx - wdw); x <= std::min(gw_ - 1, gx + wdw); ++x) {
          if (!edge_[static_cast<std::size_t>(y) * gw_ + x]) continue;
          const double X = x - gx, Y = y - gy;
          sx += X; sy += Y; sxx += X * X; sxy += X * Y; syy += Y * Y;
          ++m;
        }
      OcclusionEdgePoint e;
      const Eigen::Vector2f nrm = normal_[k];
      e.normal = nrm;
      e.tangent = Eigen::Vector2f(-nrm.y(), nrm.x());
      e.tangent_valid = false;
      if (m >= 3) {
        const double mx = sx / m, my = sy / m;
        const double cxx = sxx / m - mx * mx, cxy = sxy / m - mx * my, cyy = syy / m - my * my;
        const double ht = 0.5 * (cxx + cyy);
        const double disc = std::sqrt(std::max(0.0, 0.25 * (cxx - cyy) * (cxx - cyy) + cxy * cxy));
        const double l1 = ht + disc, l2 = ht - disc;
        if (l1 > 0 && l1 > 4.0 * std::max(0.0, l2)) {
          double vx = cxy, vy = l1 - cxx;
          if (std::abs(vx) + std::abs(vy) < 1e-12) { vx = l1 - cyy; vy = cxy; }
          const double vn = std::hypot(vx, vy);
          if (vn > 0) {
            e.tangent = Eigen::Vector2f(static_cast<float>(vx / vn), static_cast<float>(vy / vn));
            e.tangent_valid = true;
          }
        }
      }
      const Eigen::Vector3f& p = pts[static_cast<std::size_t>(index_[k])];
      Eigen::Vector3f q = R * p + t;
      e.depth = q.z();
      if (c.correct_sampling_bias && cell <= c.max_bias_cell_px) {
        // Walk inward (against the normal, snapped to the 8-neighbourhood) and count foreground cells.
        const int sx = std::abs(nrm.x()) > 0.38f ? (nrm.x() > 0 ? -1 : 1) : 0;
        const int sy = std::abs(nrm.y()) > 0.38f ? (nrm.y() > 0 ? -1 : 1) : 0;
        const int L = 2 * reach;
        const float d0 = depth_[k], tol = 0.5f * (d0 * ratio + jmin);
        int occupied = 0, walked = 0;
        for (int s = 1; s <= L; ++s) {
          const int x = gx + sx * s, y = gy + sy * s;
          if (x < 0 || y < 0 || x >= gw_ || y >= gh_) break;
          ++walked;
          const float dn = depth_[static_cast<std::size_t>(y) * gw_ + x];
          if (dn != kEmpty && std::abs(dn - d0) < tol) ++occupied;
        }
        if (walked > 0 && (sx != 0 || sy != 0)) {
          const float step_len = static_cast<float>(cell) * ((sx != 0 && sy != 0) ? 1.41421356f : 1.0f);
          const float spacing = step_len * walked / std::max(1, occupied);
          // project the walk direction's spacing on the normal
          const float along = std::abs(Eigen::Vector2f(static_cast<float>(-sx), static_cast<float>(-sy)).normalized().dot(nrm));
          e.spacing_px = spacing * along;
          const float shift = std::min(static_cast<float>(c.max_bias_correction_px), 0.5f * e.spacing_px);
          q.x() += shift * nrm.x() * q.z() / fx;
          q.y() += shift * nrm.y() * q.z() / fy;
        }
      } else {
        float shift = 0;
        if (c.gap_shift_fraction > 0 && std::isfinite(score2_[k])) {
          e.spacing_px = score_[k] - score2_[k];
          shift = static_cast<float>(c.gap_shift_fraction) * e.spacing_px;
        }
        if (c.ring_shift_fraction > 0 && c.ring_step_rad > 0 && std::abs(nrm.y()) > 0.7071f) {
          const float ring = ring_step_px(p, R, t, fx, fy, cx, cy, nrm, static_cast<float>(c.ring_step_rad));
          const float phases = count_phases ? static_cast<float>(std::max<int>(1, phase_n_[k])) : 1.0f;
          shift = std::max(shift, static_cast<float>(c.ring_shift_fraction) * ring * 2.0f / (phases + 1.0f));
        }
        shift = std::min(static_cast<float>(c.max_bias_correction_px), shift);
        q.x() += shift * nrm.x() * q.z() / fx;
        q.y() += shift * nrm.y() * q.z() / fy;
      }
      e.p_lidar = R.transpose() * (q - t);
      e.pixel = Eigen::Vector2f(fx * q.x() / q.z() + cx, fy * q.y() / q.z() + cy);
      out.push_back(e);
    }
  }
}

}  // namespace galibr::refine
