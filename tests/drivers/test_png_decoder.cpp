// The PNG decoder (drivers/io/png_decoder.hpp) must give exactly the pixels OpenCV gives, for every
// row filter, colour type, bit depth and interlacing, and must refuse damaged files with the reason
// instead of returning a picture.
#include "drivers/io/image_file.hpp"
#include "drivers/io/input_error.hpp"
#include "drivers/io/png_decoder.hpp"
#include "drivers/kitti/kitti_sequence.hpp"
#include "tests/test_support.hpp"

#include <gtest/gtest.h>
#include <libdeflate.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>
#include <vector>

using galibr::drivers::decode_png;
using galibr::drivers::PngDecodeStatus;

namespace {

void put32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<std::uint8_t>(v >> s));
}

void put_chunk(std::vector<std::uint8_t>& out, const char* type, const std::vector<std::uint8_t>& body) {
  put32(out, static_cast<std::uint32_t>(body.size()));
  std::vector<std::uint8_t> typed(type, type + 4);
  typed.insert(typed.end(), body.begin(), body.end());
  out.insert(out.end(), typed.begin(), typed.end());
  put32(out, static_cast<std::uint32_t>(libdeflate_crc32(0, typed.data(), typed.size())));
}

int paeth(int a, int b, int c) {
  const int p = a + b - c;
  const int pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return a;
  return pb <= pc ? b : c;
}

// A PNG written by hand from `pixels` (rows of width*channels bytes, RGB(A) order), row y filtered
// with filters[y % filters.size()] (forward filters of the PNG specification §9.2).
std::vector<std::uint8_t> make_png(int width, int height, int channels, const std::vector<std::uint8_t>& pixels,
                                   const std::vector<int>& filters, int depth = 8, int color = -1) {
  const int n = width * channels;
  std::vector<std::uint8_t> raw;
  for (int y = 0; y < height; ++y) {
    const int f = filters[static_cast<std::size_t>(y) % filters.size()];
    raw.push_back(static_cast<std::uint8_t>(f));
    for (int i = 0; i < n; ++i) {
      const int x = pixels[static_cast<std::size_t>(y * n + i)];
      const int a = i >= channels ? pixels[static_cast<std::size_t>(y * n + i - channels)] : 0;
      const int b = y > 0 ? pixels[static_cast<std::size_t>((y - 1) * n + i)] : 0;
      const int c = (y > 0 && i >= channels) ? pixels[static_cast<std::size_t>((y - 1) * n + i - channels)] : 0;
      int pred = 0;
      if (f == 1) pred = a;
      else if (f == 2) pred = b;
      else if (f == 3) pred = (a + b) / 2;
      else if (f == 4) pred = paeth(a, b, c);
      raw.push_back(static_cast<std::uint8_t>(x - pred));
    }
  }
  libdeflate_compressor* z = libdeflate_alloc_compressor(6);
  std::vector<std::uint8_t> zdata(libdeflate_zlib_compress_bound(z, raw.size()));
  zdata.resize(libdeflate_zlib_compress(z, raw.data(), raw.size(), zdata.data(), zdata.size()));
  libdeflate_free_compressor(z);
  std::vector<std::uint8_t> png = {137, 80, 78, 71, 13, 10, 26, 10};
  std::vector<std::uint8_t> ihdr;
  put32(ihdr, static_cast<std::uint32_t>(width));
  put32(ihdr, static_cast<std::uint32_t>(height));
  ihdr.push_back(static_cast<std::uint8_t>(depth));
  ihdr.push_back(static_cast<std::uint8_t>(color >= 0 ? color : channels == 1 ? 0 : channels == 3 ? 2 : 6));
  ihdr.insert(ihdr.end(), {0, 0, 0});
  put_chunk(png, "IHDR", ihdr);
  // Two IDAT chunks: the decoder must join them.
  const std::size_t half = zdata.size() / 2;
  put_chunk(png, "IDAT", std::vector<std::uint8_t>(zdata.begin(), zdata.begin() + static_cast<long>(half)));
  put_chunk(png, "IDAT", std::vector<std::uint8_t>(zdata.begin() + static_cast<long>(half), zdata.end()));
  put_chunk(png, "IEND", {});
  return png;
}

std::vector<std::uint8_t> random_pixels(int width, int height, int channels, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<std::uint8_t> px(static_cast<std::size_t>(width * height * channels));
  for (auto& v : px) v = static_cast<std::uint8_t>(rng() & 0xff);
  return px;
}

cv::Mat opencv_decode(const std::vector<std::uint8_t>& png) {
  cv::Mat m = cv::imdecode(png, cv::IMREAD_UNCHANGED);
  if (m.channels() == 4) cv::cvtColor(m, m, cv::COLOR_BGRA2BGR);
  return m;
}

bool same_pixels(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

// A PNG of any colour type, bit depth and interlacing written by hand: `samples` holds
// width*height*channels sample values (row-major, file channel order); they are packed at `depth`
// bits, split into the Adam7 passes when `interlaced`, and each pass row filtered with
// filters[row % filters.size()] at the byte distance PNG prescribes (§9.2).
std::vector<std::uint8_t> make_any_png(int width, int height, int depth, int color, int channels,
                                       const std::vector<int>& samples, bool interlaced,
                                       const std::vector<std::uint8_t>& palette, const std::vector<int>& filters) {
  struct P { int x0, y0, dx, dy; };
  const std::vector<P> passes = interlaced ? std::vector<P>{{0, 0, 8, 8}, {4, 0, 8, 8}, {0, 4, 4, 8}, {2, 0, 4, 4},
                                                             {0, 2, 2, 4}, {1, 0, 2, 2}, {0, 1, 1, 2}}
                                           : std::vector<P>{{0, 0, 1, 1}};
  const int bpp = std::max(1, channels * depth / 8);
  std::vector<std::uint8_t> raw;
  int row_index = 0;
  for (const P& p : passes) {
    const int pw = width > p.x0 ? (width - p.x0 + p.dx - 1) / p.dx : 0;
    const int ph = height > p.y0 ? (height - p.y0 + p.dy - 1) / p.dy : 0;
    if (pw == 0 || ph == 0) continue;
    const std::size_t n = (static_cast<std::size_t>(pw) * channels * depth + 7) / 8;
    std::vector<std::uint8_t> prev(n, 0), cur(n);
    for (int j = 0; j < ph; ++j, ++row_index) {
      std::fill(cur.begin(), cur.end(), 0);
      for (int i = 0; i < pw; ++i)
        for (int c = 0; c < channels; ++c) {
          const int x = p.x0 + i * p.dx, y = p.y0 + j * p.dy;
          const int v = samples[static_cast<std::size_t>((y * width + x) * channels + c)];
          const std::size_t k = static_cast<std::size_t>(i) * channels + c;
          if (depth == 16) {
            cur[2 * k] = static_cast<std::uint8_t>(v >> 8);
            cur[2 * k + 1] = static_cast<std::uint8_t>(v & 0xff);
          } else if (depth == 8) {
            cur[k] = static_cast<std::uint8_t>(v);
          } else {
            const std::size_t bit = k * depth;
            cur[bit / 8] |= static_cast<std::uint8_t>(v << (8 - depth - static_cast<int>(bit % 8)));
          }
        }
      const int f = filters[static_cast<std::size_t>(row_index) % filters.size()];
      raw.push_back(static_cast<std::uint8_t>(f));
      for (std::size_t i = 0; i < n; ++i) {
        const int a = i >= static_cast<std::size_t>(bpp) ? cur[i - bpp] : 0, b = prev[i];
        const int c = i >= static_cast<std::size_t>(bpp) ? prev[i - bpp] : 0;
        const int pred = f == 1 ? a : f == 2 ? b : f == 3 ? (a + b) / 2 : f == 4 ? paeth(a, b, c) : 0;
        raw.push_back(static_cast<std::uint8_t>(cur[i] - pred));
      }
      prev = cur;
    }
  }
  libdeflate_compressor* z = libdeflate_alloc_compressor(6);
  std::vector<std::uint8_t> zdata(libdeflate_zlib_compress_bound(z, raw.size()));
  zdata.resize(libdeflate_zlib_compress(z, raw.data(), raw.size(), zdata.data(), zdata.size()));
  libdeflate_free_compressor(z);
  std::vector<std::uint8_t> png = {137, 80, 78, 71, 13, 10, 26, 10}, ihdr;
  put32(ihdr, static_cast<std::uint32_t>(width));
  put32(ihdr, static_cast<std::uint32_t>(height));
  ihdr.insert(ihdr.end(), {static_cast<std::uint8_t>(depth), static_cast<std::uint8_t>(color), 0, 0,
                           static_cast<std::uint8_t>(interlaced ? 1 : 0)});
  put_chunk(png, "IHDR", ihdr);
  if (!palette.empty()) put_chunk(png, "PLTE", palette);
  put_chunk(png, "IDAT", zdata);
  put_chunk(png, "IEND", {});
  return png;
}

std::vector<int> random_samples(std::size_t count, int max_value, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<int> v(count);
  for (auto& x : v) x = static_cast<int>(rng() % static_cast<unsigned>(max_value + 1));
  return v;
}

}  // namespace

TEST(PngDecoder, EveryRowFilterAndChannelCountGivesOpenCvsPixels) {
  for (int channels : {1, 3, 4}) {
    for (int filter = 0; filter <= 4; ++filter) {
      const int w = 37, h = 11;
      const auto png = make_png(w, h, channels, random_pixels(w, h, channels, 7 + filter), {filter});
      cv::Mat ours;
      std::string why;
      ASSERT_EQ(decode_png(png.data(), png.size(), ours, &why), PngDecodeStatus::kOk)
          << channels << " channels, filter " << filter << ": " << why;
      EXPECT_EQ(ours.channels(), channels == 1 ? 1 : 3);
      EXPECT_TRUE(same_pixels(ours, opencv_decode(png))) << channels << " channels, filter " << filter;
    }
  }
  // All filters mixed row by row, one-pixel-wide and one-row images.
  for (auto [w, h] : {std::pair{1, 9}, std::pair{23, 1}, std::pair{64, 40}}) {
    const auto png = make_png(w, h, 3, random_pixels(w, h, 3, 99), {4, 0, 3, 1, 2});
    cv::Mat ours;
    ASSERT_EQ(decode_png(png.data(), png.size(), ours, nullptr), PngDecodeStatus::kOk);
    EXPECT_TRUE(same_pixels(ours, opencv_decode(png))) << w << "x" << h;
  }
}

TEST(PngDecoder, OpenCvWrittenImagesAtEveryCompressionLevel) {
  cv::Mat bgr(48, 61, CV_8UC3), gray;
  cv::randu(bgr, 0, 255);
  cv::GaussianBlur(bgr, bgr, cv::Size(5, 5), 1.5);  // smooth content: the encoder picks varied filters
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  for (const cv::Mat& img : {bgr, gray})
    for (int level : {0, 1, 6, 9}) {
      std::vector<std::uint8_t> png;
      ASSERT_TRUE(cv::imencode(".png", img, png, {cv::IMWRITE_PNG_COMPRESSION, level}));
      cv::Mat ours;
      std::string why;
      ASSERT_EQ(decode_png(png.data(), png.size(), ours, &why), PngDecodeStatus::kOk) << why;
      EXPECT_TRUE(same_pixels(ours, img)) << img.channels() << " channels, level " << level;
    }
}

TEST(PngDecoder, DamagedFilesAreRefusedWithTheReason) {
  const int w = 16, h = 8;
  const auto good = make_png(w, h, 3, random_pixels(w, h, 3, 5), {1});
  cv::Mat out;
  std::string why;
  auto flipped = good;
  flipped[good.size() - 20] ^= 0x40;  // inside the last IDAT
  EXPECT_EQ(decode_png(flipped.data(), flipped.size(), out, &why), PngDecodeStatus::kCorrupt);
  EXPECT_NE(why.find("CRC"), std::string::npos) << why;
  const std::vector<std::uint8_t> cut(good.begin(), good.begin() + static_cast<long>(good.size() / 2));
  EXPECT_EQ(decode_png(cut.data(), cut.size(), out, &why), PngDecodeStatus::kCorrupt);
  EXPECT_NE(why.find("truncated"), std::string::npos) << why;
  const auto bad_filter = make_png(w, h, 3, random_pixels(w, h, 3, 5), {1, 5});
  EXPECT_EQ(decode_png(bad_filter.data(), bad_filter.size(), out, &why), PngDecodeStatus::kCorrupt);
  EXPECT_NE(why.find("filter type 5"), std::string::npos) << why;
  const std::vector<std::uint8_t> not_png = {'G', 'I', 'F', '8', '9', 'a', 0, 0, 0, 0};
  EXPECT_EQ(decode_png(not_png.data(), not_png.size(), out, &why), PngDecodeStatus::kCorrupt);
  // read_image_file names the file and says what is wrong.
  const auto dir = galibr::test::temp_dir("png_damaged");
  const auto path = dir / "frame.png";
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(flipped.data()),
                                              static_cast<std::streamsize>(flipped.size()));
  try {
    galibr::drivers::read_image_file(path);
    ADD_FAILURE() << "a damaged PNG was read";
  } catch (const galibr::drivers::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame.png"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("CRC"), std::string::npos) << e.what();
  }
}

// Every other kind PNG allows decodes too (OpenCV, through libpng, is the independent reference):
// 16-bit samples rounded to 8 bits, alpha dropped.
TEST(PngDecoder, SixteenBitImagesAreRoundedToEightBits) {
  for (int type : {CV_16UC1, CV_16UC3, CV_16UC4}) {
    cv::Mat deep(10, 12, type);
    cv::randu(deep, 0, 65535);
    std::vector<std::uint8_t> png;
    ASSERT_TRUE(cv::imencode(".png", deep, png));
    cv::Mat out;
    std::string why;
    ASSERT_EQ(decode_png(png.data(), png.size(), out, &why), PngDecodeStatus::kOk) << why;
    cv::Mat expected;
    deep.convertTo(expected, CV_8U, 1.0 / 257.0);
    if (expected.channels() == 4) cv::cvtColor(expected, expected, cv::COLOR_BGRA2BGR);
    EXPECT_TRUE(same_pixels(out, expected)) << "type " << type;
  }
  // ... and read_image_file reads them the same way.
  cv::Mat deep(10, 12, CV_16UC1);
  cv::randu(deep, 0, 65535);
  std::vector<std::uint8_t> png;
  ASSERT_TRUE(cv::imencode(".png", deep, png));
  const auto path = galibr::test::temp_dir("png_16bit") / "deep.png";
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(png.data()),
                                              static_cast<std::streamsize>(png.size()));
  const cv::Mat read = galibr::drivers::read_image_file(path);
  cv::Mat expected;
  deep.convertTo(expected, CV_8U, 1.0 / 257.0);
  EXPECT_TRUE(same_pixels(read, expected));
}

TEST(PngDecoder, PaletteGrayAlphaAndLowBitDepthsMatchOpenCv) {
  const int w = 29, h = 13;
  const std::size_t n = static_cast<std::size_t>(w * h);
  std::vector<std::uint8_t> palette;
  for (int i = 0; i < 256; ++i) palette.insert(palette.end(), {static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(255 - i),
                                                               static_cast<std::uint8_t>((i * 7) & 0xff)});
  struct Kind { int depth, color, channels; bool gray; };
  for (const Kind k : {Kind{8, 3, 1, false}, Kind{2, 3, 1, false}, Kind{4, 3, 1, false}, Kind{8, 4, 2, true},
                       Kind{16, 4, 2, true}, Kind{1, 0, 1, true}, Kind{2, 0, 1, true}, Kind{4, 0, 1, true}}) {
    const int max_value = (1 << k.depth) - 1;
    const auto png = make_any_png(w, h, k.depth, k.color, k.channels, random_samples(n * k.channels, max_value, 11 + k.depth),
                                  false, k.color == 3 ? palette : std::vector<std::uint8_t>{}, {0, 1, 2, 3, 4});
    cv::Mat ours;
    std::string why;
    ASSERT_EQ(decode_png(png.data(), png.size(), ours, &why), PngDecodeStatus::kOk)
        << "colour " << k.color << " depth " << k.depth << ": " << why;
    cv::Mat theirs = cv::imdecode(png, k.gray ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
    if (k.depth == 16) {  // OpenCV keeps 16 bits with IMREAD_ANYDEPTH: scale as read_image_file does
      theirs = cv::imdecode(png, cv::IMREAD_GRAYSCALE | cv::IMREAD_ANYDEPTH);
      theirs.convertTo(theirs, CV_8U, 1.0 / 257.0);
    }
    EXPECT_TRUE(same_pixels(ours, theirs)) << "colour " << k.color << " depth " << k.depth;
  }
}

TEST(PngDecoder, InterlacedImagesMatchOpenCv) {
  struct Kind { int w, h, depth, color, channels; bool gray; };
  // Sizes below 8 leave some Adam7 passes empty; odd sizes give partial pass columns and rows.
  for (const Kind k : {Kind{37, 23, 8, 2, 3, false}, Kind{5, 3, 8, 2, 3, false}, Kind{1, 1, 8, 0, 1, true},
                       Kind{19, 9, 16, 0, 1, true}, Kind{33, 17, 1, 0, 1, true}, Kind{16, 16, 8, 6, 4, false}}) {
    const auto samples = random_samples(static_cast<std::size_t>(k.w * k.h * k.channels), (1 << k.depth) - 1, 3 + k.w);
    const auto png = make_any_png(k.w, k.h, k.depth, k.color, k.channels, samples, true, {}, {4, 0, 3, 1, 2});
    cv::Mat ours;
    std::string why;
    ASSERT_EQ(decode_png(png.data(), png.size(), ours, &why), PngDecodeStatus::kOk) << k.w << "x" << k.h << ": " << why;
    cv::Mat theirs = cv::imdecode(png, k.gray ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
    if (k.depth == 16) {  // IMREAD_GRAYSCALE keeps 16 bits for a 16-bit file: scale as read_image_file does
      theirs = cv::imdecode(png, cv::IMREAD_UNCHANGED);
      theirs.convertTo(theirs, CV_8U, 1.0 / 257.0);
    }
    EXPECT_TRUE(same_pixels(ours, theirs)) << k.w << "x" << k.h << " colour " << k.color << " depth " << k.depth;
  }
}

TEST(PngDecoder, InvalidKindsAndPalettesAreRefusedWithTheReason) {
  cv::Mat out;
  std::string why;
  const auto bad_depth = make_any_png(4, 4, 4, 2, 3, std::vector<int>(48, 1), false, {}, {0});  // RGB at 4 bits
  EXPECT_EQ(decode_png(bad_depth.data(), bad_depth.size(), out, &why), PngDecodeStatus::kCorrupt);
  EXPECT_NE(why.find("colour type 2 with 4-bit"), std::string::npos) << why;
  const auto no_plte = make_any_png(4, 4, 8, 3, 1, std::vector<int>(16, 1), false, {}, {0});
  EXPECT_EQ(decode_png(no_plte.data(), no_plte.size(), out, &why), PngDecodeStatus::kCorrupt);
  EXPECT_NE(why.find("PLTE"), std::string::npos) << why;
  const auto beyond = make_any_png(4, 4, 8, 3, 1, std::vector<int>(16, 5), false, {1, 2, 3, 4, 5, 6}, {0});
  EXPECT_EQ(decode_png(beyond.data(), beyond.size(), out, &why), PngDecodeStatus::kCorrupt);
  EXPECT_NE(why.find("palette index 5"), std::string::npos) << why;
}

TEST(PngDecoder, KittiImagesMatchOpenCv) {
  GALIBR_REQUIRE_SHARED("kitti_raw_2011_09_26/2011_09_26/sfnd_sync/image_02/data");
  const auto files = galibr::drivers::list_files(
      galibr::test::shared_data() / "kitti_raw_2011_09_26/2011_09_26/sfnd_sync/image_02/data", {".png"});
  ASSERT_GE(files.size(), 5u);
  for (std::size_t i = 0; i < files.size(); i += files.size() / 5) {
    const cv::Mat ours = galibr::drivers::read_image_file(files[i]);
    const cv::Mat theirs = cv::imread(files[i].string(), cv::IMREAD_UNCHANGED);
    EXPECT_TRUE(same_pixels(ours, theirs)) << files[i];
  }
}
