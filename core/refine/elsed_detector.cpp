#include "core/refine/elsed_detector.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace galibr::refine {

namespace {
// Edge-map labels.
constexpr std::uint8_t kNone = 0;
constexpr std::uint8_t kEdge = 1;      // drawn, not (yet) part of a segment
constexpr std::uint8_t kInlier = 2;    // pixel of a segment
constexpr std::uint8_t kOutlier = 3;   // drawn but off the current segment's line
constexpr std::uint8_t kJunction = 4;  // gap pixel a jump went over
constexpr int kWindowSlide = 2;        // pixels dropped from the fit window when a fit fails
constexpr int kMaxTasks = 512;         // restart branches pending per anchor
constexpr int kMaxJumpsPerEnd = 16;
}  // namespace

float LineSegment::length() const { return std::hypot(x1 - x0, y1 - y0); }

// Running-sum total-least-squares line fit (coordinates relative to the first pixel added).
struct ElsedDetector::LineFit {
  double ox = 0, oy = 0;
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  double mx = 0, my = 0, ux = 1, uy = 0, mse = 0;
  void reset() { n = sx = sy = sxx = sxy = syy = 0; }
  void add(double x, double y) {
    if (n == 0) { ox = std::floor(x); oy = std::floor(y); }
    const double X = x - ox, Y = y - oy;
    n += 1; sx += X; sy += Y; sxx += X * X; sxy += X * Y; syy += Y * Y;
  }
  void solve() {
    mx = sx / n; my = sy / n;
    const double cxx = sxx / n - mx * mx, cxy = sxy / n - mx * my, cyy = syy / n - my * my;
    const double half_tr = 0.5 * (cxx + cyy);
    const double det = cxx * cyy - cxy * cxy;
    const double disc = std::sqrt(std::max(0.0, half_tr * half_tr - det));
    const double l1 = half_tr + disc, l2 = half_tr - disc;
    mse = std::max(0.0, l2);
    double vx, vy;
    if (std::abs(cxy) > 1e-12) { vx = l1 - cyy; vy = cxy; }
    else if (cxx >= cyy) { vx = 1; vy = 0; }
    else { vx = 0; vy = 1; }
    const double norm = std::hypot(vx, vy);
    ux = vx / norm; uy = vy / norm;
  }
  double distance(double x, double y) const {
    const double X = x - ox - mx, Y = y - oy - my;
    return std::abs(-uy * X + ux * Y);
  }
  // Orthogonal projection of a pixel onto the line (image coordinates).
  void project(double x, double y, float* px, float* py) const {
    const double X = x - ox - mx, Y = y - oy - my;
    const double t = X * ux + Y * uy;
    *px = static_cast<float>(ox + mx + t * ux);
    *py = static_cast<float>(oy + my + t * uy);
  }
};

struct ElsedDetector::Walk {
  LineFit fit;
  Pixel back{0, 0}, front{0, 0};  // segment ends; `front` is the one being extended
  bool active = false;
};

ElsedDetector::ElsedDetector(const ElsedConfig& config, int max_width, int max_height)
    : config_(config), max_width_(max_width), max_height_(max_height) {
  config_.min_line_length = std::max(3, config_.min_line_length);
  config_.max_outliers = std::max(0, config_.max_outliers);
  gray_buffer_.create(max_height, max_width, CV_8U);
  grad_buffers_.ensure(max_width, max_height);
  edge_map_buffer_.create(max_height, max_width, CV_8U);
  const int min_len = config_.min_line_length;
  window_.reserve(min_len + 4);
  seed_.reserve(min_len + 4);
  outliers_.reserve(config_.max_outliers + 4);
  int max_jump = 0;
  for (int j : config_.junction_sizes) max_jump = std::max(max_jump, j);
  jump_.reserve(max_jump + 4);
  tasks_.reserve(kMaxTasks);
  segments_.reserve(std::max(1, config_.max_segments));
}

namespace {
inline bool inside(int x, int y, int w, int h) { return x >= 1 && y >= 1 && x < w - 1 && y < h - 1; }

// Sub-pixel ridge position: parabola through the magnitude across the edge (the drawn pixel is the
// ridge maximum only to the nearest pixel). Used for the line fit, not for the drawing itself.
inline void subpixel(const GradientImages& g, int x, int y, double* sx, double* sy) {
  *sx = x;
  *sy = y;
  const cv::Mat& G = g.magnitude;
  const bool horizontal = g.direction.ptr<std::uint8_t>(y)[x] == kEdgeHorizontal;
  const double a = horizontal ? G.ptr<std::int16_t>(y - 1)[x] : G.ptr<std::int16_t>(y)[x - 1];
  const double b = G.ptr<std::int16_t>(y)[x];
  const double c = horizontal ? G.ptr<std::int16_t>(y + 1)[x] : G.ptr<std::int16_t>(y)[x + 1];
  const double den = a - 2 * b + c;
  if (a <= 0 || c <= 0 || den >= 0 || b < a || b < c) return;
  const double off = std::clamp(0.5 * (a - c) / den, -0.5, 0.5);
  if (horizontal) *sy += off; else *sx += off;
}
}  // namespace

// One step along the gradient ridge (reference/elsed.md §2.1).
void ElsedDetector::step(int x, int y, int px, int py, int* nx, int* ny) const {
  const cv::Mat& G = grad_.magnitude;
  auto g = [&](int xx, int yy) -> int { return G.ptr<std::int16_t>(yy)[xx]; };
  const std::uint8_t d = grad_.direction.ptr<std::uint8_t>(y)[x];
  const int mx = x - px, my = y - py;
  if (d == kEdgeHorizontal) {
    if (mx != 0) {
      const int cx = x + (mx > 0 ? 1 : -1);
      const int gu = g(cx, y - 1), gs = g(cx, y), gd = g(cx, y + 1);
      *nx = cx;
      *ny = (gu > gs && gu > gd) ? y - 1 : ((gd > gs && gd > gu) ? y + 1 : y);
    } else {
      const int cy = y + (my > 0 ? 1 : -1);
      *ny = cy;
      *nx = g(x - 1, cy) > g(x + 1, cy) ? x - 1 : x + 1;
    }
  } else {
    if (my != 0) {
      const int cy = y + (my > 0 ? 1 : -1);
      const int gl = g(x - 1, cy), gs = g(x, cy), gr = g(x + 1, cy);
      *ny = cy;
      *nx = (gl > gs && gl > gr) ? x - 1 : ((gr > gs && gr > gl) ? x + 1 : x);
    } else {
      const int cx = x + (mx > 0 ? 1 : -1);
      *nx = cx;
      *ny = g(cx, y - 1) > g(cx, y + 1) ? y - 1 : y + 1;
    }
  }
}

bool ElsedDetector::chain(Pixel cur, Pixel prev, bool record_seed, Walk& w, Pixel* seg_cur,
                          Pixel* seg_prev) {
  const int min_len = config_.min_line_length;
  const cv::Mat& G = grad_.magnitude;
  for (;;) {
    if (static_cast<int>(window_.size()) >= min_len) {
      LineFit fit;
      for (const Pixel& p : window_) {
        double fx, fy;
        subpixel(grad_, p.x, p.y, &fx, &fy);
        fit.add(fx, fy);
      }
      fit.solve();
      if (fit.mse < config_.line_fit_error) {
        w.fit = fit;
        w.back = window_.front();
        w.front = window_.back();
        w.active = true;
        for (const Pixel& p : window_) edge_map_.ptr<std::uint8_t>(p.y)[p.x] = kInlier;
        *seg_cur = cur;
        *seg_prev = prev;
        return true;
      }
      window_.erase(window_.begin(), window_.begin() + kWindowSlide);
    }
    int nx, ny;
    step(cur.x, cur.y, prev.x, prev.y, &nx, &ny);
    if (!inside(nx, ny, width_, height_) || G.ptr<std::int16_t>(ny)[nx] == 0 ||
        edge_map_.ptr<std::uint8_t>(ny)[nx] != kNone)
      return false;
    edge_map_.ptr<std::uint8_t>(ny)[nx] = kEdge;
    const Pixel next{nx, ny};
    window_.push_back(next);
    if (record_seed && static_cast<int>(seed_.size()) < min_len - 1) seed_.push_back(next);
    prev = cur;
    cur = next;
  }
}

ElsedDetector::Stop ElsedDetector::extend(Walk& w, Pixel cur, Pixel prev) {
  outliers_.clear();
  const cv::Mat& G = grad_.magnitude;
  const double th = config_.pixel_to_line;
  for (;;) {
    int nx, ny;
    step(cur.x, cur.y, prev.x, prev.y, &nx, &ny);
    if (!inside(nx, ny, width_, height_)) return Stop::kBorder;
    if (G.ptr<std::int16_t>(ny)[nx] == 0) return Stop::kNoGradient;
    std::uint8_t& label = edge_map_.ptr<std::uint8_t>(ny)[nx];
    if (label != kNone) return Stop::kHitEdge;
    if (w.fit.distance(nx, ny) < th) {
      double fx, fy;
      subpixel(grad_, nx, ny, &fx, &fy);
      w.fit.add(fx, fy);
      w.fit.solve();
      label = kInlier;
      w.front = Pixel{nx, ny};
      outliers_.clear();
    } else {
      label = kOutlier;
      outliers_.push_back(Pixel{nx, ny});
      if (static_cast<int>(outliers_.size()) > config_.max_outliers) return Stop::kOutliers;
    }
    prev = cur;
    cur = Pixel{nx, ny};
  }
}

// Jump over a small gap at w.front along the line (reference/elsed.md §3).
bool ElsedDetector::try_jump(Walk& w, Pixel* cur, Pixel* prev) {
  const LineFit& f = w.fit;
  double ux = f.ux, uy = f.uy;
  const double ex = w.front.x - w.back.x, ey = w.front.y - w.back.y;
  if (ex * ux + ey * uy < 0) { ux = -ux; uy = -uy; }
  if (ex == 0 && ey == 0) return false;
  float qx, qy;
  f.project(w.front.x, w.front.y, &qx, &qy);
  const cv::Mat& G = grad_.magnitude;
  const double th = config_.pixel_to_line;
  const bool run_horizontal = std::abs(ux) >= std::abs(uy);
  const double nxl = -uy, nyl = ux;  // segment normal
  const double sin_th = std::sin(config_.junction_angle);
  for (int J : config_.junction_sizes) {
    if (J <= 0 || f.n <= J) continue;
    const double tx = qx + J * ux, ty = qy + J * uy;
    const int x0 = static_cast<int>(std::floor(tx)), y0 = static_cast<int>(std::floor(ty));
    int best = 0;
    Pixel land{0, 0};
    for (int dy = 0; dy <= 1; ++dy)
      for (int dx = 0; dx <= 1; ++dx) {
        const int x = x0 + dx, y = y0 + dy;
        if (!inside(x, y, width_, height_)) continue;
        const int g = G.ptr<std::int16_t>(y)[x];
        if (g > best && edge_map_.ptr<std::uint8_t>(y)[x] == kNone) { best = g; land = Pixel{x, y}; }
      }
    if (best == 0 || f.distance(land.x, land.y) >= th) continue;
    jump_.clear();
    jump_.push_back(land);
    Pixel c = land;
    Pixel p = run_horizontal ? Pixel{land.x - (ux > 0 ? 1 : -1), land.y}
                             : Pixel{land.x, land.y - (uy > 0 ? 1 : -1)};
    bool ok = true;
    while (static_cast<int>(jump_.size()) < J) {
      int nx, ny;
      step(c.x, c.y, p.x, p.y, &nx, &ny);
      if (!inside(nx, ny, width_, height_) || G.ptr<std::int16_t>(ny)[nx] == 0 ||
          edge_map_.ptr<std::uint8_t>(ny)[nx] != kNone || f.distance(nx, ny) >= th) {
        ok = false;
        break;
      }
      p = c;
      c = Pixel{nx, ny};
      jump_.push_back(c);
    }
    if (!ok) continue;
    // Structure tensor of the jumped pixels and their across-line neighbours.
    double a = 0, b = 0, cc = 0;
    for (const Pixel& q : jump_) {
      for (int k = -1; k <= 1; ++k) {
        const int x = run_horizontal ? q.x : q.x + k;
        const int y = run_horizontal ? q.y + k : q.y;
        const double gx = grad_.dx.ptr<std::int16_t>(y)[x], gy = grad_.dy.ptr<std::int16_t>(y)[x];
        a += gx * gx; b += gx * gy; cc += gy * gy;
      }
    }
    const double half_tr = 0.5 * (a + cc);
    const double disc = std::sqrt(std::max(0.0, 0.25 * (a - cc) * (a - cc) + b * b));
    const double l1 = half_tr + disc, l2 = half_tr - disc;
    if (l1 <= 0) continue;
    if (l2 > 0 && std::sqrt(l1 / l2) <= config_.junction_eigen_ratio) continue;
    double vx = b, vy = l1 - a;
    if (std::abs(vx) + std::abs(vy) < 1e-12) { vx = l1 - cc; vy = b; }
    const double vn = std::hypot(vx, vy);
    if (vn <= 0 || std::abs(vx * nyl - vy * nxl) > sin_th * vn) continue;
    // Accept: mark the gap, add the jumped pixels to the segment.
    {
      int x = w.front.x, y = w.front.y;
      const int dxs = std::abs(land.x - x), dys = -std::abs(land.y - y);
      const int sx = x < land.x ? 1 : -1, sy = y < land.y ? 1 : -1;
      int err = dxs + dys;
      for (;;) {
        if (x == land.x && y == land.y) break;
        const int e2 = 2 * err;
        if (e2 >= dys) { err += dys; x += sx; }
        if (e2 <= dxs) { err += dxs; y += sy; }
        std::uint8_t& l = edge_map_.ptr<std::uint8_t>(y)[x];
        if (l == kNone) l = kJunction;
      }
    }
    for (const Pixel& q : jump_) {
      double fx, fy;
      subpixel(grad_, q.x, q.y, &fx, &fy);
      w.fit.add(fx, fy);
      edge_map_.ptr<std::uint8_t>(q.y)[q.x] = kInlier;
    }
    w.fit.solve();
    w.front = jump_.back();
    *cur = jump_.back();
    *prev = jump_.size() >= 2 ? jump_[jump_.size() - 2] : p;
    return true;
  }
  return false;
}

void ElsedDetector::grow_segment(Walk& w, Pixel cur, Pixel prev, const Task* anchor_back) {
  const bool jumps = config_.treat_junctions;
  for (int side = 0; side < 2; ++side) {
    bool draw = true;
    if (side == 1) {
      std::swap(w.back, w.front);
      if (anchor_back != nullptr) {
        cur = anchor_back->start;
        prev = anchor_back->prev;
      } else {
        draw = jumps && try_jump(w, &cur, &prev);
      }
    }
    int jumps_done = 0;
    while (draw) {
      const Stop stop = extend(w, cur, prev);
      if (stop == Stop::kOutliers) {
        // Free the outlier run and restart drawing there without a segment: a new segment may
        // begin where this one bent.
        for (const Pixel& p : outliers_) edge_map_.ptr<std::uint8_t>(p.y)[p.x] = kNone;
        if (static_cast<int>(tasks_.size()) < kMaxTasks) tasks_.push_back(Task{outliers_.front(), w.front});
      }
      draw = false;
      if (jumps && (stop == Stop::kOutliers || stop == Stop::kHitEdge) && jumps_done < kMaxJumpsPerEnd &&
          try_jump(w, &cur, &prev)) {
        ++jumps_done;
        draw = true;
      }
    }
  }
  finish_segment(w);
}

void ElsedDetector::finish_segment(const Walk& w) {
  if (w.fit.n < config_.min_line_length) return;
  LineSegment s;
  w.fit.project(w.back.x, w.back.y, &s.x0, &s.y0);
  w.fit.project(w.front.x, w.front.y, &s.x1, &s.y1);
  const float len = s.length();
  if (!(len >= 2.0f)) return;  // also rejects NaN
  s.salience = len;
  if (config_.validate && !validate_segment(s, &s.salience)) return;
  if (static_cast<int>(segments_.size()) >= config_.max_segments) {
    ++segments_dropped_;
    return;
  }
  segments_.push_back(s);
}

void ElsedDetector::draw_from_anchor(int ax, int ay) {
  const bool horizontal = grad_.direction.ptr<std::uint8_t>(ay)[ax] == kEdgeHorizontal;
  const Pixel a{ax, ay};
  const Task backward{a, horizontal ? Pixel{ax + 1, ay} : Pixel{ax, ay + 1}};
  const Pixel fwd_prev = horizontal ? Pixel{ax - 1, ay} : Pixel{ax, ay - 1};
  edge_map_.ptr<std::uint8_t>(ay)[ax] = kEdge;
  tasks_.clear();
  seed_.clear();
  window_.clear();
  window_.push_back(a);
  Walk w;
  Pixel cur, prev;
  if (chain(a, fwd_prev, true, w, &cur, &prev)) {
    const bool starts_at_anchor = w.back.x == a.x && w.back.y == a.y;
    grow_segment(w, cur, prev, starts_at_anchor ? &backward : nullptr);
  } else {
    // Draw the other side, re-using the first pixels of this side so a short segment through the
    // anchor is not lost.
    window_.clear();
    for (auto it = seed_.rbegin(); it != seed_.rend(); ++it) window_.push_back(*it);
    window_.push_back(a);
    Walk w2;
    if (chain(a, backward.prev, false, w2, &cur, &prev)) grow_segment(w2, cur, prev, nullptr);
  }
  while (!tasks_.empty()) {
    const Task t = tasks_.back();
    tasks_.pop_back();
    const Pixel s = t.start;
    if (!inside(s.x, s.y, width_, height_) || edge_map_.ptr<std::uint8_t>(s.y)[s.x] != kNone ||
        grad_.magnitude.ptr<std::int16_t>(s.y)[s.x] == 0)
      continue;
    edge_map_.ptr<std::uint8_t>(s.y)[s.x] = kEdge;
    window_.clear();
    window_.push_back(s);
    Walk wt;
    if (chain(s, t.prev, false, wt, &cur, &prev)) grow_segment(wt, cur, prev, nullptr);
  }
}

int ElsedDetector::scan_anchors(int th) {
  const int s = std::max(1, config_.scan_interval);
  const cv::Mat& G = grad_.magnitude;
  int count = 0;
  for (int y = 1; y < height_ - 1; ++y) {
    const std::int16_t* g0 = G.ptr<std::int16_t>(y - 1);
    const std::int16_t* g1 = G.ptr<std::int16_t>(y);
    const std::int16_t* g2 = G.ptr<std::int16_t>(y + 1);
    const std::uint8_t* dir = grad_.direction.ptr<std::uint8_t>(y);
    const std::uint8_t* lab = edge_map_.ptr<std::uint8_t>(y);
    const bool row_on_grid = y % s == 0;
    for (int x = 1; x < width_ - 1; ++x) {
      const int g = g1[x];
      if (g == 0 || lab[x] != kNone) continue;
      bool anchor;
      if (dir[x] == kEdgeHorizontal)
        anchor = x % s == 0 && g >= g0[x] + th && g >= g2[x] + th;
      else
        anchor = row_on_grid && g >= g1[x - 1] + th && g >= g1[x + 1] + th;
      if (!anchor) continue;
      ++count;
      draw_from_anchor(x, y);
    }
  }
  return count;
}

bool ElsedDetector::validate_segment(const LineSegment& s, float* salience) const {
  const float len = s.length();
  const float ux = (s.x1 - s.x0) / len, uy = (s.y1 - s.y0) / len;
  const float nx = -uy, ny = ux;
  const float margin = std::min(5.0f, 0.1f * len);
  const float sin_th = static_cast<float>(std::sin(config_.validation_angle));
  int in = 0, out = 0;
  const int w = width_, h = height_;
  for (float t = margin; t <= len - margin; t += 1.0f) {
    const float x = s.x0 + t * ux, y = s.y0 + t * uy;
    const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
    if (x0 < 0 || y0 < 0 || x0 + 1 >= w || y0 + 1 >= h) { ++out; continue; }
    const float fx = x - x0, fy = y - y0;
    auto bil = [&](const cv::Mat& m) {
      const std::int16_t* r0 = m.ptr<std::int16_t>(y0);
      const std::int16_t* r1 = m.ptr<std::int16_t>(y0 + 1);
      return (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x0 + 1]) + fy * ((1 - fx) * r1[x0] + fx * r1[x0 + 1]);
    };
    const float gx = bil(grad_.dx), gy = bil(grad_.dy);
    const float gn = std::hypot(gx, gy);
    // angle between gradient and segment normal, modulo pi
    if (gn > 0 && std::abs(gx * ny - gy * nx) <= sin_th * gn) ++in; else ++out;
  }
  *salience = static_cast<float>(in);
  return in > out;
}

void elsed_gray(const cv::Mat& bgr, cv::Mat& gray) {
  const int cn = bgr.channels();
  if (cn == 3) {  // the usual case, with the stride a constant (the loop vectorises)
    for (int y = 0; y < bgr.rows; ++y) {
      const std::uint8_t* s = bgr.ptr<std::uint8_t>(y);
      std::uint8_t* d = gray.ptr<std::uint8_t>(y);
      for (int x = 0; x < bgr.cols; ++x)
        d[x] = static_cast<std::uint8_t>((29 * s[3 * x] + 150 * s[3 * x + 1] + 77 * s[3 * x + 2] + 128) >> 8);
    }
    return;
  }
  for (int y = 0; y < bgr.rows; ++y) {
    const std::uint8_t* s = bgr.ptr<std::uint8_t>(y);
    std::uint8_t* d = gray.ptr<std::uint8_t>(y);
    for (int x = 0; x < bgr.cols; ++x, s += cn)
      d[x] = static_cast<std::uint8_t>((29 * s[0] + 150 * s[1] + 77 * s[2] + 128) >> 8);
  }
}

const std::vector<LineSegment>& ElsedDetector::detect(const cv::Mat& image) {
  segments_.clear();
  segments_dropped_ = 0;
  anchors_found_ = 0;
  if (image.empty() || image.cols > max_width_ || image.rows > max_height_) return segments_;
  width_ = image.cols;
  height_ = image.rows;
  cv::Mat gray;
  if (image.type() == CV_8UC1) {
    gray = image;
  } else if (image.type() == CV_8UC3 || image.type() == CV_8UC4) {
    gray = gray_buffer_(cv::Rect(0, 0, width_, height_));
    elsed_gray(image, gray);
  } else {
    return segments_;
  }
  if (!compute_gradient(config_.gradient, gray, grad_buffers_, grad_)) return segments_;
  edge_map_ = edge_map_buffer_(cv::Rect(0, 0, width_, height_));
  for (int y = 0; y < height_; ++y) std::memset(edge_map_.ptr<std::uint8_t>(y), 0, width_);
  int th = config_.anchor_threshold;
  anchors_found_ = scan_anchors(th);
  while (anchors_found_ == 0 && th > 0) {
    th /= 2;
    anchors_found_ = scan_anchors(th);
  }
  return segments_;
}

}  // namespace galibr::refine
