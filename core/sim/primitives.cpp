#include "core/sim/primitives.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace galibr::sim {

double Primitive::bounding_radius_xy() const {
  switch (shape) {
    case Shape::kCylinder: return half.x();
    case Shape::kEllipsoid: return std::max(half.x(), half.y());
    case Shape::kBox: return std::hypot(half.x(), half.y());
  }
  return 0;
}

Primitive make_cylinder(const Vec3& base, double radius, double height, Material m) {
  Primitive p;
  p.shape = Shape::kCylinder;
  p.material = m;
  p.center = base + Vec3(0, 0, 0.5 * height);
  p.half = Vec3(radius, radius, 0.5 * height);
  return p;
}

Primitive make_ellipsoid(const Vec3& center, const Vec3& radii, Material m) {
  Primitive p;
  p.shape = Shape::kEllipsoid;
  p.material = m;
  p.center = center;
  p.half = radii;
  return p;
}

Primitive make_box(const Vec3& center, const Vec3& half, double yaw, Material m) {
  Primitive p;
  p.shape = Shape::kBox;
  p.material = m;
  p.center = center;
  p.half = half;
  p.yaw = yaw;
  p.cos_yaw = std::cos(yaw);
  p.sin_yaw = std::sin(yaw);
  return p;
}

namespace {

bool hit_cylinder(const Primitive& p, const Vec3& o, const Vec3& d, double t_min, double t_max,
                  double& t_out, Vec3& n_out) {
  const double ox = o.x() - p.center.x(), oy = o.y() - p.center.y(), oz = o.z() - p.center.z();
  const double r = p.half.x(), hz = p.half.z();
  double best = t_max;
  bool found = false;
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a > 1e-14) {
    const double b = ox * d.x() + oy * d.y();
    const double c = ox * ox + oy * oy - r * r;
    const double disc = b * b - a * c;
    if (disc < 0) return false;  // the infinite cylinder is missed, so are the caps
    const double t = (-b - std::sqrt(disc)) / a;
    if (t > t_min && t < best) {
      const double z = oz + t * d.z();
      if (std::abs(z) <= hz) {
        best = t;
        n_out = Vec3((ox + t * d.x()) / r, (oy + t * d.y()) / r, 0);
        found = true;
      }
    }
  }
  if (std::abs(d.z()) > 1e-14) {
    for (double cap : {hz, -hz}) {
      const double t = (cap - oz) / d.z();
      if (t <= t_min || t >= best) continue;
      const double x = ox + t * d.x(), y = oy + t * d.y();
      if (x * x + y * y <= r * r) {
        best = t;
        n_out = Vec3(0, 0, cap > 0 ? 1 : -1);
        found = true;
      }
    }
  }
  if (found) t_out = best;
  return found;
}

bool hit_ellipsoid(const Primitive& p, const Vec3& o, const Vec3& d, double t_min, double t_max,
                   double& t_out, Vec3& n_out) {
  const Vec3 oc = (o - p.center).cwiseQuotient(p.half);
  const Vec3 dc = d.cwiseQuotient(p.half);
  const double a = dc.squaredNorm(), b = oc.dot(dc), c = oc.squaredNorm() - 1.0;
  const double disc = b * b - a * c;
  if (disc < 0) return false;
  const double t = (-b - std::sqrt(disc)) / a;
  if (t <= t_min || t >= t_max) return false;
  const Vec3 q = oc + t * dc;
  n_out = q.cwiseQuotient(p.half).normalized();
  t_out = t;
  return true;
}

bool hit_box(const Primitive& p, const Vec3& o, const Vec3& d, double t_min, double t_max,
             double& t_out, Vec3& n_out) {
  const double c = p.cos_yaw, s = p.sin_yaw;
  const Vec3 ow = o - p.center;
  const Vec3 ol(c * ow.x() + s * ow.y(), -s * ow.x() + c * ow.y(), ow.z());
  const Vec3 dl(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
  double t0 = -std::numeric_limits<double>::infinity(), t1 = std::numeric_limits<double>::infinity();
  int axis = -1;
  double sign = 0;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(dl[k]) < 1e-14) {
      if (std::abs(ol[k]) > p.half[k]) return false;
      continue;
    }
    double ta = (-p.half[k] - ol[k]) / dl[k], tb = (p.half[k] - ol[k]) / dl[k];
    double sg = -1;
    if (ta > tb) {
      std::swap(ta, tb);
      sg = 1;
    }
    if (ta > t0) {
      t0 = ta;
      axis = k;
      sign = sg;
    }
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  if (axis < 0 || t0 <= t_min || t0 >= t_max) return false;
  Vec3 nl = Vec3::Zero();
  nl[axis] = sign;
  n_out = Vec3(c * nl.x() - s * nl.y(), s * nl.x() + c * nl.y(), nl.z());
  t_out = t0;
  return true;
}

}  // namespace

bool intersect(const Primitive& p, const Vec3& o, const Vec3& d, double t_min, double t_max,
               double& t, Vec3& normal) {
  switch (p.shape) {
    case Shape::kCylinder: return hit_cylinder(p, o, d, t_min, t_max, t, normal);
    case Shape::kEllipsoid: return hit_ellipsoid(p, o, d, t_min, t_max, t, normal);
    case Shape::kBox: return hit_box(p, o, d, t_min, t_max, t, normal);
  }
  return false;
}

}  // namespace galibr::sim
