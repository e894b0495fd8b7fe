#include "drivers/io/image_file.hpp"

#include "drivers/io/input_error.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace galibr::drivers {

cv::Mat read_image_file(const std::filesystem::path& path) {
  if (!std::filesystem::is_regular_file(path))
    throw InputError(path.string(), "image file not found");
  cv::Mat img;
  try {
    img = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw InputError(path.string(), std::string("unreadable image (") + e.what() + ")");
  }
  if (img.empty()) throw InputError(path.string(), "unreadable image (expected a PNG or JPEG file)");
  if (img.depth() == CV_16U) img.convertTo(img, CV_8U, 1.0 / 257.0);
  if (img.depth() != CV_8U)
    throw InputError(path.string(), "unsupported pixel depth (expected 8- or 16-bit)");
  if (img.channels() == 4) cv::cvtColor(img, img, cv::COLOR_BGRA2BGR);
  else if (img.channels() == 2 || img.channels() > 4)
    throw InputError(path.string(), "unsupported channel count (expected gray, BGR or BGRA)");
  return img;
}

}  // namespace galibr::drivers
