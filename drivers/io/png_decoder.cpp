#include "drivers/io/png_decoder.hpp"

#include <libdeflate.h>

#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

namespace galibr::drivers {

namespace {

constexpr std::uint8_t kSignature[8] = {137, 80, 78, 71, 13, 10, 26, 10};

std::uint32_t be32(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | p[3];
}

struct DecompressorDeleter {
  void operator()(libdeflate_decompressor* d) const { libdeflate_free_decompressor(d); }
};

// One decompressor per thread, made on first use (it holds ~30 kB of tables).
libdeflate_decompressor* decompressor() {
  thread_local std::unique_ptr<libdeflate_decompressor, DecompressorDeleter> d(libdeflate_alloc_decompressor());
  return d.get();
}

int paeth(int a, int b, int c) {
  const int p = a + b - c;
  const int pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return a;
  return pb <= pc ? b : c;
}

// Undoes one row's filter in place. `prev` is the previous (already unfiltered) row, or all zeros.
template <int Bpp>
bool unfilter_row(int filter, std::uint8_t* row, const std::uint8_t* prev, std::size_t n) {
  switch (filter) {
    case 0:
      return true;
    case 1:
      for (std::size_t i = Bpp; i < n; ++i) row[i] = static_cast<std::uint8_t>(row[i] + row[i - Bpp]);
      return true;
    case 2:
      for (std::size_t i = 0; i < n; ++i) row[i] = static_cast<std::uint8_t>(row[i] + prev[i]);
      return true;
    case 3:
      for (std::size_t i = 0; i < Bpp; ++i) row[i] = static_cast<std::uint8_t>(row[i] + (prev[i] >> 1));
      for (std::size_t i = Bpp; i < n; ++i)
        row[i] = static_cast<std::uint8_t>(row[i] + ((row[i - Bpp] + prev[i]) >> 1));
      return true;
    case 4:
      for (std::size_t i = 0; i < Bpp; ++i) row[i] = static_cast<std::uint8_t>(row[i] + prev[i]);
      for (std::size_t i = Bpp; i < n; ++i)
        row[i] = static_cast<std::uint8_t>(row[i] + paeth(row[i - Bpp], prev[i], prev[i - Bpp]));
      return true;
    default:
      return false;
  }
}

template <int Bpp>
bool unfilter(std::uint8_t* raw, std::size_t width, std::size_t height, std::string* why) {
  const std::size_t n = width * Bpp, stride = n + 1;
  thread_local std::vector<std::uint8_t> zeros;
  zeros.assign(n, 0);
  for (std::size_t y = 0; y < height; ++y) {
    std::uint8_t* row = raw + y * stride;
    const std::uint8_t* prev = y == 0 ? zeros.data() : row - stride + 1;
    if (!unfilter_row<Bpp>(row[0], row + 1, prev, n)) {
      if (why) *why = "row " + std::to_string(y) + " has filter type " + std::to_string(row[0]) + " (expected 0-4)";
      return false;
    }
  }
  return true;
}

PngDecodeStatus fail(PngDecodeStatus status, std::string* why, const std::string& text) {
  if (why) *why = text;
  return status;
}

}  // namespace

bool has_png_signature(const std::uint8_t* data, std::size_t size) {
  return size >= 8 && std::memcmp(data, kSignature, 8) == 0;
}

PngDecodeStatus decode_png(const std::uint8_t* data, std::size_t size, cv::Mat& image, std::string* why) {
  using S = PngDecodeStatus;
  if (!has_png_signature(data, size)) return fail(S::kCorrupt, why, "no PNG signature");
  std::uint32_t width = 0, height = 0;
  int channels = 0;
  bool have_header = false, have_end = false;
  // Reused per thread: a sequence's images are all the same size, so after the first one decoding
  // touches no new pages (fresh buffers of this size cost as much in page faults as the inflate).
  thread_local std::vector<std::uint8_t> zdata, raw;
  zdata.clear();
  std::size_t pos = 8;
  while (pos < size && !have_end) {
    if (size - pos < 12) return fail(S::kCorrupt, why, "truncated chunk header at byte " + std::to_string(pos));
    const std::uint32_t length = be32(data + pos);
    const std::uint8_t* type = data + pos + 4;
    const std::string name(reinterpret_cast<const char*>(type), 4);
    if (length > size - pos - 12)
      return fail(S::kCorrupt, why, "chunk " + name + " at byte " + std::to_string(pos) + " is truncated (" +
                                        std::to_string(length) + " bytes declared)");
    const std::uint8_t* body = type + 4;
    const bool critical = (type[0] & 0x20) == 0;
    if (critical) {
      const auto crc = static_cast<std::uint32_t>(libdeflate_crc32(0, type, length + 4));
      if (crc != be32(body + length)) return fail(S::kCorrupt, why, "CRC mismatch in chunk " + name);
    }
    if (name == "IHDR") {
      if (length != 13) return fail(S::kCorrupt, why, "IHDR has " + std::to_string(length) + " bytes (expected 13)");
      width = be32(body);
      height = be32(body + 4);
      const int depth = body[8], color = body[9], interlace = body[12];
      if (width == 0 || height == 0 || width > (1u << 15) || height > (1u << 15))
        return fail(S::kCorrupt, why, "image size " + std::to_string(width) + "x" + std::to_string(height));
      if (body[10] != 0 || body[11] != 0) return fail(S::kCorrupt, why, "unknown compression or filter method");
      if (depth != 8) return fail(S::kUnsupported, why, std::to_string(depth) + "-bit samples");
      if (interlace != 0) return fail(S::kUnsupported, why, "interlaced");
      if (color == 0) channels = 1;
      else if (color == 2) channels = 3;
      else if (color == 6) channels = 4;
      else return fail(S::kUnsupported, why, "colour type " + std::to_string(color));
      have_header = true;
    } else if (!have_header) {
      return fail(S::kCorrupt, why, "first chunk is " + name + ", not IHDR");
    } else if (name == "IDAT") {
      zdata.insert(zdata.end(), body, body + length);
    } else if (name == "IEND") {
      have_end = true;
    } else if (name == "tRNS") {
      return fail(S::kUnsupported, why, "transparency chunk");
    } else if (critical) {
      return fail(S::kUnsupported, why, "chunk " + name);
    }
    pos += 12 + static_cast<std::size_t>(length);
  }
  if (!have_header) return fail(S::kCorrupt, why, "no IHDR chunk");
  if (!have_end) return fail(S::kCorrupt, why, "truncated: no IEND chunk");
  if (zdata.empty()) return fail(S::kCorrupt, why, "no IDAT chunk");
  const std::size_t stride = static_cast<std::size_t>(width) * channels + 1;
  const std::size_t expected = stride * height;
  raw.resize(expected);
  std::size_t got = 0;
  const libdeflate_result rc =
      libdeflate_zlib_decompress(decompressor(), zdata.data(), zdata.size(), raw.data(), expected, &got);
  if (rc != LIBDEFLATE_SUCCESS || got != expected)
    return fail(S::kCorrupt, why,
                rc == LIBDEFLATE_SUCCESS ? "image data inflates to " + std::to_string(got) + " bytes, expected " +
                                               std::to_string(expected)
                                         : "image data does not inflate (damaged zlib stream)");
  const bool ok = channels == 1   ? unfilter<1>(raw.data(), width, height, why)
                  : channels == 3 ? unfilter<3>(raw.data(), width, height, why)
                                  : unfilter<4>(raw.data(), width, height, why);
  if (!ok) return S::kCorrupt;
  const int rows = static_cast<int>(height), cols = static_cast<int>(width);
  image.create(rows, cols, channels == 1 ? CV_8UC1 : CV_8UC3);
  for (int y = 0; y < rows; ++y) {
    const std::uint8_t* src = raw.data() + static_cast<std::size_t>(y) * stride + 1;
    std::uint8_t* dst = image.ptr<std::uint8_t>(y);
    if (channels == 1) {
      std::memcpy(dst, src, width);
    } else {
      for (int x = 0; x < cols; ++x, src += channels, dst += 3) {  // RGB(A) -> BGR
        dst[0] = src[2];
        dst[1] = src[1];
        dst[2] = src[0];
      }
    }
  }
  return S::kOk;
}

}  // namespace galibr::drivers
