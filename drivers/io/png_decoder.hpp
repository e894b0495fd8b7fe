#pragma once
// A PNG decoder for the images recorded sequences are made of (KITTI's 8-bit RGB and gray PNGs, the
// onboard recording's frames): 8-bit, non-interlaced, gray / RGB / RGBA. Chunks are checked (CRC-32
// of every critical chunk), the IDAT stream is inflated in one call with libdeflate (whole-buffer,
// about twice as fast as zlib's streaming inflate that libpng uses) and the five PNG row filters are
// undone in place (PNG specification, 2nd edition, §9).
//
// Why not only OpenCV: decoding is 0.7 s of the 4.4 s a whole `galibr calibrate` takes on the KITTI
// drive, most of it in zlib. Anything else PNG allows (palette, 16-bit, gray+alpha, transparency
// chunks, interlacing) is reported as unsupported here, and read_image_file() gives it to OpenCV.
#include <opencv2/core.hpp>

#include <cstddef>
#include <cstdint>
#include <string>

namespace galibr::drivers {

enum class PngDecodeStatus {
  kOk,           // `image` holds the picture: CV_8UC1 (gray) or CV_8UC3 (BGR; alpha dropped)
  kUnsupported,  // a valid PNG outside the fast path above; `why` says which feature
  kCorrupt,      // not a PNG, or damaged; `why` says where (chunk, CRC, inflate, filter)
};

// True when the bytes start with the 8-byte PNG signature.
bool has_png_signature(const std::uint8_t* data, std::size_t size);

// Decodes `size` bytes at `data`. Never throws for bad input.
PngDecodeStatus decode_png(const std::uint8_t* data, std::size_t size, cv::Mat& image, std::string* why);

}  // namespace galibr::drivers
