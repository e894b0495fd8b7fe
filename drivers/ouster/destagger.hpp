#pragma once
// Staggered <-> destaggered column index. A staggered image is indexed by measurement_id (all
// pixels of a column fired at one encoder angle); destaggered puts every beam's pixel at its true
// azimuth: destaggered[u][(m + shift[u]) mod W] = staggered[u][m].
#include <cstddef>
#include <vector>

namespace galibr::drivers::ouster {

inline int destaggered_column(int m, int shift, int width) {
  return ((m + shift) % width + width) % width;
}

template <typename T>
std::vector<T> destagger(const std::vector<T>& staggered, int rows, int width, const std::vector<int>& shifts,
                         bool inverse = false) {
  std::vector<T> out(staggered.size());
  for (int u = 0; u < rows; ++u) {
    const int s = inverse ? -shifts[static_cast<std::size_t>(u)] : shifts[static_cast<std::size_t>(u)];
    const std::size_t base = static_cast<std::size_t>(u) * width;
    for (int m = 0; m < width; ++m) out[base + destaggered_column(m, s, width)] = staggered[base + m];
  }
  return out;
}

}  // namespace galibr::drivers::ouster
