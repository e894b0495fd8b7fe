#include "core/lidar/travel_ground.hpp"
#include "core/lidar/floor_int.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace galibr::lidar {

namespace {

// Vertices of triangle `tri` of cell (r, c) in half-cell integer units (row axis = x, column axis = y).
void tri_vertices(int r, int c, int tri, int v[3][2]) {
  v[0][0] = 2 * r + 1;
  v[0][1] = 2 * c + 1;  // centre
  switch (tri) {
    case 0:  // +x side
      v[1][0] = 2 * r + 2; v[1][1] = 2 * c; v[2][0] = 2 * r + 2; v[2][1] = 2 * c + 2; break;
    case 1:  // +y side
      v[1][0] = 2 * r; v[1][1] = 2 * c + 2; v[2][0] = 2 * r + 2; v[2][1] = 2 * c + 2; break;
    case 2:  // -x side
      v[1][0] = 2 * r; v[1][1] = 2 * c; v[2][0] = 2 * r; v[2][1] = 2 * c + 2; break;
    default:  // -y side
      v[1][0] = 2 * r; v[1][1] = 2 * c; v[2][0] = 2 * r + 2; v[2][1] = 2 * c; break;
  }
}

}  // namespace

TravelGroundSegmenter::TravelGroundSegmenter(const TravelConfig& config) : config_(config) {
  if (!(config_.resolution > 0) || !(config_.max_range > config_.resolution))
    throw std::invalid_argument("TravelConfig: need 0 < resolution < max_range");
  rows_ = cols_ = std::max(3, static_cast<int>(std::ceil(2.0 * config_.max_range / config_.resolution)));
  nodes_.resize(static_cast<std::size_t>(rows_ * cols_ * 4));
  fill_.resize(nodes_.size() + 1);
  queue_.resize(nodes_.size());
  level_.reserve(config_.max_points);
  node_of_.reserve(config_.max_points);
  bucket_.reserve(config_.max_points);
  labels_.reserve(config_.max_points);
  // Neighbours: every triangle in the 3x3 cell block sharing at least one vertex.
  for (int t = 0; t < 4; ++t) {
    int a[3][2];
    tri_vertices(0, 0, t, a);
    for (int dr = -1; dr <= 1; ++dr)
      for (int dc = -1; dc <= 1; ++dc)
        for (int u = 0; u < 4; ++u) {
          if (dr == 0 && dc == 0 && u == t) continue;
          int b[3][2];
          tri_vertices(dr, dc, u, b);
          bool share = false;
          for (auto& va : a)
            for (auto& vb : b) share |= (va[0] == vb[0] && va[1] == vb[1]);
          if (share) neighbours_[t].push_back({dr, dc, u});
        }
  }
}

std::size_t TravelGroundSegmenter::memory_bytes() const {
  return nodes_.capacity() * sizeof(Node) + level_.capacity() * sizeof(Eigen::Vector3f) +
         node_of_.capacity() * sizeof(std::int32_t) + bucket_.capacity() * sizeof(std::uint32_t) +
         fill_.capacity() * sizeof(std::uint32_t) + queue_.capacity() * sizeof(std::int32_t) +
         labels_.capacity() * sizeof(PointLabel);
}

void TravelGroundSegmenter::fit_node(Node& node) {
  node.type = kUnknown;
  if (node.count < static_cast<std::uint32_t>(std::max(3, config_.num_min_pts))) return;
  std::uint32_t* idx = bucket_.data() + node.begin;
  const std::uint32_t n = node.count;
  const std::uint32_t nl = std::min<std::uint32_t>(n, static_cast<std::uint32_t>(std::max(1, config_.num_lpr)));
  std::nth_element(idx, idx + (nl - 1), idx + n,
                   [&](std::uint32_t a, std::uint32_t b) { return level_[a].z() < level_[b].z(); });
  double lpr = 0;
  for (std::uint32_t i = 0; i < nl; ++i) lpr += level_[idx[i]].z();
  lpr /= nl;
  const float seed_hi = static_cast<float>(lpr + config_.th_seeds);
  const float seed_lo = static_cast<float>(lpr - config_.th_outlier);
  const float th_dist = static_cast<float>(config_.th_dist);
  const float th_out = static_cast<float>(config_.th_outlier);
  bool use_plane = false;
  Eigen::Vector3f n_cur = Eigen::Vector3f::UnitZ();
  float d_cur = 0;
  const int iters = std::max(1, config_.num_iter);
  for (int it = 0; it < iters; ++it) {
    Eigen::Vector3d s = Eigen::Vector3d::Zero();
    Eigen::Matrix3d ss = Eigen::Matrix3d::Zero();
    int m = 0;
    for (std::uint32_t i = 0; i < n; ++i) {
      const Eigen::Vector3f& p = level_[idx[i]];
      bool in;
      if (!use_plane) {
        in = p.z() < seed_hi && p.z() >= seed_lo;
      } else {
        const float h = n_cur.dot(p) + d_cur;
        in = h < th_dist && h >= -th_out;
      }
      if (!in) continue;
      const Eigen::Vector3d q = p.cast<double>();
      s += q;
      ss.noalias() += q * q.transpose();
      ++m;
    }
    if (m < 3) {
      node.type = kNonGroundNode;
      return;
    }
    const Eigen::Vector3d mean = s / m;
    const Eigen::Matrix3d cov = ss / m - mean * mean.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
    es.computeDirect(cov);
    Eigen::Vector3d nrm = es.eigenvectors().col(0);
    if (nrm.z() < 0) nrm = -nrm;
    n_cur = nrm.cast<float>();
    d_cur = static_cast<float>(-nrm.dot(mean));
    use_plane = true;
    if (it == iters - 1) {
      node.normal = n_cur;
      node.mean = mean.cast<float>();
      node.d = d_cur;
      node.type = (nrm.z() >= config_.th_normal) ? kGroundNode : kNonGroundNode;
      const Eigen::Vector3d ev = es.eigenvalues().cwiseMax(0.0);  // ascending
      node.weight = static_cast<float>((ev(2) + ev(1)) * ev(1) / (ev(2) * ev(0) + 0.001));
    }
  }
}

bool TravelGroundSegmenter::lcc(const Node& s, const Node& t) const {
  const Eigen::Vector3f delta = t.mean - s.mean;
  const float D = delta.norm();
  if (s.normal.dot(t.normal) < 1.0f - std::sin(D * static_cast<float>(config_.th_lcc_normal))) return false;
  const float lim = D * std::sin(static_cast<float>(config_.th_lcc_planar));
  if (std::abs(s.normal.dot(delta)) > lim) return false;
  if (std::abs(t.normal.dot(delta)) > lim) return false;
  return true;
}

const TravelStats& TravelGroundSegmenter::segment(const Eigen::Vector3f* pts, std::size_t n, const Mat3& R_level_lidar) {
  stats_ = TravelStats{};
  n = std::min(n, config_.max_points);
  level_.resize(n);
  node_of_.resize(n);
  labels_.assign(n, PointLabel::kUnlabelled);
  const Eigen::Matrix3f R = R_level_lidar.cast<float>();
  const float res = static_cast<float>(config_.resolution);
  const float half = static_cast<float>(config_.resolution * rows_ * 0.5);
  const float rmin2 = static_cast<float>(config_.min_range * config_.min_range);
  const float rmax2 = static_cast<float>(config_.max_range * config_.max_range);
  for (auto& node : nodes_) node = Node{};
  std::fill(fill_.begin(), fill_.end(), 0u);
  // 1. Tri-grid embedding (counting sort by node).
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f q = R * pts[i];
    level_[i] = q;
    node_of_[i] = -1;
    const float r2 = q.x() * q.x() + q.y() * q.y();
    if (!(r2 >= rmin2 && r2 < rmax2)) continue;
    const int r = floor_to_int((q.x() + half) / res);
    const int c = floor_to_int((q.y() + half) / res);
    if (r < 0 || r >= rows_ || c < 0 || c >= cols_) continue;
    const float dx = q.x() + half - (static_cast<float>(r) + 0.5f) * res;
    const float dy = q.y() + half - (static_cast<float>(c) + 0.5f) * res;
    int tri;
    if (dx >= std::abs(dy)) tri = 0;
    else if (dy > std::abs(dx)) tri = 1;
    else if (-dx >= std::abs(dy)) tri = 2;
    else tri = 3;
    const int id = node_index(r, c, tri);
    node_of_[i] = id;
    ++fill_[static_cast<std::size_t>(id) + 1];
    labels_[i] = PointLabel::kNonGround;
  }
  for (std::size_t k = 0; k < nodes_.size(); ++k) {
    nodes_[k].begin = fill_[k];
    nodes_[k].count = fill_[k + 1];
    fill_[k + 1] += fill_[k];
  }
  bucket_.resize(fill_[nodes_.size()]);
  for (std::size_t k = 0; k < nodes_.size(); ++k) fill_[k] = nodes_[k].begin;
  for (std::size_t i = 0; i < n; ++i)
    if (node_of_[i] >= 0) bucket_[fill_[static_cast<std::size_t>(node_of_[i])]++] = static_cast<std::uint32_t>(i);

  // 2. Node-wise terrain model.
  int seed = -1;
  float seed_weight = -1;
  float lowest = 1e30f;
  const float seed_r2 = static_cast<float>(config_.seed_radius * config_.seed_radius);
  for (std::size_t k = 0; k < nodes_.size(); ++k) {
    Node& node = nodes_[k];
    node.check_life = static_cast<std::int16_t>(std::max(1, config_.check_life));
    if (node.count == 0) continue;
    ++stats_.nodes_with_data;
    fit_node(node);
    if (node.type != kGroundNode) continue;
    ++stats_.planar_nodes;
    if (node.mean.head<2>().squaredNorm() < seed_r2) lowest = std::min(lowest, node.mean.z());
  }
  // Seed: the heaviest planar node near the sensor among those close to the lowest one (not a roof).
  for (std::size_t k = 0; k < nodes_.size(); ++k) {
    const Node& node = nodes_[k];
    if (node.type != kGroundNode || node.mean.head<2>().squaredNorm() >= seed_r2) continue;
    if (node.mean.z() > lowest + static_cast<float>(config_.th_seeds)) continue;
    if (node.weight > seed_weight) {
      seed_weight = node.weight;
      seed = static_cast<int>(k);
    }
  }
  if (seed < 0) {
    for (std::size_t i = 0; i < n; ++i) if (labels_[i] == PointLabel::kNonGround) ++stats_.nonground_points;
    return stats_;
  }
  stats_.has_seed = true;
  stats_.seed_normal = nodes_[static_cast<std::size_t>(seed)].normal.cast<double>();

  // 3. Traversable graph search.
  const Node& sn = nodes_[static_cast<std::size_t>(seed)];
  const Eigen::Vector3f seed_n = sn.normal;
  const float seed_d = sn.d;
  std::size_t qh = 0, qt = 0;
  const auto push = [&](int id) {
    nodes_[static_cast<std::size_t>(id)].visited = true;
    nodes_[static_cast<std::size_t>(id)].accepted = true;
    queue_[qt++] = id;
  };
  push(seed);
  std::size_t next_component_scan = 0;
  while (true) {
    while (qh < qt) {
      const int cur = queue_[qh++];
      const int tri = cur % 4;
      const int cell = cur / 4;
      const int r = cell / cols_, c = cell % cols_;
      for (const Offset& o : neighbours_[tri]) {
        const int rr = r + o.dr, cc = c + o.dc;
        if (rr < 0 || rr >= rows_ || cc < 0 || cc >= cols_) continue;
        const int id = node_index(rr, cc, o.tri);
        Node& nb = nodes_[static_cast<std::size_t>(id)];
        if (nb.visited || nb.type != kGroundNode || nb.check_life <= 0) continue;
        if (!lcc(nodes_[static_cast<std::size_t>(cur)], nb)) {
          // Rejected from this parent; other accepted neighbours may re-test it (TRAVEL's check_life).
          --nb.check_life;
          continue;
        }
        push(id);
      }
    }
    // Further components: unreached planar nodes close to the seed plane.
    bool found = false;
    for (; next_component_scan < nodes_.size(); ++next_component_scan) {
      Node& node = nodes_[next_component_scan];
      if (node.visited || node.type != kGroundNode || node.check_life < config_.check_life) continue;
      if (std::abs(seed_n.dot(node.mean) + seed_d) > static_cast<float>(config_.reseed_max_height)) continue;
      push(static_cast<int>(next_component_scan));
      found = true;
      break;
    }
    if (!found) break;
  }

  // 4. Point labels.
  const float th_dist = static_cast<float>(config_.th_dist);
  const float th_out = static_cast<float>(config_.th_outlier);
  for (std::size_t k = 0; k < nodes_.size(); ++k) {
    const Node& node = nodes_[k];
    if (!node.accepted) continue;
    ++stats_.ground_nodes;
    for (std::uint32_t j = 0; j < node.count; ++j) {
      const std::uint32_t i = bucket_[node.begin + j];
      const float h = node.normal.dot(level_[i]) + node.d;
      if (h < -th_out) labels_[i] = PointLabel::kUnlabelled;
      else if (h < th_dist) labels_[i] = PointLabel::kGround;
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (labels_[i] == PointLabel::kGround) ++stats_.ground_points;
    else if (labels_[i] == PointLabel::kNonGround) ++stats_.nonground_points;
  }
  return stats_;
}

}  // namespace galibr::lidar
