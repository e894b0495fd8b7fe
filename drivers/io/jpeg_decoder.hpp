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

enum class JpegColour {
  kGray,    // CV_8UC1 (a colour JPEG gives its luma)
  kBgr,     // CV_8UC3 (a gray JPEG gives its gray replicated)
  kAsFile,  // the file's own: kGray for one-component JPEGs, else kBgr
};

// True when the bytes start with a JPEG start-of-image marker (FF D8 FF).
bool has_jpeg_signature(const std::uint8_t* data, std::size_t size);

// Decodes `size` bytes at `data` into `image` in the asked colour. `image` is reused when its size
// and type already match. Returns false, with `why` saying what libjpeg found,
// when the bytes are not a decodable baseline/progressive JPEG. Never throws for bad input.
bool decode_jpeg(const std::uint8_t* data, std::size_t size, JpegColour colour, cv::Mat& image, std::string* why);

}  // namespace galibr::drivers
