#include "drivers/v4l2/v4l2_convert.hpp"

#include "drivers/io/jpeg_decoder.hpp"

namespace galibr::drivers::v4l2 {

void yuyv_to_gray(const std::uint8_t* data, int width, int height, int bytes_per_line, cv::Mat& gray) {
  gray.create(height, width, CV_8UC1);
  for (int r = 0; r < height; ++r) {
    const std::uint8_t* src = data + static_cast<std::ptrdiff_t>(r) * bytes_per_line;
    std::uint8_t* dst = gray.ptr<std::uint8_t>(r);
    for (int c = 0; c < width; ++c) dst[c] = src[2 * c];
  }
}

bool mjpeg_to_gray(const std::uint8_t* data, std::size_t size, int width, int height, cv::Mat& gray) {
  thread_local cv::Mat decoded;  // reused: same size every frame
  if (!decode_jpeg(data, size, JpegColour::kGray, decoded, nullptr)) return false;
  if (decoded.cols != width || decoded.rows != height) return false;
  decoded.copyTo(gray);
  return true;
}

}  // namespace galibr::drivers::v4l2
