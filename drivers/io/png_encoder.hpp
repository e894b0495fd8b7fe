#pragma once
// A PNG encoder for the images the tools write (overlays, simulated sequences, recordings): 8-bit
// gray (CV_8UC1), BGR (CV_8UC3) or BGRA (CV_8UC4). Each row gets the PNG filter whose output has
// the smallest sum of absolute values (the heuristic of PNG specification §12.8, as libpng uses),
// and the filtered image is deflated in one call with libdeflate. Replaces cv::imwrite, whose
// module pulls 139 shared libraries into the process (see jpeg_decoder.hpp).
#include <opencv2/core.hpp>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace galibr::drivers {

// Encodes `image` into `png` (replacing its contents). `level`: libdeflate's 1 (fastest) to 12
// (smallest). Returns false, with `why`, for an image type other than 8-bit 1, 3 or 4 channels.
bool encode_png(const cv::Mat& image, std::vector<std::uint8_t>& png, int level, std::string* why);

// Writes `image` as a PNG file (level 6), atomically (temporary file + rename); InputError naming
// the file when it cannot, or when its name does not end in .png.
void write_png_file(const std::filesystem::path& path, const cv::Mat& image, int level = 6);

}  // namespace galibr::drivers
