#include "drivers/io/png_decoder.hpp"

#include "drivers/io/png_format.hpp"

#include <libdeflate.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

namespace galibr::drivers {

namespace {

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
        row[i] = static_cast<std::uint8_t>(row[i] + png_format::paeth(row[i - Bpp], prev[i], prev[i - Bpp]));
      return true;
    default:
      return false;
  }
}

// Undoes the filters of `height` rows of `row_bytes` bytes each (plus one filter byte per row) at `raw`.
template <int Bpp>
bool unfilter(std::uint8_t* raw, std::size_t row_bytes, std::size_t height, std::string* why) {
  const std::size_t n = row_bytes, stride = n + 1;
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

// `bpp` is the filter's byte distance: bytes per complete pixel, at least 1 (PNG §9.2).
bool unfilter_any(int bpp, std::uint8_t* raw, std::size_t row_bytes, std::size_t height, std::string* why) {
  switch (bpp) {
    case 1: return unfilter<1>(raw, row_bytes, height, why);
    case 2: return unfilter<2>(raw, row_bytes, height, why);
    case 3: return unfilter<3>(raw, row_bytes, height, why);
    case 4: return unfilter<4>(raw, row_bytes, height, why);
    case 6: return unfilter<6>(raw, row_bytes, height, why);
    default: return unfilter<8>(raw, row_bytes, height, why);
  }
}

// The image's layout from IHDR (PNG §11.2.2) and, for palette images, PLTE.
struct Layout {
  std::uint32_t width = 0, height = 0;
  int depth = 0, colour = 0, channels = 0;  // channels: samples per pixel in the file
  bool interlaced = false;
  std::uint8_t palette[256][3] = {};
  int palette_size = 0;
  std::size_t row_bytes(std::uint32_t w) const { return (static_cast<std::size_t>(w) * channels * depth + 7) / 8; }
  int filter_bpp() const { return std::max(1, channels * depth / 8); }
  bool gray_output() const { return colour == 0 || colour == 4; }
};

// Adam7 passes (PNG §8.2): first column and row, column and row steps. A non-interlaced image is
// the single pass {0, 0, 1, 1}.
struct Pass {
  std::uint32_t x0, y0, dx, dy;
  std::uint32_t width(std::uint32_t w) const { return w > x0 ? (w - x0 + dx - 1) / dx : 0; }
  std::uint32_t height(std::uint32_t h) const { return h > y0 ? (h - y0 + dy - 1) / dy : 0; }
};
constexpr Pass kAdam7[7] = {{0, 0, 8, 8}, {4, 0, 8, 8}, {0, 4, 4, 8}, {2, 0, 4, 4},
                            {0, 2, 2, 4}, {1, 0, 2, 2}, {0, 1, 1, 2}};
constexpr Pass kWhole = {0, 0, 1, 1};

// Sample `i` of an unfiltered row, scaled to 8 bits (16-bit: rounded, as OpenCV's 1/257 scaling;
// 1/2/4-bit gray: stretched to 0-255; palette indices are returned unscaled).
int sample(const std::uint8_t* row, std::size_t i, const Layout& l) {
  switch (l.depth) {
    case 16: {
      const unsigned v = (unsigned{row[2 * i]} << 8) | row[2 * i + 1];
      return static_cast<int>((2 * v + 257) / 514);
    }
    case 8:
      return row[i];
    default: {  // 1, 2 or 4 bits, most significant first
      const std::size_t bit = i * static_cast<std::size_t>(l.depth);
      const int v = (row[bit / 8] >> (8 - l.depth - static_cast<int>(bit % 8))) & ((1 << l.depth) - 1);
      return l.colour == 3 ? v : v * 255 / ((1 << l.depth) - 1);
    }
  }
}

// Writes one unfiltered pass into `image` (gray or BGR; alpha dropped). False for a palette index
// beyond PLTE.
bool place_pass(const std::uint8_t* raw, const Pass& pass, const Layout& l, cv::Mat& image, std::string* why) {
  const std::uint32_t pw = pass.width(l.width), ph = pass.height(l.height);
  const std::size_t stride = l.row_bytes(pw) + 1;
  for (std::uint32_t j = 0; j < ph; ++j) {
    const std::uint8_t* row = raw + j * stride + 1;
    std::uint8_t* dst = image.ptr<std::uint8_t>(static_cast<int>(pass.y0 + j * pass.dy));
    for (std::uint32_t i = 0; i < pw; ++i) {
      const std::size_t x = pass.x0 + i * pass.dx, s = static_cast<std::size_t>(i) * l.channels;
      if (l.gray_output()) {
        dst[x] = static_cast<std::uint8_t>(sample(row, s, l));
      } else if (l.colour == 3) {
        const int index = sample(row, s, l);
        if (index >= l.palette_size) {
          if (why) *why = "palette index " + std::to_string(index) + " beyond the " + std::to_string(l.palette_size) +
                          "-entry PLTE";
          return false;
        }
        for (int c = 0; c < 3; ++c) dst[3 * x + c] = l.palette[index][2 - c];
      } else {  // RGB or RGBA -> BGR
        for (int c = 0; c < 3; ++c) dst[3 * x + c] = static_cast<std::uint8_t>(sample(row, s + 2 - c, l));
      }
    }
  }
  return true;
}

// PNG §11.2.2: the bit depths each colour type allows; the samples per pixel of each.
int channels_of(int colour, int depth) {
  const bool d8_16 = depth == 8 || depth == 16, d1_8 = depth == 1 || depth == 2 || depth == 4 || depth == 8;
  switch (colour) {
    case 0: return d1_8 || depth == 16 ? 1 : 0;
    case 2: return d8_16 ? 3 : 0;
    case 3: return d1_8 ? 1 : 0;
    case 4: return d8_16 ? 2 : 0;
    case 6: return d8_16 ? 4 : 0;
    default: return 0;
  }
}

PngDecodeStatus fail(PngDecodeStatus status, std::string* why, const std::string& text) {
  if (why) *why = text;
  return status;
}

}  // namespace

bool has_png_signature(const std::uint8_t* data, std::size_t size) {
  return size >= 8 && std::memcmp(data, png_format::kSignature, 8) == 0;
}

PngDecodeStatus decode_png(const std::uint8_t* data, std::size_t size, cv::Mat& image, std::string* why) {
  using S = PngDecodeStatus;
  if (!has_png_signature(data, size)) return fail(S::kCorrupt, why, "no PNG signature");
  Layout l;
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
      l.width = be32(body);
      l.height = be32(body + 4);
      l.depth = body[8];
      l.colour = body[9];
      if (l.width == 0 || l.height == 0 || l.width > (1u << 15) || l.height > (1u << 15))
        return fail(S::kCorrupt, why, "image size " + std::to_string(l.width) + "x" + std::to_string(l.height));
      if (body[10] != 0 || body[11] != 0) return fail(S::kCorrupt, why, "unknown compression or filter method");
      if (body[12] > 1) return fail(S::kCorrupt, why, "unknown interlace method " + std::to_string(body[12]));
      l.interlaced = body[12] == 1;
      l.channels = channels_of(l.colour, l.depth);
      if (l.channels == 0)
        return fail(S::kCorrupt, why, "colour type " + std::to_string(l.colour) + " with " + std::to_string(l.depth) +
                                          "-bit samples (not a combination PNG allows)");
      have_header = true;
    } else if (!have_header) {
      return fail(S::kCorrupt, why, "first chunk is " + name + ", not IHDR");
    } else if (name == "PLTE") {
      if (length % 3 != 0 || length == 0 || length > 768)
        return fail(S::kCorrupt, why, "PLTE has " + std::to_string(length) + " bytes (expected 3 to 768, a multiple of 3)");
      l.palette_size = static_cast<int>(length / 3);
      std::memcpy(l.palette, body, length);
    } else if (name == "IDAT") {
      zdata.insert(zdata.end(), body, body + length);
    } else if (name == "IEND") {
      have_end = true;
    } else if (critical) {
      return fail(S::kUnsupported, why, "unknown critical chunk " + name);
    }  // ancillary chunks (tRNS, gAMA, text, …) do not change the 8-bit gray/BGR picture we return
    pos += 12 + static_cast<std::size_t>(length);
  }
  if (!have_header) return fail(S::kCorrupt, why, "no IHDR chunk");
  if (!have_end) return fail(S::kCorrupt, why, "truncated: no IEND chunk");
  if (zdata.empty()) return fail(S::kCorrupt, why, "no IDAT chunk");
  if (l.colour == 3 && l.palette_size == 0) return fail(S::kCorrupt, why, "palette image without a PLTE chunk");
  const Pass* passes = l.interlaced ? kAdam7 : &kWhole;
  const int pass_count = l.interlaced ? 7 : 1;
  std::size_t expected = 0;
  for (int k = 0; k < pass_count; ++k) {
    const std::uint32_t pw = passes[k].width(l.width), ph = passes[k].height(l.height);
    if (pw > 0 && ph > 0) expected += (l.row_bytes(pw) + 1) * ph;
  }
  // Deflate expands at most 1032:1: a header declaring more than that is damaged, and would
  // otherwise make us allocate for it (a 32768x32768 16-bit RGBA header asks for 8 GiB).
  if (expected / 1032 > zdata.size() + 1)
    return fail(S::kCorrupt, why, "IHDR declares " + std::to_string(l.width) + "x" + std::to_string(l.height) +
                                      " pixels, more than " + std::to_string(zdata.size()) + " bytes of image data can hold");
  raw.resize(expected);
  std::size_t got = 0;
  const libdeflate_result rc =
      libdeflate_zlib_decompress(decompressor(), zdata.data(), zdata.size(), raw.data(), expected, &got);
  if (rc != LIBDEFLATE_SUCCESS || got != expected)
    return fail(S::kCorrupt, why,
                rc == LIBDEFLATE_SUCCESS ? "image data inflates to " + std::to_string(got) + " bytes, expected " +
                                               std::to_string(expected)
                                         : "image data does not inflate (damaged zlib stream)");
  const int rows = static_cast<int>(l.height), cols = static_cast<int>(l.width);
  image.create(rows, cols, l.gray_output() ? CV_8UC1 : CV_8UC3);
  if (!l.interlaced && l.depth == 8 && l.colour != 3 && l.colour != 4) {
    // The recorded sequences' case (8-bit gray, RGB, RGBA): specialised loops.
    const int channels = l.channels;
    const std::size_t stride = l.row_bytes(l.width) + 1;
    const bool ok = channels == 1   ? unfilter<1>(raw.data(), stride - 1, l.height, why)
                    : channels == 3 ? unfilter<3>(raw.data(), stride - 1, l.height, why)
                                    : unfilter<4>(raw.data(), stride - 1, l.height, why);
    if (!ok) return S::kCorrupt;
    for (int y = 0; y < rows; ++y) {
      const std::uint8_t* src = raw.data() + static_cast<std::size_t>(y) * stride + 1;
      std::uint8_t* dst = image.ptr<std::uint8_t>(y);
      if (channels == 1) {
        std::memcpy(dst, src, l.width);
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
  std::uint8_t* pass_data = raw.data();
  for (int k = 0; k < pass_count; ++k) {
    const std::uint32_t pw = passes[k].width(l.width), ph = passes[k].height(l.height);
    if (pw == 0 || ph == 0) continue;
    if (!unfilter_any(l.filter_bpp(), pass_data, l.row_bytes(pw), ph, why)) return S::kCorrupt;
    if (!place_pass(pass_data, passes[k], l, image, why)) return S::kCorrupt;
    pass_data += (l.row_bytes(pw) + 1) * ph;
  }
  return S::kOk;
}

}  // namespace galibr::drivers
