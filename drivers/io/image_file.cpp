#include "drivers/io/image_file.hpp"

#include "drivers/io/input_error.hpp"
#include "drivers/io/png_decoder.hpp"
#include "drivers/io/text_file.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace galibr::drivers {

cv::Mat read_image_file(const std::filesystem::path& path) {
  if (!std::filesystem::is_regular_file(path))
    throw InputError(path.string(), "image file not found");
  thread_local std::vector<std::uint8_t> bytes;  // reused: no new pages per image
  read_file_into(path, bytes);
  if (bytes.empty()) throw InputError(path.string(), "empty file (0 bytes; expected a PNG or JPEG image)");
  const std::uint8_t* data = bytes.data();
  cv::Mat img;
  // PNG: our decoder (drivers/io/png_decoder.hpp) for the common 8-bit kinds; OpenCV for the rest.
  if (has_png_signature(data, bytes.size())) {
    std::string why;
    const PngDecodeStatus png = decode_png(data, bytes.size(), img, &why);
    if (png == PngDecodeStatus::kOk) return img;
    if (png == PngDecodeStatus::kCorrupt) throw InputError(path.string(), "damaged PNG: " + why);
  }
  try {
    img = cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<std::uint8_t*>(data)),
                       cv::IMREAD_UNCHANGED);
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
