#pragma once
// A JPEG decoder on libjpeg(-turbo)'s own API, for image files and the UVC camera's MJPEG buffers.
//
// Why not cv::imdecode: OpenCV's imgcodecs module pulls 139 shared libraries (GDAL, GDCM, OpenEXR, …)
// into every process that links it; loading and relocating them cost 0.12 s CPU and 0.2 s wall at
// each start of galibr (measured against the same program without it), on an onboard PC that only
// ever reads PNG and JPEG. libjpeg's errors (which it reports through longjmp) become a status and a
// message here; nothing throws.
//
// UVC cameras often send MJPEG without Huffman tables (DHT); libjpeg-turbo substitutes the standard
// tables of the JPEG specification (Annex K) for them, as the MJPEG convention expects.
#include <opencv2/core.hpp>

#include <cstddef>
#include <cstdint>
#include <string>

namespace galibr::drivers {

enum class JpegColour { kGray, kBgr };

// True when the bytes start with a JPEG start-of-image marker (FF D8 FF).
bool has_jpeg_signature(const std::uint8_t* data, std::size_t size);

// Decodes `size` bytes at `data` into `image` (CV_8UC1 for kGray, CV_8UC3 BGR for kBgr; a colour
// JPEG asked for kGray gives its luma, a gray JPEG asked for kBgr its gray replicated). `image` is
// reused when its size and type already match. Returns false, with `why` saying what libjpeg found,
// when the bytes are not a decodable baseline/progressive JPEG. Never throws for bad input.
bool decode_jpeg(const std::uint8_t* data, std::size_t size, JpegColour colour, cv::Mat& image, std::string* why);

// The colour the file itself holds (gray for one-component JPEGs, else BGR); false when no header.
bool jpeg_is_gray(const std::uint8_t* data, std::size_t size, bool& gray);

}  // namespace galibr::drivers
