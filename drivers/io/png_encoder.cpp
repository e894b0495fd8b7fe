#include "drivers/io/png_encoder.hpp"

#include "drivers/io/input_error.hpp"
#include "drivers/io/text_file.hpp"

#include "drivers/io/png_format.hpp"

#include <libdeflate.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>

namespace galibr::drivers {

namespace {

void put32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<std::uint8_t>(v >> s));
}

void put_chunk(std::vector<std::uint8_t>& out, const char* type, const std::uint8_t* body, std::size_t length) {
  put32(out, static_cast<std::uint32_t>(length));
  const std::size_t start = out.size();
  out.insert(out.end(), type, type + 4);
  if (length > 0) out.insert(out.end(), body, body + length);
  put32(out, static_cast<std::uint32_t>(libdeflate_crc32(0, out.data() + start, length + 4)));
}

// Filters `row` (n bytes, `bpp` bytes per pixel; `prev` the previous raw row or zeros) with `type`.
void filter_row(int type, const std::uint8_t* row, const std::uint8_t* prev, std::size_t n, int bpp, std::uint8_t* out) {
  for (std::size_t i = 0; i < n; ++i) {
    const int a = i >= static_cast<std::size_t>(bpp) ? row[i - bpp] : 0;
    const int b = prev[i];
    const int c = i >= static_cast<std::size_t>(bpp) ? prev[i - bpp] : 0;
    int predictor = 0;
    switch (type) {
      case 1: predictor = a; break;
      case 2: predictor = b; break;
      case 3: predictor = (a + b) >> 1; break;
      case 4: predictor = png_format::paeth(a, b, c); break;
      default: break;
    }
    out[i] = static_cast<std::uint8_t>(row[i] - predictor);
  }
}

// Sum of the filtered bytes read as signed values: the smaller, the better it usually deflates.
long cost(const std::uint8_t* filtered, std::size_t n) {
  long sum = 0;
  for (std::size_t i = 0; i < n; ++i) sum += std::abs(static_cast<int>(static_cast<std::int8_t>(filtered[i])));
  return sum;
}

struct CompressorDeleter {
  void operator()(libdeflate_compressor* c) const { libdeflate_free_compressor(c); }
};

}  // namespace

bool encode_png(const cv::Mat& image, std::vector<std::uint8_t>& png, int level, std::string* why) {
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3 && image.channels() != 4)) {
    if (why) *why = "PNG writer takes 8-bit gray, BGR or BGRA images (got type " + std::to_string(image.type()) +
                    (image.empty() ? ", empty)" : ")");
    return false;
  }
  const int channels = image.channels();
  const std::size_t width = static_cast<std::size_t>(image.cols), n = width * channels;
  // Raw rows in PNG order (RGB / RGBA), then one filter byte + the best filtered row each.
  std::vector<std::uint8_t> raw(n * image.rows), filtered((n + 1) * image.rows), trial(n), zeros(n, 0);
  for (int y = 0; y < image.rows; ++y) {
    const std::uint8_t* src = image.ptr<std::uint8_t>(y);
    std::uint8_t* dst = raw.data() + static_cast<std::size_t>(y) * n;
    if (channels == 1) {
      std::memcpy(dst, src, n);
    } else {
      for (std::size_t x = 0; x < width; ++x, src += channels, dst += channels) {
        dst[0] = src[2];
        dst[1] = src[1];
        dst[2] = src[0];
        if (channels == 4) dst[3] = src[3];
      }
    }
  }
  for (int y = 0; y < image.rows; ++y) {
    const std::uint8_t* row = raw.data() + static_cast<std::size_t>(y) * n;
    const std::uint8_t* prev = y == 0 ? zeros.data() : row - n;
    std::uint8_t* out = filtered.data() + static_cast<std::size_t>(y) * (n + 1);
    long best = -1;
    for (int type = 0; type <= 4; ++type) {
      filter_row(type, row, prev, n, channels, trial.data());
      const long c = cost(trial.data(), n);
      if (best < 0 || c < best) {
        best = c;
        out[0] = static_cast<std::uint8_t>(type);
        std::memcpy(out + 1, trial.data(), n);
      }
    }
  }
  std::unique_ptr<libdeflate_compressor, CompressorDeleter> compressor(
      libdeflate_alloc_compressor(std::min(12, std::max(1, level))));
  if (!compressor) {
    if (why) *why = "cannot allocate a deflate compressor";
    return false;
  }
  std::vector<std::uint8_t> zdata(libdeflate_zlib_compress_bound(compressor.get(), filtered.size()));
  const std::size_t zsize =
      libdeflate_zlib_compress(compressor.get(), filtered.data(), filtered.size(), zdata.data(), zdata.size());
  if (zsize == 0) {
    if (why) *why = "deflate failed";
    return false;
  }
  png.clear();
  png.reserve(zsize + 64);
  png.insert(png.end(), png_format::kSignature, png_format::kSignature + 8);
  std::uint8_t ihdr[13];
  const auto w = static_cast<std::uint32_t>(image.cols), h = static_cast<std::uint32_t>(image.rows);
  for (int i = 0; i < 4; ++i) {
    ihdr[i] = static_cast<std::uint8_t>(w >> (24 - 8 * i));
    ihdr[4 + i] = static_cast<std::uint8_t>(h >> (24 - 8 * i));
  }
  ihdr[8] = 8;                                                    // bit depth
  ihdr[9] = channels == 1 ? 0 : channels == 3 ? 2 : 6;            // colour type
  ihdr[10] = ihdr[11] = ihdr[12] = 0;                             // deflate, adaptive filters, no interlace
  put_chunk(png, "IHDR", ihdr, sizeof ihdr);
  put_chunk(png, "IDAT", zdata.data(), zsize);
  put_chunk(png, "IEND", nullptr, 0);
  return true;
}

void write_png_file(const std::filesystem::path& path, const cv::Mat& image, int level) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".png") throw InputError(path.string(), "images are written as PNG: give the file a .png name");
  std::vector<std::uint8_t> png;
  std::string why;
  if (!encode_png(image, png, level, &why)) throw InputError(path.string(), "cannot write PNG: " + why);
  write_file_atomic(path, std::string(png.begin(), png.end()));
}

}  // namespace galibr::drivers
