#include "core/sim/terrain.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace galibr::sim {

Terrain::Terrain(const TerrainConfig& config, std::uint32_t seed, double x0, double y0, double x1,
                 double y1, int tile_cells)
    : cfg_(config), seed_(seed), x0_(x0), y0_(y0), res_(config.resolution), tile_(tile_cells) {
  nx_ = static_cast<int>(std::ceil((x1 - x0) / res_)) + 1;
  ny_ = static_cast<int>(std::ceil((y1 - y0) / res_)) + 1;
  // Round the cell counts up to whole tiles.
  const int cx = ((nx_ - 1 + tile_ - 1) / tile_) * tile_, cy = ((ny_ - 1 + tile_ - 1) / tile_) * tile_;
  nx_ = cx + 1;
  ny_ = cy + 1;
  tx_ = cx / tile_;
  ty_ = cy / tile_;
  heights_.resize(static_cast<std::size_t>(nx_) * ny_);
  for (int j = 0; j < ny_; ++j)
    for (int i = 0; i < nx_; ++i)
      heights_[static_cast<std::size_t>(j) * nx_ + i] =
          static_cast<float>(sample_function(x0_ + i * res_, y0_ + j * res_));
  tile_min_.assign(static_cast<std::size_t>(tx_) * ty_, std::numeric_limits<float>::max());
  tile_max_.assign(static_cast<std::size_t>(tx_) * ty_, std::numeric_limits<float>::lowest());
  max_h_ = std::numeric_limits<double>::lowest();
  min_h_ = std::numeric_limits<double>::max();
  for (int tj = 0; tj < ty_; ++tj)
    for (int ti = 0; ti < tx_; ++ti) {
      float lo = std::numeric_limits<float>::max(), hi = std::numeric_limits<float>::lowest();
      for (int j = tj * tile_; j <= (tj + 1) * tile_; ++j)
        for (int i = ti * tile_; i <= (ti + 1) * tile_; ++i) {
          lo = std::min(lo, h(i, j));
          hi = std::max(hi, h(i, j));
        }
      tile_min_[static_cast<std::size_t>(tj) * tx_ + ti] = lo;
      tile_max_[static_cast<std::size_t>(tj) * tx_ + ti] = hi;
      max_h_ = std::max(max_h_, static_cast<double>(hi));
      min_h_ = std::min(min_h_, static_cast<double>(lo));
    }
}

double Terrain::sample_function(double x, double y) const {
  return cfg_.relief_amplitude * fbm2(cfg_.relief, x, y, seed_) +
         cfg_.roughness_amplitude * fbm2(cfg_.roughness, x, y, seed_ + 101u) + cfg_.slope_x * x +
         cfg_.slope_y * y;
}

double Terrain::height(double x, double y) const {
  double u = (x - x0_) / res_, v = (y - y0_) / res_;
  u = std::clamp(u, 0.0, nx_ - 1.000001);
  v = std::clamp(v, 0.0, ny_ - 1.000001);
  const int i = static_cast<int>(u), j = static_cast<int>(v);
  const double fu = u - i, fv = v - j;
  const double h00 = h(i, j), h10 = h(i + 1, j), h01 = h(i, j + 1), h11 = h(i + 1, j + 1);
  return h00 + (h10 - h00) * fu + (h01 - h00) * fv + (h00 - h10 - h01 + h11) * fu * fv;
}

Vec3 Terrain::normal(double x, double y) const {
  double u = (x - x0_) / res_, v = (y - y0_) / res_;
  u = std::clamp(u, 0.0, nx_ - 1.000001);
  v = std::clamp(v, 0.0, ny_ - 1.000001);
  const int i = static_cast<int>(u), j = static_cast<int>(v);
  const double fu = u - i, fv = v - j;
  const double h00 = h(i, j), h10 = h(i + 1, j), h01 = h(i, j + 1), h11 = h(i + 1, j + 1);
  const double C = h00 - h10 - h01 + h11;
  const double gx = ((h10 - h00) + C * fv) / res_, gy = ((h01 - h00) + C * fu) / res_;
  return Vec3(-gx, -gy, 1.0).normalized();
}

bool Terrain::intersect_cell(int i, int j, const Vec3& o, const Vec3& d, double ta, double tb,
                             TerrainHit& hit) const {
  const double h00 = h(i, j), h10 = h(i + 1, j), h01 = h(i, j + 1), h11 = h(i + 1, j + 1);
  const double za = o.z() + d.z() * ta, zb = o.z() + d.z() * tb;
  const double cell_max = std::max(std::max(h00, h10), std::max(h01, h11));
  const double cell_min = std::min(std::min(h00, h10), std::min(h01, h11));
  if (std::min(za, zb) > cell_max || std::max(za, zb) < cell_min) return false;
  const double A = h10 - h00, B = h01 - h00, C = h00 - h10 - h01 + h11;
  const double u0 = (o.x() - (x0_ + i * res_)) / res_, v0 = (o.y() - (y0_ + j * res_)) / res_;
  const double du = d.x() / res_, dv = d.y() / res_;
  // f(t) = z(t) - h(t) = c0 + c1 t + c2 t^2
  const double c0 = o.z() - (h00 + A * u0 + B * v0 + C * u0 * v0);
  const double c1 = d.z() - (A * du + B * dv + C * (u0 * dv + v0 * du));
  const double c2 = -C * du * dv;
  const double eps = 1e-9;
  double roots[2];
  int n = 0;
  if (std::abs(c2) < 1e-12) {
    if (std::abs(c1) > 1e-15) roots[n++] = -c0 / c1;
  } else {
    const double disc = c1 * c1 - 4 * c2 * c0;
    if (disc < 0) return false;
    const double s = std::sqrt(disc);
    const double q = -0.5 * (c1 + (c1 >= 0 ? s : -s));
    double r1 = q / c2, r2 = (q != 0.0) ? c0 / q : r1;
    if (r1 > r2) std::swap(r1, r2);
    roots[n++] = r1;
    roots[n++] = r2;
  }
  for (int k = 0; k < n; ++k) {
    const double t = roots[k];
    if (t < ta - eps || t > tb + eps) continue;
    const double slope = c1 + 2 * c2 * t;  // df/dt: negative when entering from above
    if (slope > 0) continue;
    const double fu = std::clamp(u0 + du * t, 0.0, 1.0), fv = std::clamp(v0 + dv * t, 0.0, 1.0);
    const double gx = (A + C * fv) / res_, gy = (B + C * fu) / res_;
    hit.t = std::max(t, ta);
    hit.normal = Vec3(-gx, -gy, 1.0).normalized();
    return true;
  }
  return false;
}

bool Terrain::intersect_tile(int ti, int tj, const Vec3& o, const Vec3& d, double ta, double tb,
                             TerrainHit& hit) const {
  // 2D DDA over the cells of this tile between ta and tb.
  const double px = o.x() + d.x() * ta, py = o.y() + d.y() * ta;
  const int i_lo = ti * tile_, i_hi = (ti + 1) * tile_ - 1, j_lo = tj * tile_, j_hi = (tj + 1) * tile_ - 1;
  int i = std::clamp(static_cast<int>(std::floor((px - x0_) / res_)), i_lo, i_hi);
  int j = std::clamp(static_cast<int>(std::floor((py - y0_) / res_)), j_lo, j_hi);
  const double inf = std::numeric_limits<double>::infinity();
  const int si = d.x() > 0 ? 1 : -1, sj = d.y() > 0 ? 1 : -1;
  const double dtx = d.x() != 0 ? res_ / std::abs(d.x()) : inf;
  const double dty = d.y() != 0 ? res_ / std::abs(d.y()) : inf;
  double tnx = inf, tny = inf;
  if (d.x() != 0) tnx = (x0_ + (i + (si > 0 ? 1 : 0)) * res_ - o.x()) / d.x();
  if (d.y() != 0) tny = (y0_ + (j + (sj > 0 ? 1 : 0)) * res_ - o.y()) / d.y();
  double t_cur = ta;
  while (true) {
    const double t_next = std::min(std::min(tnx, tny), tb);
    if (intersect_cell(i, j, o, d, t_cur, t_next, hit)) return true;
    if (t_next >= tb) return false;
    if (tnx < tny) {
      i += si;
      t_cur = tnx;
      tnx += dtx;
      if (i < i_lo || i > i_hi) return false;
    } else {
      j += sj;
      t_cur = tny;
      tny += dty;
      if (j < j_lo || j > j_hi) return false;
    }
  }
}

}  // namespace galibr::sim
