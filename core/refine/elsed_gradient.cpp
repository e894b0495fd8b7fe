#include "core/refine/elsed_gradient.hpp"

#include <cstdlib>

namespace galibr::refine {

void GradientImages::ensure(int max_width, int max_height) {
  auto grow = [&](cv::Mat& m, int type) {
    if (m.empty() || m.cols < max_width || m.rows < max_height || m.type() != type)
      m.create(max_height, max_width, type);
  };
  grow(blurred, CV_8U);
  grow(tmp, CV_16U);
  grow(dx, CV_16S);
  grow(dy, CV_16S);
  grow(magnitude, CV_16S);
  grow(direction, CV_8U);
}

namespace {
// Integer 5-tap Gaussian for sigma 1: exp(-x^2/2) normalised to 256 -> 14 62 104 62 14.
constexpr int kG0 = 104, kG1 = 62, kG2 = 14;

inline int clampi(int v, int lo, int hi) { return v < lo ? lo : (v > hi ? hi : v); }

void blur5(const cv::Mat& src, cv::Mat& tmp, cv::Mat& dst) {
  const int w = src.cols, h = src.rows;
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* s = src.ptr<std::uint8_t>(y);
    std::uint16_t* t = tmp.ptr<std::uint16_t>(y);
    if (w < 5) {
      for (int x = 0; x < w; ++x)
        t[x] = static_cast<std::uint16_t>(kG0 * s[x] + kG1 * (s[clampi(x - 1, 0, w - 1)] + s[clampi(x + 1, 0, w - 1)]) +
                                          kG2 * (s[clampi(x - 2, 0, w - 1)] + s[clampi(x + 2, 0, w - 1)]));
      continue;
    }
    for (int x = 0; x < 2; ++x)
      t[x] = static_cast<std::uint16_t>(kG0 * s[x] + kG1 * (s[clampi(x - 1, 0, w - 1)] + s[x + 1]) +
                                        kG2 * (s[clampi(x - 2, 0, w - 1)] + s[x + 2]));
    for (int x = 2; x < w - 2; ++x)
      t[x] = static_cast<std::uint16_t>(kG0 * s[x] + kG1 * (s[x - 1] + s[x + 1]) + kG2 * (s[x - 2] + s[x + 2]));
    for (int x = w - 2; x < w; ++x)
      t[x] = static_cast<std::uint16_t>(kG0 * s[x] + kG1 * (s[x - 1] + s[clampi(x + 1, 0, w - 1)]) +
                                        kG2 * (s[x - 2] + s[clampi(x + 2, 0, w - 1)]));
  }
  for (int y = 0; y < h; ++y) {
    const std::uint16_t* r0 = tmp.ptr<std::uint16_t>(clampi(y - 2, 0, h - 1));
    const std::uint16_t* r1 = tmp.ptr<std::uint16_t>(clampi(y - 1, 0, h - 1));
    const std::uint16_t* r2 = tmp.ptr<std::uint16_t>(y);
    const std::uint16_t* r3 = tmp.ptr<std::uint16_t>(clampi(y + 1, 0, h - 1));
    const std::uint16_t* r4 = tmp.ptr<std::uint16_t>(clampi(y + 2, 0, h - 1));
    std::uint8_t* d = dst.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x) {
      const std::uint32_t v = static_cast<std::uint32_t>(kG0) * r2[x] +
                              static_cast<std::uint32_t>(kG1) * (r1[x] + r3[x]) +
                              static_cast<std::uint32_t>(kG2) * (r0[x] + r4[x]);
      d[x] = static_cast<std::uint8_t>((v + 32768u) >> 16);
    }
  }
}
}  // namespace

bool compute_gradient(const GradientConfig& config, const cv::Mat& gray, GradientImages& buffers,
                      GradientImages& out) {
  if (gray.empty() || gray.type() != CV_8U) return false;
  const int w = gray.cols, h = gray.rows;
  if (buffers.blurred.empty() || w > buffers.blurred.cols || h > buffers.blurred.rows) return false;
  const cv::Rect roi(0, 0, w, h);
  out.blurred = buffers.blurred(roi);
  out.tmp = buffers.tmp(roi);
  out.dx = buffers.dx(roi);
  out.dy = buffers.dy(roi);
  out.magnitude = buffers.magnitude(roi);
  out.direction = buffers.direction(roi);
  const cv::Mat* src = &gray;
  if (config.blur) {
    blur5(gray, out.tmp, out.blurred);
    src = &out.blurred;
  }
  const int th = config.gradient_threshold;
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* a = src->ptr<std::uint8_t>(clampi(y - 1, 0, h - 1));
    const std::uint8_t* b = src->ptr<std::uint8_t>(y);
    const std::uint8_t* c = src->ptr<std::uint8_t>(clampi(y + 1, 0, h - 1));
    std::int16_t* gx = out.dx.ptr<std::int16_t>(y);
    std::int16_t* gy = out.dy.ptr<std::int16_t>(y);
    std::int16_t* g = out.magnitude.ptr<std::int16_t>(y);
    std::uint8_t* dir = out.direction.ptr<std::uint8_t>(y);
    // One pixel: Sobel with the columns xl, x, xr (clamped at the borders by the caller).
    auto pixel = [&](int x, int xl, int xr) {
      const int vx = (a[xr] - a[xl]) + 2 * (b[xr] - b[xl]) + (c[xr] - c[xl]);
      const int vy = (c[xl] - a[xl]) + 2 * (c[x] - a[x]) + (c[xr] - a[xr]);
      gx[x] = static_cast<std::int16_t>(vx);
      gy[x] = static_cast<std::int16_t>(vy);
      const int ax = std::abs(vx), ay = std::abs(vy);
      const int m = ax + ay;
      const bool strong = m >= th;
      g[x] = static_cast<std::int16_t>(strong ? m : 0);
      dir[x] = strong ? (ax >= ay ? kEdgeVertical : kEdgeHorizontal) : std::uint8_t{0};
    };
    if (w < 2) {
      for (int x = 0; x < w; ++x) pixel(x, 0, w - 1);
      continue;
    }
    pixel(0, 0, 1);
    for (int x = 1; x < w - 1; ++x) pixel(x, x - 1, x + 1);  // interior: no clamping (vectorises)
    pixel(w - 1, w - 2, w - 1);
  }
  return true;
}

}  // namespace galibr::refine
