#pragma once
// Reads a camera image (PNG/JPEG) as 8-bit gray or BGR; InputError naming the file when unreadable.
#include <opencv2/core.hpp>

#include <filesystem>

namespace galibr::drivers {

cv::Mat read_image_file(const std::filesystem::path& path);

}  // namespace galibr::drivers
