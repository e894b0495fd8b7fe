// Our JPEG decoder (libjpeg's API) and PNG encoder, which replace OpenCV's imgcodecs in the product,
// checked against OpenCV's own codecs as the independent reference.
#include "drivers/io/image_file.hpp"
#include "drivers/io/input_error.hpp"
#include "drivers/io/jpeg_decoder.hpp"
#include "drivers/io/png_decoder.hpp"
#include "drivers/io/png_encoder.hpp"
#include "drivers/v4l2/v4l2_convert.hpp"
#include "tests/test_support.hpp"

#include <gtest/gtest.h>
#include <libdeflate.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <vector>

namespace dr = galibr::drivers;

namespace {

cv::Mat test_picture(int type) {
  cv::Mat img(47, 63, type);
  cv::randu(img, 0, 255);
  cv::GaussianBlur(img, img, cv::Size(5, 5), 1.2);  // smooth regions and noise: every filter gets used
  cv::rectangle(img, {5, 5}, {30, 20}, cv::Scalar::all(255), cv::FILLED);
  return img;
}

bool same_pixels(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

void write_bytes(const std::filesystem::path& p, const std::vector<std::uint8_t>& bytes) {
  std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

// Removes every DHT (define Huffman table) segment, as UVC cameras send MJPEG.
std::vector<std::uint8_t> strip_huffman_tables(const std::vector<std::uint8_t>& jpeg) {
  std::vector<std::uint8_t> out(jpeg.begin(), jpeg.begin() + 2);
  std::size_t pos = 2;
  while (pos + 4 <= jpeg.size() && jpeg[pos] == 0xFF) {
    const int marker = jpeg[pos + 1];
    const std::size_t length = (std::size_t{jpeg[pos + 2]} << 8) | jpeg[pos + 3];
    if (marker == 0xDA) break;  // start of scan: the rest is entropy-coded data
    if (marker != 0xC4) out.insert(out.end(), jpeg.begin() + static_cast<long>(pos), jpeg.begin() + static_cast<long>(pos + 2 + length));
    pos += 2 + length;
  }
  out.insert(out.end(), jpeg.begin() + static_cast<long>(pos), jpeg.end());
  return out;
}

// Recomputes every chunk's CRC-32 in place (chunk lengths as they now read; stops at the first
// length running past the end).
void fix_crcs(std::vector<std::uint8_t>& png) {
  std::size_t pos = 8;
  while (pos + 12 <= png.size()) {
    const std::size_t length = (std::size_t{png[pos]} << 24) | (std::size_t{png[pos + 1]} << 16) |
                               (std::size_t{png[pos + 2]} << 8) | png[pos + 3];
    if (length > png.size() - pos - 12) return;
    const auto crc = static_cast<std::uint32_t>(libdeflate_crc32(0, png.data() + pos + 4, length + 4));
    for (int i = 0; i < 4; ++i) png[pos + 8 + length + i] = static_cast<std::uint8_t>(crc >> (24 - 8 * i));
    pos += 12 + length;
  }
}

}  // namespace

TEST(PngEncoder, OpenCvReadsBackTheSamePixels) {
  for (int type : {CV_8UC1, CV_8UC3, CV_8UC4}) {
    const cv::Mat img = test_picture(type);
    for (int level : {1, 6, 12}) {
      std::vector<std::uint8_t> png;
      std::string why;
      ASSERT_TRUE(dr::encode_png(img, png, level, &why)) << why;
      EXPECT_TRUE(same_pixels(cv::imdecode(png, cv::IMREAD_UNCHANGED), img)) << "type " << type << " level " << level;
      // Our decoder agrees (alpha dropped).
      cv::Mat ours, expected = img;
      ASSERT_EQ(dr::decode_png(png.data(), png.size(), ours, &why), dr::PngDecodeStatus::kOk) << why;
      if (type == CV_8UC4) cv::cvtColor(img, expected, cv::COLOR_BGRA2BGR);
      EXPECT_TRUE(same_pixels(ours, expected));
    }
  }
  // A view into a larger image (rows not contiguous) is written as the view.
  const cv::Mat big = test_picture(CV_8UC3);
  const cv::Mat roi = big(cv::Rect(3, 4, 20, 9));
  std::vector<std::uint8_t> png;
  ASSERT_TRUE(dr::encode_png(roi, png, 6, nullptr));
  EXPECT_TRUE(same_pixels(cv::imdecode(png, cv::IMREAD_UNCHANGED), roi));
}

TEST(PngEncoder, AdaptiveFiltersCompressSmoothImagesBetterThanNone) {
  // A smooth gradient deflates far better after the Sub/Up/Paeth filters than unfiltered: the
  // encoder's per-row choice must beat the same deflate level on the rows with filter 0.
  cv::Mat ramp(120, 160, CV_8UC3);
  for (int y = 0; y < ramp.rows; ++y)
    for (int x = 0; x < ramp.cols; ++x)
      ramp.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uchar>(x + y), static_cast<uchar>(2 * x), static_cast<uchar>(y));
  std::vector<std::uint8_t> ours;
  ASSERT_TRUE(dr::encode_png(ramp, ours, 6, nullptr));
  std::vector<std::uint8_t> rows;
  for (int y = 0; y < ramp.rows; ++y) {
    rows.push_back(0);
    rows.insert(rows.end(), ramp.ptr<std::uint8_t>(y), ramp.ptr<std::uint8_t>(y) + ramp.cols * 3);
  }
  libdeflate_compressor* z = libdeflate_alloc_compressor(6);
  std::vector<std::uint8_t> zdata(libdeflate_zlib_compress_bound(z, rows.size()));
  const std::size_t unfiltered = libdeflate_zlib_compress(z, rows.data(), rows.size(), zdata.data(), zdata.size());
  libdeflate_free_compressor(z);
  EXPECT_LT(ours.size() * 3, unfiltered) << ours.size() << " vs " << unfiltered;
}

TEST(PngEncoder, BadImagesAndNamesAreRefused) {
  std::vector<std::uint8_t> png;
  std::string why;
  EXPECT_FALSE(dr::encode_png(cv::Mat(4, 4, CV_16UC1, cv::Scalar(3)), png, 6, &why));
  EXPECT_NE(why.find("8-bit"), std::string::npos) << why;
  EXPECT_FALSE(dr::encode_png(cv::Mat(), png, 6, &why));
  const auto dir = galibr::test::temp_dir("png_writer");
  EXPECT_THROW(dr::write_png_file(dir / "overlay.jpg", test_picture(CV_8UC3)), dr::InputError);
  EXPECT_THROW(dr::write_png_file(dir / "no_such_folder" / "x.png", test_picture(CV_8UC3)), std::exception);
  const cv::Mat gray = test_picture(CV_8UC1);
  dr::write_png_file(dir / "ok.PNG", gray);
  EXPECT_TRUE(same_pixels(dr::read_image_file(dir / "ok.PNG"), gray));
}

TEST(JpegDecoder, GivesOpenCvsPixels) {
  for (int type : {CV_8UC1, CV_8UC3}) {
    std::vector<std::uint8_t> jpeg;
    ASSERT_TRUE(cv::imencode(".jpg", test_picture(type), jpeg, {cv::IMWRITE_JPEG_QUALITY, 90}));
    cv::Mat gray, bgr;
    std::string why;
    ASSERT_TRUE(dr::decode_jpeg(jpeg.data(), jpeg.size(), dr::JpegColour::kGray, gray, &why)) << why;
    ASSERT_TRUE(dr::decode_jpeg(jpeg.data(), jpeg.size(), dr::JpegColour::kBgr, bgr, &why)) << why;
    EXPECT_TRUE(same_pixels(gray, cv::imdecode(jpeg, cv::IMREAD_GRAYSCALE))) << "type " << type;
    EXPECT_TRUE(same_pixels(bgr, cv::imdecode(jpeg, cv::IMREAD_COLOR))) << "type " << type;
    cv::Mat own;
    ASSERT_TRUE(dr::decode_jpeg(jpeg.data(), jpeg.size(), dr::JpegColour::kAsFile, own, &why)) << why;
    EXPECT_TRUE(same_pixels(own, type == CV_8UC1 ? gray : bgr));
    // read_image_file keeps the file's own colour.
    const auto path = galibr::test::temp_dir("jpeg_read") / "frame.jpg";
    write_bytes(path, jpeg);
    EXPECT_EQ(dr::read_image_file(path).channels(), type == CV_8UC1 ? 1 : 3);
  }
}

TEST(JpegDecoder, MjpegWithoutHuffmanTablesDecodes) {
  std::vector<std::uint8_t> jpeg;
  ASSERT_TRUE(cv::imencode(".jpg", test_picture(CV_8UC3), jpeg, {cv::IMWRITE_JPEG_QUALITY, 80}));
  const auto mjpeg = strip_huffman_tables(jpeg);
  ASSERT_LT(mjpeg.size(), jpeg.size());  // the tables were there and are gone
  cv::Mat with, without;
  ASSERT_TRUE(dr::decode_jpeg(jpeg.data(), jpeg.size(), dr::JpegColour::kGray, with, nullptr));
  std::string why;
  ASSERT_TRUE(dr::decode_jpeg(mjpeg.data(), mjpeg.size(), dr::JpegColour::kGray, without, &why)) << why;
  EXPECT_TRUE(same_pixels(with, without));
  // The V4L2 path takes it, and checks the negotiated size.
  cv::Mat gray;
  EXPECT_TRUE(dr::v4l2::mjpeg_to_gray(mjpeg.data(), mjpeg.size(), with.cols, with.rows, gray));
  EXPECT_TRUE(same_pixels(gray, with));
  EXPECT_FALSE(dr::v4l2::mjpeg_to_gray(mjpeg.data(), mjpeg.size(), with.cols + 1, with.rows, gray));
}

TEST(JpegDecoder, DamagedDataIsRefusedWithTheReason) {
  std::vector<std::uint8_t> jpeg;
  ASSERT_TRUE(cv::imencode(".jpg", test_picture(CV_8UC3), jpeg));
  cv::Mat out;
  std::string why;
  const std::vector<std::uint8_t> header_only(jpeg.begin(), jpeg.begin() + 20);
  EXPECT_FALSE(dr::decode_jpeg(header_only.data(), header_only.size(), dr::JpegColour::kBgr, out, &why));
  EXPECT_FALSE(why.empty());
  const std::vector<std::uint8_t> not_jpeg = {'B', 'M', 0, 0, 0, 0};
  EXPECT_FALSE(dr::decode_jpeg(not_jpeg.data(), not_jpeg.size(), dr::JpegColour::kGray, out, &why));
  EXPECT_NE(why.find("start-of-image"), std::string::npos) << why;
  // A file: InputError naming it.
  const auto dir = galibr::test::temp_dir("jpeg_damaged");
  write_bytes(dir / "cut.jpg", header_only);
  try {
    dr::read_image_file(dir / "cut.jpg");
    ADD_FAILURE() << "a cut JPEG was read";
  } catch (const dr::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cut.jpg"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("JPEG"), std::string::npos) << e.what();
  }
  write_bytes(dir / "frame.bmp", not_jpeg);
  EXPECT_THROW(dr::read_image_file(dir / "frame.bmp"), dr::InputError);
}

// Damaged bytes anywhere (flipped, truncated) give a status, never a crash or a read out of bounds
// (run this under valgrind when changing a decoder: `valgrind build/bin/test_drivers
// --gtest_filter='*RandomDamage*'`). A PNG's CRCs catch most flips, so the PNG case also damages
// chunk bodies and then recomputes their CRCs: the header's size, depth, colour type and interlace
// fields and the compressed data all reach the decoder.
TEST(ImageDecoders, RandomDamageGivesAStatusNeverACrash) {
  std::mt19937 rng(17);
  const cv::Mat picture = test_picture(CV_8UC3);
  std::vector<std::uint8_t> png, jpeg;
  ASSERT_TRUE(dr::encode_png(picture, png, 6, nullptr));
  ASSERT_TRUE(cv::imencode(".jpg", picture, jpeg));
  int png_ok = 0, jpeg_ok = 0;
  for (int trial = 0; trial < 400; ++trial) {
    for (auto* bytes : {&png, &jpeg}) {
      std::vector<std::uint8_t> damaged = *bytes;
      const int flips = 1 + static_cast<int>(rng() % 8);
      for (int f = 0; f < flips; ++f) damaged[rng() % damaged.size()] ^= static_cast<std::uint8_t>(1 + rng() % 255);
      if (bytes == &png && trial % 8 == 3) {  // the header's fields only: sizes, depth, colour, interlace
        damaged = *bytes;
        damaged[16 + rng() % 13] ^= static_cast<std::uint8_t>(1 + rng() % 255);
      }
      if (bytes == &png && trial % 2 == 1) fix_crcs(damaged);
      if (trial % 4 == 0) damaged.resize(rng() % damaged.size());
      cv::Mat out;
      std::string why;
      if (bytes == &png) {
        const auto s = dr::decode_png(damaged.data(), damaged.size(), out, &why);
        if (s == dr::PngDecodeStatus::kOk) {
          ++png_ok;
          EXPECT_EQ(out.size(), picture.size());
        } else {
          EXPECT_FALSE(why.empty());
        }
      } else if (dr::decode_jpeg(damaged.data(), damaged.size(), dr::JpegColour::kBgr, out, &why)) {
        ++jpeg_ok;  // libjpeg decodes through damage in the entropy-coded data (with artefacts)
      } else {
        EXPECT_FALSE(why.empty());
      }
    }
  }
  EXPECT_LT(png_ok, 200);  // the CRCs refuse every damaged PNG of the other half
  std::printf("damaged inputs decoded anyway: PNG %d / 400, JPEG %d / 400\n", png_ok, jpeg_ok);
}

TEST(ImageDecoders, AHeaderDeclaringMoreThanItsDataIsRefusedBeforeAllocating) {
  std::vector<std::uint8_t> png;
  ASSERT_TRUE(dr::encode_png(test_picture(CV_8UC3), png, 6, nullptr));
  // IHDR body at byte 16: width, height (big-endian), depth, colour type. 32768 x 32768, 16-bit RGBA:
  // 8 GiB of pixels from a few kB of data.
  for (int i : {16, 20}) {
    png[i] = 0;
    png[i + 1] = 0;
    png[i + 2] = 0x80;
    png[i + 3] = 0;
  }
  png[24] = 16;
  png[25] = 6;
  fix_crcs(png);
  cv::Mat out;
  std::string why;
  EXPECT_EQ(dr::decode_png(png.data(), png.size(), out, &why), dr::PngDecodeStatus::kCorrupt);
  EXPECT_NE(why.find("32768x32768"), std::string::npos) << why;
  EXPECT_TRUE(out.empty());
}

TEST(ImageDecoders, AJpegHeaderDeclaringAHugeImageIsRefused) {
  std::vector<std::uint8_t> jpeg;
  ASSERT_TRUE(cv::imencode(".jpg", test_picture(CV_8UC1), jpeg));
  // The start-of-frame segment (FF C0): length(2) precision(1) height(2) width(2).
  std::size_t sof = 0;
  for (std::size_t i = 2; i + 9 < jpeg.size(); ++i)
    if (jpeg[i] == 0xFF && jpeg[i + 1] == 0xC0) {
      sof = i;
      break;
    }
  ASSERT_GT(sof, 0u);
  jpeg[sof + 5] = jpeg[sof + 7] = 0x90;  // 36864 x 36864: 1.3 Gpx, within JPEG's (and libjpeg's) limits
  jpeg[sof + 6] = jpeg[sof + 8] = 0x00;
  cv::Mat out;
  std::string why;
  EXPECT_FALSE(dr::decode_jpeg(jpeg.data(), jpeg.size(), dr::JpegColour::kGray, out, &why));
  EXPECT_NE(why.find("36864x36864"), std::string::npos) << "why: " << why;
  EXPECT_TRUE(out.empty());
}
