#include "drivers/io/image_file.hpp"

#include "drivers/io/input_error.hpp"
#include "drivers/io/jpeg_decoder.hpp"
#include "drivers/io/png_decoder.hpp"
#include "drivers/io/text_file.hpp"

namespace galibr::drivers {

cv::Mat read_image_file(const std::filesystem::path& path) {
  if (!std::filesystem::is_regular_file(path))
    throw InputError(path.string(), "image file not found");
  thread_local std::vector<std::uint8_t> bytes;  // reused: no new pages per image
  read_file_into(path, bytes);
  if (bytes.empty()) throw InputError(path.string(), "empty file (0 bytes; expected a PNG or JPEG image)");
  const std::uint8_t* data = bytes.data();
  cv::Mat img;
  std::string why;
  if (has_png_signature(data, bytes.size())) {
    const PngDecodeStatus png = decode_png(data, bytes.size(), img, &why);
    if (png == PngDecodeStatus::kOk) return img;
    throw InputError(path.string(), (png == PngDecodeStatus::kCorrupt ? "damaged PNG: " : "unsupported PNG: ") + why);
  }
  if (has_jpeg_signature(data, bytes.size())) {
    if (decode_jpeg(data, bytes.size(), JpegColour::kAsFile, img, &why)) return img;
    throw InputError(path.string(), "damaged JPEG: " + why);
  }
  throw InputError(path.string(), "unreadable image (not a PNG or JPEG file: no PNG signature or JPEG start-of-image marker)");
}

}  // namespace galibr::drivers
