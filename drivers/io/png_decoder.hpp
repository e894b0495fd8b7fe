#pragma once
// A PNG decoder for camera images: every colour type and bit depth PNG allows (gray 1-16 bit, RGB,
// palette, gray+alpha, RGBA; Adam7 interlacing), returned as 8-bit gray or BGR (alpha and
// transparency dropped, 16-bit samples rounded to 8). Chunks are checked (CRC-32 of every critical
// chunk), the IDAT stream is inflated in one call with libdeflate (whole-buffer, about twice as fast
// as zlib's streaming inflate that libpng uses) and the five PNG row filters are undone in place
// (PNG specification, 2nd edition, §9); the recorded sequences' case (8-bit gray / RGB / RGBA, not
// interlaced) has specialised loops.
//
// Why not OpenCV: decoding was 0.7 s of the 4.4 s a whole `galibr calibrate` took on the KITTI drive,
// most of it in zlib; and OpenCV's imgcodecs module pulls 139 shared libraries into the process
// (see jpeg_decoder.hpp).
#include <opencv2/core.hpp>

#include <cstddef>
#include <cstdint>
#include <string>

namespace galibr::drivers {

enum class PngDecodeStatus {
  kOk,           // `image` holds the picture: CV_8UC1 (gray) or CV_8UC3 (BGR; alpha dropped)
  kUnsupported,  // a critical chunk this decoder does not know (none is defined in PNG 2nd ed.)
  kCorrupt,      // not a PNG, or damaged; `why` says where (chunk, CRC, inflate, filter)
};

// True when the bytes start with the 8-byte PNG signature.
bool has_png_signature(const std::uint8_t* data, std::size_t size);

// Decodes `size` bytes at `data`. Never throws for bad input.
PngDecodeStatus decode_png(const std::uint8_t* data, std::size_t size, cv::Mat& image, std::string* why);

}  // namespace galibr::drivers
