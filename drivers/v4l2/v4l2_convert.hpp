#pragma once
// Pixel conversions for captured V4L2 buffers into 8-bit gray images.
#include <opencv2/core.hpp>

#include <cstddef>
#include <cstdint>

namespace galibr::drivers::v4l2 {

// YUYV 4:2:2 (Y0 U Y1 V): the Y bytes are the gray image. `bytes_per_line` >= 2·width (padding
// allowed). `gray` is (re)created only when its size differs, so a preallocated Mat is reused.
void yuyv_to_gray(const std::uint8_t* data, int width, int height, int bytes_per_line, cv::Mat& gray);

// Decodes one MJPEG buffer (libjpeg, luma only: drivers/io/jpeg_decoder.hpp). Returns false when it is not a decodable
// JPEG or its size differs from width×height. Unlike YUYV this allocates (inside libjpeg).
bool mjpeg_to_gray(const std::uint8_t* data, std::size_t size, int width, int height, cv::Mat& gray);

}  // namespace galibr::drivers::v4l2
