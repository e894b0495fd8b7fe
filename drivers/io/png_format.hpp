#pragma once
// What the PNG decoder and encoder share from the PNG specification (2nd edition): the file
// signature (§5.2) and the Paeth predictor (§9.4).
#include <cstdint>
#include <cstdlib>

namespace galibr::drivers::png_format {

inline constexpr std::uint8_t kSignature[8] = {137, 80, 78, 71, 13, 10, 26, 10};

// a = left, b = above, c = upper left.
inline int paeth(int a, int b, int c) {
  const int p = a + b - c;
  const int pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return a;
  return pb <= pc ? b : c;
}

}  // namespace galibr::drivers::png_format
