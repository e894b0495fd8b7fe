#pragma once
// Small file helpers shared by the readers; all throw InputError naming the file.
#include "drivers/io/input_error.hpp"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace galibr::drivers {

std::string read_text_file(const std::filesystem::path& path);
std::vector<std::uint8_t> read_binary_file(const std::filesystem::path& path);
// Writes via a temporary file + fsync + rename so readers never see a half-written file.
void write_file_atomic(const std::filesystem::path& path, const std::string& contents);

}  // namespace galibr::drivers
