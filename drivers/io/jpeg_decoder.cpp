#include "drivers/io/jpeg_decoder.hpp"

#include <csetjmp>
#include <cstdio>
#include <cstring>

// jpeglib.h needs size_t and FILE declared first.
#include <jpeglib.h>

namespace galibr::drivers {

namespace {

// libjpeg reports a fatal error by calling error_exit, which must not return: jump back to the
// decode call with the message kept.
struct ErrorManager {
  jpeg_error_mgr pub;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX];
};

void on_error(j_common_ptr cinfo) {
  auto* err = reinterpret_cast<ErrorManager*>(cinfo->err);
  (*cinfo->err->format_message)(cinfo, err->message);
  std::longjmp(err->jump, 1);
}

void on_message(j_common_ptr, int) {}  // warnings (e.g. "premature end of data") are not printed

constexpr unsigned kMaxSide = 1u << 15;  // as the PNG decoder: no camera image is larger

// The decode itself, with no C++ object that has a destructor alive across setjmp/longjmp.
bool decode(jpeg_decompress_struct& cinfo, ErrorManager& err, const std::uint8_t* data, std::size_t size,
            JpegColour colour, cv::Mat& image) {
  if (setjmp(err.jump)) return false;
  jpeg_create_decompress(&cinfo);
  jpeg_mem_src(&cinfo, data, static_cast<unsigned long>(size));
  if (jpeg_read_header(&cinfo, TRUE) != JPEG_HEADER_OK) {
    std::strncpy(err.message, "no JPEG image in the data", sizeof err.message);
    return false;
  }
  if (cinfo.image_width > kMaxSide || cinfo.image_height > kMaxSide) {
    std::snprintf(err.message, sizeof err.message, "header declares %ux%u pixels (at most %u per side)",
                  static_cast<unsigned>(cinfo.image_width), static_cast<unsigned>(cinfo.image_height), kMaxSide);
    return false;
  }
  const bool gray = colour == JpegColour::kGray || (colour == JpegColour::kAsFile && cinfo.num_components == 1);
  cinfo.out_color_space = gray ? JCS_GRAYSCALE : JCS_EXT_BGR;
  jpeg_start_decompress(&cinfo);
  const int type = gray ? CV_8UC1 : CV_8UC3;
  image.create(static_cast<int>(cinfo.output_height), static_cast<int>(cinfo.output_width), type);
  while (cinfo.output_scanline < cinfo.output_height) {
    JSAMPROW row = image.ptr<std::uint8_t>(static_cast<int>(cinfo.output_scanline));
    jpeg_read_scanlines(&cinfo, &row, 1);
  }
  jpeg_finish_decompress(&cinfo);
  return true;
}

}  // namespace

bool has_jpeg_signature(const std::uint8_t* data, std::size_t size) {
  return size >= 3 && data[0] == 0xFF && data[1] == 0xD8 && data[2] == 0xFF;
}

bool decode_jpeg(const std::uint8_t* data, std::size_t size, JpegColour colour, cv::Mat& image, std::string* why) {
  if (!has_jpeg_signature(data, size)) {
    if (why) *why = "no JPEG start-of-image marker (expected FF D8 FF)";
    return false;
  }
  jpeg_decompress_struct cinfo;
  ErrorManager err;
  cinfo.err = jpeg_std_error(&err.pub);
  err.pub.error_exit = on_error;
  err.pub.emit_message = on_message;
  err.message[0] = '\0';
  const bool ok = decode(cinfo, err, data, size, colour, image);
  jpeg_destroy_decompress(&cinfo);
  if (!ok && why) *why = err.message;
  return ok;
}

}  // namespace galibr::drivers
