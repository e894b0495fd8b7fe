#include "drivers/v4l2/v4l2_convert.hpp"

#include <opencv2/imgcodecs.hpp>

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
  if (size < 4 || data[0] != 0xFF || data[1] != 0xD8) return false;  // SOI marker
  const cv::Mat encoded(1, static_cast<int>(size), CV_8UC1, const_cast<std::uint8_t*>(data));
  cv::Mat decoded;
  try {
    decoded = cv::imdecode(encoded, cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception&) {
    return false;
  }
  if (decoded.empty() || decoded.cols != width || decoded.rows != height) return false;
  decoded.copyTo(gray);
  return true;
}

}  // namespace galibr::drivers::v4l2
